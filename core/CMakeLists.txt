bikestab_embed_json(${CMAKE_CURRENT_BINARY_DIR}/generated/core/presets_data.h ${CMAKE_CURRENT_SOURCE_DIR}/presets)

add_library(bikestab_core
  parameters.cpp
  bike_json.cpp
  presets.cpp
  roots.cpp
  modes.cpp
  stability.cpp
  sweep.cpp
  json_writer.cpp
  results_json.cpp
  engine.cpp
)
add_library(bikestab::core ALIAS bikestab_core)
target_include_directories(bikestab_core PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bikestab_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
bikestab_warnings(bikestab_core)
# Multibody engine (core/multibody, docs/MULTIBODY.md).
target_sources(bikestab_core PRIVATE multibody/whipple.cpp multibody/equilibrium.cpp multibody/linearise.cpp
  multibody/convert.cpp multibody/sevilla.cpp)
