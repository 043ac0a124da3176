# The web page (web/README.md): `npm ci` into the build tree when node_modules is missing or
# the lockfile changed, then the page and uPlot's built files are copied to
# ${CMAKE_BINARY_DIR}/web, the directory `bikestab serve` serves by default. No CDN: the page
# works offline. The browser tests (tests/web/) and the API contract test (tests/api/) are
# registered here with ctest.
option(BIKESTAB_BUILD_WEB "Build the web page (needs node and npm; scripts/deps.sh installs them)" ON)
if(NOT BIKESTAB_BUILD_WEB)
  return()
endif()

find_program(BIKESTAB_NPM npm)
find_program(BIKESTAB_NODE node)
if(NOT BIKESTAB_NPM OR NOT BIKESTAB_NODE)
  message(FATAL_ERROR "node and npm are needed for the web page: run scripts/deps.sh, or configure with -DBIKESTAB_BUILD_WEB=OFF")
endif()

set(npm_dir ${CMAKE_BINARY_DIR}/web-npm)
set(npm_stamp ${npm_dir}/node_modules/.package-lock.json)  # written by npm ci itself
set(web_out ${CMAKE_BINARY_DIR}/web)
file(MAKE_DIRECTORY ${npm_dir})

add_custom_command(
  OUTPUT ${npm_stamp}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
          ${npm_dir}
  COMMAND ${BIKESTAB_NPM} ci --no-audit --no-fund --prefer-offline --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${npm_stamp}
  WORKING_DIRECTORY ${npm_dir}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "npm ci (web/package-lock.json) in ${npm_dir}"
  VERBATIM)

file(GLOB_RECURSE page_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/index.html ${CMAKE_CURRENT_SOURCE_DIR}/css/*.css ${CMAKE_CURRENT_SOURCE_DIR}/js/*.js
     ${CMAKE_CURRENT_SOURCE_DIR}/img/*)
set(outputs)
foreach(f IN LISTS page_files)
  add_custom_command(
    OUTPUT ${web_out}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${web_out}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f}
    VERBATIM)
  list(APPEND outputs ${web_out}/${f})
endforeach()

# uPlot's own minified build, as its package ships it.
foreach(f uPlot.iife.min.js uPlot.min.css)
  add_custom_command(
    OUTPUT ${web_out}/vendor/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${npm_dir}/node_modules/uplot/dist/${f} ${web_out}/vendor/${f}
    DEPENDS ${npm_stamp}
    VERBATIM)
  list(APPEND outputs ${web_out}/vendor/${f})
endforeach()
add_custom_command(
  OUTPUT ${web_out}/vendor/uPlot.LICENSE
  COMMAND ${CMAKE_COMMAND} -E copy ${npm_dir}/node_modules/uplot/LICENSE ${web_out}/vendor/uPlot.LICENSE
  DEPENDS ${npm_stamp}
  VERBATIM)
list(APPEND outputs ${web_out}/vendor/uPlot.LICENSE)

add_custom_target(bikestab_web ALL DEPENDS ${outputs})

if(BIKESTAB_BUILD_TESTS)
  # Browser tests: headless Debian chromium driven by playwright-core, each against a real
  # `bikestab serve` on a free loopback port with a temporary database.
  set(web_tests benchmark_band edit_trail invalid_input narrow_band compare_export study turn_map simulation
    bicycleparameters_import loads load_study band_error_bars)
  foreach(t IN LISTS web_tests)
    add_test(NAME web_${t} COMMAND ${BIKESTAB_NODE} ${CMAKE_SOURCE_DIR}/tests/web/${t}.test.mjs)
    set_tests_properties(web_${t} PROPERTIES
      TIMEOUT 300
      LABELS web
      SKIP_RETURN_CODE 77
      ENVIRONMENT "BIKESTAB_BIN=$<TARGET_FILE:bikestab>;BIKESTAB_WEB_DIR=${web_out};BIKESTAB_NODE_MODULES=${npm_dir}/node_modules;BIKESTAB_SCREENSHOTS=${CMAKE_BINARY_DIR}/web-screenshots;BIKESTAB_TEST_DATA=${CMAKE_SOURCE_DIR}/tests/data")
  endforeach()

  # The API contract (tests/api/, no browser): GET /api/v1/openapi.json is valid OpenAPI 3.1
  # (swagger-parser) and every route's answers, successes and failures, match it (Ajv).
  add_test(NAME api_openapi_contract COMMAND ${BIKESTAB_NODE} ${CMAKE_SOURCE_DIR}/tests/api/openapi_contract.test.mjs)
  set_tests_properties(api_openapi_contract PROPERTIES
    TIMEOUT 150
    LABELS "api;web"
    ENVIRONMENT "BIKESTAB_BIN=$<TARGET_FILE:bikestab>;BIKESTAB_WEB_DIR=${web_out};BIKESTAB_NODE_MODULES=${npm_dir}/node_modules;BIKESTAB_SCREENSHOTS=${CMAKE_BINARY_DIR}/web-screenshots")
endif()
