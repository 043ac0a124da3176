# bikestab::api: the routes as functions of the request's text (server/api.h), the problem
# documents and the study workers. No httplib: the fuzz build (fuzz/) links it as it is.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/server)
# <gen>/<out>: the JSON file <in> as the string_view <name>.
function(bikestab_embed_text in out name)
  add_custom_command(
    OUTPUT ${gen}/${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/${in} -DOUT=${gen}/${out} -DNAME=${name}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${in} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
    COMMENT "Embedding server/${in}"
    VERBATIM)
endfunction()
bikestab_embed_text(openapi.json openapi_data.h kOpenApiJson)
# The studies' OpenAPI paths (docs/STUDIES.md).
bikestab_embed_text(studies_openapi.json openapi_studies_data.h kStudiesOpenApiJson)
# The simulation routes' OpenAPI paths (docs/SIMULATION.md).
bikestab_embed_text(simulation_openapi.json openapi_simulation_data.h kSimulationOpenApiJson)

add_library(bikestab_api
  problem.cpp
  api.cpp
  studies_routes.cpp
  study_workers.cpp
  turn_routes.cpp
  simulation_routes.cpp
  ${gen}/openapi_data.h
  ${gen}/openapi_studies_data.h
  ${gen}/openapi_simulation_data.h
)
add_library(bikestab::api ALIAS bikestab_api)
target_include_directories(bikestab_api PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bikestab_api PUBLIC bikestab::core bikestab::store bikestab::studies PRIVATE Threads::Threads)
bikestab_warnings(bikestab_api)

if(BIKESTAB_FUZZ)
  return()  # the fuzz build has no httplib
endif()

# bikestab::server: the HTTP service (httplib stays behind this module).
add_library(bikestab_server
  server.cpp
  edge.cpp
  static_files.cpp
  access.cpp
)
add_library(bikestab::server ALIAS bikestab_server)
# The built web page (the web engineer's build writes it there); --web overrides it.
target_compile_definitions(bikestab_server PUBLIC BIKESTAB_DEFAULT_WEB_DIR="${CMAKE_BINARY_DIR}/web")
target_link_libraries(bikestab_server PUBLIC bikestab::api PRIVATE PkgConfig::HTTPLIB Threads::Threads)
bikestab_warnings(bikestab_server)
