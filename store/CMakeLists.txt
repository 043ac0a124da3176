# bikestab::store: the SQLite adapter (nothing else includes sqlite3.h), the versioned schema
# and the result cache shared by the API and the studies.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/store)
file(GLOB_RECURSE engine_sources CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/core/*.h ${PROJECT_SOURCE_DIR}/core/*.cpp ${PROJECT_SOURCE_DIR}/core/*.json)
add_custom_command(
  OUTPUT ${gen}/engine_version_data.h
  COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${PROJECT_SOURCE_DIR}/core -DVERSION=${PROJECT_VERSION}
          -DOUT=${gen}/engine_version_data.h -P ${CMAKE_CURRENT_SOURCE_DIR}/engine_version.cmake
  DEPENDS ${engine_sources} ${CMAKE_CURRENT_SOURCE_DIR}/engine_version.cmake
  COMMENT "Engine version from the sources of core/"
  VERBATIM)

add_library(bikestab_store
  database.cpp
  schema.cpp
  result_cache.cpp
  ${gen}/engine_version_data.h
)
add_library(bikestab::store ALIAS bikestab_store)
target_include_directories(bikestab_store PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bikestab_store PUBLIC bikestab::core PRIVATE SQLite::SQLite3 Threads::Threads)
bikestab_warnings(bikestab_store)
# The studies' table and job transitions, and their fast cache keys (docs/STUDIES.md).
target_sources(bikestab_store PRIVATE studies_store.cpp design_keys.cpp)
