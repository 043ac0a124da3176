# libFuzzer targets (docs/FUZZING.md), built by -DBIKESTAB_FUZZ=ON with clang into build/fuzz:
#   CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DBIKESTAB_FUZZ=ON && cmake --build build/fuzz
# and by the sanitizer build when its compiler is clang (scripts/build.sh sanitize); run by
# scripts/fuzz.sh on the seed corpus of tests/fuzz/corpus/<target>/.
function(bikestab_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  bikestab_warnings(${name})
endfunction()

bikestab_fuzzer(design_fuzzer bikestab::core)
bikestab_fuzzer(study_spec_fuzzer bikestab::studies)
bikestab_fuzzer(request_fuzzer bikestab::api)
