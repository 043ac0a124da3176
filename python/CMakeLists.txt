# The Python module `import bikestab` (docs/PYTHON.md): Debian's pybind11 against Debian's
# /usr/bin/python3 (never the python3 that comes first on PATH, which may lack numpy), built to
# <build>/python/ with its type stub bikestab.pyi beside it.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the bikestab module is built for")
find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimisation and no stripping (the libraries it links are built without).
pybind11_add_module(bikestab_python MODULE NO_EXTRAS bikestab_module.cpp)
set_target_properties(bikestab_python PROPERTIES OUTPUT_NAME bikestab LIBRARY_OUTPUT_DIRECTORY
                                                                      ${CMAKE_BINARY_DIR}/python)
target_link_libraries(bikestab_python PRIVATE bikestab::core bikestab::studies)
bikestab_warnings(bikestab_python)
# A shared object can only hold position-independent code.
set_target_properties(bikestab_core bikestab_store bikestab_studies PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_custom_command(TARGET bikestab_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/bikestab.pyi ${CMAKE_BINARY_DIR}/python/
  VERBATIM)

# Under the prefix (/usr/local), where Debian's python3 looks for modules.
set(site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
install(TARGETS bikestab_python LIBRARY DESTINATION ${site})
install(FILES bikestab.pyi DESTINATION ${site})

if(BIKESTAB_BUILD_TESTS)
  # pytest with Debian's python3 (no .pyc or pytest cache written into the source tree); the
  # CLI's output is the reference of "the same numbers", a real `bikestab serve` that of the errors.
  add_test(NAME python_module
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BIKESTAB_BINARY=${CMAKE_BINARY_DIR}/bin/bikestab;BIKESTAB_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 300)
endif()
