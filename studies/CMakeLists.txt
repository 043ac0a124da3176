# bikestab::studies: study specs, the evaluation of designs, the NLopt adapter (the only file
# that includes nlopt.hpp), the runner and the stored jobs (docs/STUDIES.md).
add_library(bikestab_studies
  spec.cpp
  evaluation.cpp
  nlopt_adapter.cpp
  runner.cpp
  job.cpp
  shard.cpp
  sampled.cpp
)
add_library(bikestab::studies ALIAS bikestab_studies)
target_link_libraries(bikestab_studies PUBLIC bikestab::core bikestab::store PRIVATE NLopt::nlopt)
bikestab_warnings(bikestab_studies)
