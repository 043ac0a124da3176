# One line per test program: bikestab_add_test(<name> SOURCES <files> LIBS <targets>).
bikestab_add_test(core_test SOURCES parameters_test.cpp canonical_test.cpp modes_test.cpp stability_test.cpp
  roots_test.cpp results_json_test.cpp LIBS bikestab::core)
bikestab_add_test(cli_test SOURCES cli_test.cpp LIBS bikestab::core)
bikestab_add_test(multibody_test SOURCES multibody_test.cpp LIBS bikestab::core)
add_dependencies(multibody_test bikestab)  # its CLI tests run the executable
bikestab_add_test(store_test SOURCES store_test.cpp LIBS bikestab::store)
bikestab_add_test(server_test SOURCES server_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(server_test bikestab)  # runs the CLI and `bikestab serve`
bikestab_add_test(studies_test SOURCES studies_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(studies_test bikestab)  # runs `bikestab study` and `bikestab serve`
target_compile_definitions(studies_test PRIVATE BIKESTAB_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples/studies")
# The one input boundary through the CLI, the API and study specs.
bikestab_add_test(boundary_test SOURCES boundary_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(boundary_test bikestab)
# nginx in front of bikestab, and docker/compose.yaml (docs/DEPLOY.md).
add_subdirectory(proxy)
# The fuzz targets' corpora replayed (docs/FUZZING.md).
add_subdirectory(fuzz)
