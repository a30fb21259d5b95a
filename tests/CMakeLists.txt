find_package(GTest REQUIRED)
include(GoogleTest)

# Where the public recordings live (beside the checkout); tests that need them skip, saying
# so, when the folder is absent.
set(PLUMB_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Public recordings")

file(GLOB_RECURSE PLUMB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(plumb_tests ${PLUMB_TEST_SOURCES} support/test_support.cpp
  view/view_support.cpp)
target_include_directories(plumb_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/src)  # a few internal solvers are checked against their Ceres versions
target_link_libraries(plumb_tests PRIVATE plumb::plumb GTest::gtest GTest::gtest_main fmt::fmt
  yaml-cpp  # yaml-cpp reads back the --json summaries
  ${SQLite3_LIBRARIES})  # the calibration store's tests alter stores as another program would
target_include_directories(plumb_tests PRIVATE ${SQLite3_INCLUDE_DIRS})
target_compile_definitions(plumb_tests PRIVATE
  PLUMB_SHARED_DATA="${PLUMB_SHARED_DATA}"
  PLUMB_CLI="$<TARGET_FILE:plumb_cli>"
  PLUMB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(plumb_tests plumb_cli)
if(PLUMB_PCH)
  target_precompile_headers(plumb_tests PRIVATE <gtest/gtest.h> <Eigen/Dense> <Eigen/Geometry>
    <fmt/format.h> <cmath> <optional> <random> <string> <vector>)
endif()
gtest_discover_tests(plumb_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The installed package: a consumer project built against `cmake --install`'s prefix with
# find_package(plumb) (tests/install/consumer_test.sh).
if(PLUMB_MASTER_PROJECT)
  add_test(NAME install.ConsumerProjectCalibratesLikeTheCli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR} $<TARGET_FILE:plumb_cli>)
  set_tests_properties(install.ConsumerProjectCalibratesLikeTheCli PROPERTIES TIMEOUT 300)
endif()

# Lint: functions a reader can hold in their head, a CLI without algorithms, one-way layers.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME lint.FunctionLength
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/function_length.py 120
            ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/apps)
  # Stages read only what lies upstream: no cycle among the folders' includes.
  add_test(NAME lint.IncludeGraph
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/include_graph.py ${PROJECT_SOURCE_DIR})
endif()
# Documentation that is run: every output README.md and docs/ show is what its command prints
# (tools/doc_outputs.py update rewrites them), and a figure edited by hand fails the check.
if(Python3_Interpreter_FOUND)
  add_test(NAME docs.ShownOutputsArePrinted
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/doc_outputs.py
            --plumb $<TARGET_FILE:plumb_cli> check)
  add_test(NAME docs.AHandEditedFigureFails
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/doc_outputs.py
            --plumb $<TARGET_FILE:plumb_cli> self-test)
  set_tests_properties(docs.ShownOutputsArePrinted docs.AHandEditedFigureFails PROPERTIES TIMEOUT 300)
endif()
add_test(NAME lint.AppsCallNoCalibrator
  COMMAND bash ${PROJECT_SOURCE_DIR}/tools/apps_call_no_calibrator.sh ${PROJECT_SOURCE_DIR})
# Every output through io::AtomicFile; the check refuses a tree that writes a file directly.
add_test(NAME lint.OutputsThroughAtomicFile
  COMMAND bash ${PROJECT_SOURCE_DIR}/tools/outputs_through_atomic_file.sh ${PROJECT_SOURCE_DIR})
add_test(NAME lint.AWriteOutsideAtomicFileFails
  COMMAND bash ${PROJECT_SOURCE_DIR}/tools/outputs_through_atomic_file.sh
          ${CMAKE_CURRENT_SOURCE_DIR}/lint/writes_directly)
set_tests_properties(lint.AWriteOutsideAtomicFileFails PROPERTIES
  PASS_REGULAR_EXPRESSION "outside io::AtomicFile.*src/writes_directly.cpp:5:")

# Bags (tests/bags/): fixtures written at test time by the real tools (python3-rosbag,
# @mcap/core and the ROS serialisation libraries from npm, sql.js), then read back. The
# fixture step skips, saying why, when node or python3-rosbag is absent; the tests then skip.
set(PLUMB_BAG_FIXTURES ${CMAKE_CURRENT_BINARY_DIR}/bag_fixtures)
add_executable(plumb_bag_tests bags/bag_formats.cpp bags/shared_bags.cpp support/test_support.cpp)
target_include_directories(plumb_bag_tests PRIVATE ${PLUMB_ZSTD_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/src)  # the MCAP CRC: internal
target_link_libraries(plumb_bag_tests PRIVATE plumb::plumb GTest::gtest GTest::gtest_main
  fmt::fmt yaml-cpp
  ${PLUMB_ZSTD_LIBRARY})  # the codec tests compress their own input
target_compile_definitions(plumb_bag_tests PRIVATE
  PLUMB_SHARED_DATA="${PLUMB_SHARED_DATA}"
  PLUMB_CLI="$<TARGET_FILE:plumb_cli>"
  PLUMB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PLUMB_BAG_FIXTURES="${PLUMB_BAG_FIXTURES}")
add_dependencies(plumb_tests plumb_bag_tests)
add_test(NAME bags.MakeFixtures
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bags/make_fixtures.sh ${PLUMB_BAG_FIXTURES}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(bags.MakeFixtures PROPERTIES FIXTURES_SETUP plumb_bag_fixtures TIMEOUT 300)
gtest_discover_tests(plumb_bag_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED plumb_bag_fixtures)
