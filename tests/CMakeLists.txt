# One line per test program: bikestab_add_test(<name> SOURCES <files> LIBS <targets>).
bikestab_add_test(core_test SOURCES parameters_test.cpp canonical_test.cpp modes_test.cpp stability_test.cpp
  roots_test.cpp results_json_test.cpp LIBS bikestab::core)
# BicycleParameters' files and data set (data/bicycleparameters/).
bikestab_add_test(files_test SOURCES files_test.cpp LIBS bikestab::core)
target_compile_definitions(files_test PRIVATE BIKESTAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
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
# Access control and retention (docs/SECURITY.md): real servers, real SQLite files.
bikestab_add_test(security_test SOURCES security_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(security_test bikestab)  # runs `bikestab serve` and `bikestab study delete`
bikestab_add_test(shard_test SOURCES shard_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(shard_test bikestab)  # runs `bikestab study` as shard processes and `bikestab serve`
# Sampled designs and multi-start optimisation: samplers, statistics, sharded = unsharded.
bikestab_add_test(sampling_test SOURCES sampling_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(sampling_test bikestab)  # runs `bikestab serve`
# A sharded study on a real one-node Slurm cluster (tests/slurm/cluster.sh starts and stops its
# own munged, slurmctld and slurmd): the shipped sbatch array and its afterok merge.
add_test(NAME slurm_sharded_study COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh $<TARGET_FILE:bikestab>)
set_tests_properties(slurm_sharded_study PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
# docker/k8s/ checked offline against the Kubernetes schema (tests/k8s/: kubernetes-models and
# yaml from npm, pinned by tests/k8s/package-lock.json, `npm ci` into the build tree).
find_program(BIKESTAB_NPM npm)
find_program(BIKESTAB_NODE node)
if(BIKESTAB_NPM AND BIKESTAB_NODE)
  set(k8s_npm ${CMAKE_BINARY_DIR}/k8s-npm)
  file(MAKE_DIRECTORY ${k8s_npm})
  add_custom_command(
    OUTPUT ${k8s_npm}/node_modules/.package-lock.json
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/k8s/package.json
            ${CMAKE_CURRENT_SOURCE_DIR}/k8s/package-lock.json ${k8s_npm}
    COMMAND ${BIKESTAB_NPM} ci --no-audit --no-fund --prefer-offline --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${k8s_npm}/node_modules/.package-lock.json
    WORKING_DIRECTORY ${k8s_npm}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/k8s/package.json ${CMAKE_CURRENT_SOURCE_DIR}/k8s/package-lock.json
    COMMENT "npm ci (tests/k8s/package-lock.json) in ${k8s_npm}"
    VERBATIM)
  add_custom_target(bikestab_k8s_check ALL DEPENDS ${k8s_npm}/node_modules/.package-lock.json)
  add_test(NAME k8s_manifests_schema COMMAND ${BIKESTAB_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/k8s/manifests.test.mjs)
  set_tests_properties(k8s_manifests_schema PROPERTIES TIMEOUT 60
    ENVIRONMENT "BIKESTAB_K8S_NODE_MODULES=${k8s_npm}/node_modules")
endif()
# The server's edge: slow, idle and flooding clients against the real `bikestab serve`.
bikestab_add_test(edge_test SOURCES edge_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(edge_test bikestab)
# nginx in front of bikestab, and docker/compose.yaml (docs/DEPLOY.md).
add_subdirectory(proxy)
# The fuzz targets' corpora replayed (docs/FUZZING.md).
add_subdirectory(fuzz)
bikestab_add_test(turns_test SOURCES turns_test.cpp LIBS bikestab::core)
bikestab_add_test(turns_server_test SOURCES turns_server_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(turns_server_test bikestab)  # runs the CLI
# Nonlinear simulation and the eigenvalue fit (core/simulation, docs/SIMULATION.md).
bikestab_add_test(simulation_test SOURCES simulation_test.cpp LIBS bikestab::core)
bikestab_add_test(simulation_api_test SOURCES simulation_api_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(simulation_api_test bikestab)  # runs the CLI and `bikestab serve`
bikestab_add_test(bicycleparameters_test SOURCES bicycleparameters_test.cpp LIBS bikestab::core)
target_compile_definitions(bicycleparameters_test PRIVATE BIKESTAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  BIKESTAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
bikestab_add_test(band_uncertainty_test SOURCES band_uncertainty_test.cpp LIBS bikestab::core)
target_compile_definitions(band_uncertainty_test PRIVATE BIKESTAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
bikestab_add_test(rider_test SOURCES rider_test.cpp loads_test.cpp LIBS bikestab::core)
bikestab_add_test(load_studies_test SOURCES load_studies_test.cpp LIBS bikestab::server PkgConfig::HTTPLIB)
add_dependencies(load_studies_test bikestab)  # runs `bikestab study` (whole and in shards)
target_compile_definitions(load_studies_test PRIVATE BIKESTAB_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples/studies")
bikestab_add_test(rider_uncertainty_test SOURCES rider_uncertainty_test.cpp LIBS bikestab::core)
add_dependencies(rider_uncertainty_test bikestab)  # runs the CLI
# The test programs that drive processes, servers and files (their own code is glue: JSON, HTTP,
# SQLite, the CLI) are compiled without optimisation in every build, a third to a half of their
# compile time; what they test (core/ to server/) keeps the flavour's flags. The numerical suites
# keep them too: their own Eigen code (eigenvalue scans, reference solvers) runs 10 to 60 times
# slower at -O0.
foreach(t cli_test store_test server_test studies_test boundary_test security_test shard_test sampling_test
        edge_test turns_server_test simulation_api_test load_studies_test)
  target_compile_options(${t} PRIVATE -O0)
endforeach()
