# The fuzz targets' committed corpora (seeds and former findings, tests/fuzz/corpus/<target>/)
# replayed through the targets' checks in the normal builds, one ctest test per input
# (docs/FUZZING.md). libFuzzer itself runs in scripts/fuzz.sh (clang, build/fuzz).
foreach(target design study_spec request)
  bikestab_add_test(fuzz_replay_${target} SOURCES replay_test.cpp ${PROJECT_SOURCE_DIR}/fuzz/${target}_fuzzer.cpp
    LIBS bikestab::api)
  target_compile_definitions(fuzz_replay_${target} PRIVATE
    BIKESTAB_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}" BIKESTAB_FUZZ_TARGET=${target})
endforeach()
