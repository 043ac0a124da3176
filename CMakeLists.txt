cmake_minimum_required(VERSION 3.25)
project(bikestab VERSION 0.1.0 DESCRIPTION "Self-stability of bicycles" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BIKESTAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BIKESTAB_WERROR "Treat warnings as errors" OFF)
option(BIKESTAB_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BIKESTAB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# libFuzzer targets (fuzz/, docs/FUZZING.md): with clang, only the libraries they need.
option(BIKESTAB_FUZZ "Build only the libFuzzer targets (clang)" OFF)

# Every build puts the executable at <build dir>/bin/bikestab.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(BIKESTAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # With clang (scripts/build.sh sanitize), the same objects carry libFuzzer's coverage too and
  # the fuzz targets (fuzz/) are built beside the tests: scripts/test.sh fuzzes from this build
  # instead of compiling everything a third time. The tests link no libFuzzer.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_compile_options(-fsanitize=fuzzer-no-link)
    set(BIKESTAB_FUZZ_TARGETS ON)
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(BikestabHelpers)

if(BIKESTAB_FUZZ)
  # Every library instrumented for the fuzzer (coverage) and address + undefined sanitizers;
  # the targets link libFuzzer's main. No httplib, CLI, tests, benchmarks or page.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BIKESTAB_FUZZ needs clang: CXX=clang++ cmake -DBIKESTAB_FUZZ=ON ...")
  endif()
  # -O1 and line tables only: a short build (CI builds this every run), stack traces with lines.
  add_compile_options(-O1 -gline-tables-only -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(core)
  add_subdirectory(store)
  add_subdirectory(studies)
  add_subdirectory(server)
  add_subdirectory(fuzz)
  return()
endif()

find_package(CLI11 2.1 CONFIG REQUIRED)  # the command line (cli/), header-only
# Debian's cpp-httplib is a shared library: link it through pkg-config (it carries the
# CPPHTTPLIB_*_SUPPORT defines the library was built with).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_subdirectory(core)
add_subdirectory(store)
add_subdirectory(studies)
add_subdirectory(server)
add_subdirectory(cli)

if(BIKESTAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(BIKESTAB_FUZZ_TARGETS)
  add_subdirectory(fuzz)
endif()

# The Python module (python/, after enable_testing: its pytest suite is a ctest test). Not in
# the sanitizer build: an ASan-instrumented extension loads into the uninstrumented python3 only
# with the ASan runtime preloaded (LD_PRELOAD), and then ASan reports the interpreter's own
# allocations; the code it wraps is core/ and studies/, which the sanitizer build tests.
if(NOT BIKESTAB_SANITIZE)
  add_subdirectory(python)
endif()

if(BIKESTAB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The web page and its browser tests (after enable_testing, which they need); its CMake files
# go to web-build/, so that web/ holds only what `bikestab serve` serves.
add_subdirectory(web web-build)
