# The Python module: plumb._plumb (pybind11, src/) and the package around it (plumb/), laid out
# in the build tree as an importable package, build/python/plumb, and installed where the
# interpreter finds it.
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
set(plumb_numpy_rc 1)
if(Python3_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE plumb_numpy_rc
    OUTPUT_QUIET ERROR_QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND OR NOT plumb_numpy_rc EQUAL 0)
  set(missing "")
  if(NOT pybind11_FOUND)
    list(APPEND missing "pybind11 (pybind11-dev)")
  endif()
  if(NOT Python3_FOUND)
    list(APPEND missing "Python's headers (python3-dev)")
  elseif(NOT plumb_numpy_rc EQUAL 0)
    list(APPEND missing "NumPy for ${Python3_EXECUTABLE} (python3-numpy)")
  endif()
  list(JOIN missing ", " missing)
  # Under CI=true the Python tests are part of the run: a missing package fails it, named.
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "plumb: CI=true: the Python module cannot be built: ${missing} not "
      "found")
  endif()
  message(STATUS "plumb: Python module not built: ${missing} not found (-DPLUMB_PYTHON=OFF "
    "silences this)")
  return()
endif()
message(STATUS "plumb: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

# The library goes into a shared object: position-independent code.
set_target_properties(plumb PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/plumb)
# NO_EXTRAS: no link-time optimisation (minutes of linking on two cores for nothing the
# bindings' speed needs: the work happens in the library).
pybind11_add_module(_plumb MODULE NO_EXTRAS src/module.cpp src/calibration.cpp
  src/noise_plan.cpp src/history.cpp src/replay.cpp)
target_link_libraries(_plumb PRIVATE plumb::plumb fmt::fmt)
# -O1: the module is glue (the work is the library's, built as usual); pybind11 code at -O3
# would double the module's compile time for nothing.
target_compile_options(_plumb PRIVATE -Wall -Wextra -Wpedantic -O1)
set_target_properties(_plumb PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  CXX_VISIBILITY_PRESET hidden)
if(PLUMB_PCH)
  target_precompile_headers(_plumb PRIVATE <pybind11/pybind11.h> <pybind11/numpy.h>
    <pybind11/stl.h> <Eigen/Core> <fmt/format.h>)
endif()
set(plumb_python_files __init__.py __init__.pyi py.typed)
foreach(f ${plumb_python_files})
  configure_file(plumb/${f} ${package_dir}/${f} COPYONLY)
endforeach()

# Where the interpreter looks for packages under the install prefix: its platlib relative to
# its data prefix (Debian's python3: lib/python3.11/dist-packages, under /usr/local by default).
execute_process(COMMAND ${Python3_EXECUTABLE} -c
  "import os, sysconfig; print(os.path.relpath(sysconfig.get_path('platlib'), sysconfig.get_path('data')))"
  OUTPUT_VARIABLE plumb_python_rel OUTPUT_STRIP_TRAILING_WHITESPACE)
set(PLUMB_PYTHON_INSTALL_DIR ${plumb_python_rel} CACHE STRING
  "Where the plumb package is installed, relative to the prefix")
if(PLUMB_MASTER_PROJECT)
  install(TARGETS _plumb LIBRARY DESTINATION ${PLUMB_PYTHON_INSTALL_DIR}/plumb)
  foreach(f ${plumb_python_files})
    install(FILES plumb/${f} DESTINATION ${PLUMB_PYTHON_INSTALL_DIR}/plumb)
  endforeach()
endif()

# The tests: pytest (Debian's python3-pytest), one CTest entry per file so that ctest -j runs
# them side by side; they run the CLI to compare with it.
if(PLUMB_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE plumb_pytest_rc
    OUTPUT_QUIET ERROR_QUIET)
  if(NOT plumb_pytest_rc EQUAL 0 AND "$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "plumb: CI=true: pytest not found for ${Python3_EXECUTABLE} "
      "(python3-pytest)")
  elseif(NOT plumb_pytest_rc EQUAL 0)
    message(STATUS "plumb: Python tests not registered: pytest not found (python3-pytest)")
    return()
  endif()
  file(GLOB plumb_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t ${plumb_python_tests})
    get_filename_component(name ${t} NAME_WE)
    string(REPLACE "test_" "" name ${name})
    add_test(NAME python.${name}
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(python.${name} PROPERTIES TIMEOUT 120 ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PLUMB_CLI=$<TARGET_FILE:plumb_cli>;PLUMB_SOURCE_DIR=${PROJECT_SOURCE_DIR};PLUMB_BAG_FIXTURES=${PROJECT_BINARY_DIR}/tests/bag_fixtures;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
  # read_log's bag options are tested on the bag fixtures (tests/CMakeLists.txt).
  if(TEST python.bags AND TEST bags.MakeFixtures)
    set_tests_properties(python.bags PROPERTIES FIXTURES_REQUIRED plumb_bag_fixtures)
  endif()
endif()
