# The production deployment (docs/DEPLOY.md): nginx (docker/nginx/nginx.conf) in front of a
# real bikestab on loopback, the renderer that adapts the shipped file for it, and
# docker/compose.yaml checked offline. Debian's python3, with its own packages only.
find_program(BIKESTAB_NGINX nginx PATHS /usr/sbin REQUIRED)
set(python /usr/bin/python3)
set(conf ${PROJECT_SOURCE_DIR}/docker/nginx/nginx.conf)
add_test(NAME proxy_render_conf COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/render_conf_test.py ${conf} ${BIKESTAB_NGINX})
add_test(NAME proxy_compose COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/compose_test.py ${PROJECT_SOURCE_DIR}
                                    $<TARGET_FILE:bikestab>)
add_test(NAME proxy_nginx_in_front
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/proxy_test.py --bikestab $<TARGET_FILE:bikestab>
          --nginx ${BIKESTAB_NGINX} --conf ${conf} --limits ${PROJECT_SOURCE_DIR}/core/limits.h
          --reference ${PROJECT_SOURCE_DIR}/tests/data/meijaard2007.json)
set_tests_properties(proxy_render_conf proxy_compose PROPERTIES TIMEOUT 30)
# 2,000 sockets through one nginx (~15 s, mostly nginx's 10 s timeouts): alone, on two cores.
set_tests_properties(proxy_nginx_in_front PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
