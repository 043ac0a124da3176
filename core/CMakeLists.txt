bikestab_embed_json(${CMAKE_CURRENT_BINARY_DIR}/generated/core/presets_data.h ${CMAKE_CURRENT_SOURCE_DIR}/presets)
include(${CMAKE_CURRENT_SOURCE_DIR}/rider/embed_dataset.cmake)
bikestab_embed_dataset(${CMAKE_CURRENT_BINARY_DIR}/generated/core/bp_dataset_data.h ${PROJECT_SOURCE_DIR}/data/bicycleparameters)

# The engine version (core/design_key.h): the project version and a hash of core's sources.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/core)
file(GLOB_RECURSE engine_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.h ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.json)
add_custom_command(
  OUTPUT ${gen}/engine_version_data.h
  COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${gen}/engine_version_data.h -P ${CMAKE_CURRENT_SOURCE_DIR}/engine_version.cmake
  DEPENDS ${engine_sources} ${CMAKE_CURRENT_SOURCE_DIR}/engine_version.cmake
  COMMENT "Engine version from the sources of core/"
  VERBATIM)

add_library(bikestab_core
  parameters.cpp
  design.cpp
  input.cpp
  presets.cpp
  roots.cpp
  modes.cpp
  stability.cpp
  sweep.cpp
  json_writer.cpp
  results_json.cpp
  design_key.cpp
  pipeline.cpp
  conversion.cpp
  error_report.cpp
  files/bp_text.cpp
  sampling/designs.cpp
  files/bp_bicycle.cpp
  band_uncertainty.cpp
  steer_axis_inertia.cpp
  loads/loads.cpp
  loads/loads_input.cpp
  loads/load_field.cpp
  rider/yeadon.cpp
  rider/placement.cpp
  rider/dataset.cpp
  rider/combination_uncertainty.cpp
  ${gen}/engine_version_data.h
)
add_library(bikestab::core ALIAS bikestab_core)
target_include_directories(bikestab_core PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bikestab_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
bikestab_warnings(bikestab_core)
# Multibody engine (core/multibody, docs/MULTIBODY.md).
target_sources(bikestab_core PRIVATE multibody/whipple.cpp multibody/equilibrium.cpp multibody/linearise.cpp
  multibody/convert.cpp multibody/sevilla.cpp)
# Steady turns (core/turns, docs/TURNS.md).
target_sources(bikestab_core PRIVATE turns/turn.cpp turns/map.cpp turns/turn_input.cpp turns/turn_json.cpp)
# Nonlinear simulation (core/simulation, docs/SIMULATION.md): Boost.Odeint, header-only.
find_package(Boost REQUIRED)
target_sources(bikestab_core PRIVATE simulation/simulate.cpp simulation/fit.cpp simulation_input.cpp simulation_results.cpp)
target_link_libraries(bikestab_core PUBLIC Boost::headers)
