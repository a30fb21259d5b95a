# libFuzzer targets for every reader (see fuzz_support.hpp for what counts as a finding),
# each also a CTest entry that runs it for PLUMB_FUZZ_SECONDS from seeds make_seeds.sh
# generates. Needs clang: on by default when the compiler can link -fsanitize=fuzzer.

include(CheckCXXSourceCompiles)
set(plumb_fuzz_default OFF)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
  check_cxx_source_compiles([[
    #include <cstddef>
    #include <cstdint>
    extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
  ]] PLUMB_LIBFUZZER_LINKS)
  unset(CMAKE_REQUIRED_FLAGS)
  if(PLUMB_LIBFUZZER_LINKS)
    set(plumb_fuzz_default ON)
  endif()
endif()
option(PLUMB_FUZZ "Build the libFuzzer targets and their bounded CTest runs (needs clang)"
  ${plumb_fuzz_default})
set(PLUMB_FUZZ_SECONDS 15 CACHE STRING "Seconds each fuzz target runs under ctest")
if(NOT PLUMB_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PLUMB_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
endif()

# The readers and what they use (core, io, models, the imu_tk format, the line parser) compiled once more with coverage
# instrumentation for libFuzzer and with AddressSanitizer and UndefinedBehaviorSanitizer,
# so the normal library stays as it is.
file(GLOB PLUMB_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/core/*.cpp ${PROJECT_SOURCE_DIR}/src/io/*.cpp
  ${PROJECT_SOURCE_DIR}/src/io/bag/*.cpp ${PROJECT_SOURCE_DIR}/src/io/ulog/*.cpp
  ${PROJECT_SOURCE_DIR}/src/io/dataflash/*.cpp
  ${PROJECT_SOURCE_DIR}/src/models/*.cpp ${PROJECT_SOURCE_DIR}/src/formats/imu_tk.cpp
  ${PROJECT_SOURCE_DIR}/src/capture/line_parser.cpp)
add_library(plumb_fuzz_readers STATIC ${PLUMB_FUZZ_LIB_SOURCES})
target_compile_features(plumb_fuzz_readers PUBLIC cxx_std_20)
target_include_directories(plumb_fuzz_readers
  PUBLIC ${PROJECT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR}/src ${FAST_FLOAT_INCLUDE_DIR} ${PLUMB_BAG_INCLUDE_DIRS})
target_link_libraries(plumb_fuzz_readers PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt
  ${PLUMB_BAG_LIBRARIES})
target_compile_definitions(plumb_fuzz_readers PUBLIC PLUMB_VERSION="${PROJECT_VERSION}")
# Assertions on whatever the build type (-UNDEBUG): Eigen's checks find what a release
# build would let pass silently.
target_compile_options(plumb_fuzz_readers PUBLIC
  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -gline-tables-only -O1 -UNDEBUG)
target_link_options(plumb_fuzz_readers PUBLIC -fsanitize=address,undefined)

set(PLUMB_FUZZ_DIR ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME fuzz.seeds
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.sh ${PLUMB_FUZZ_DIR}
          $<TARGET_FILE:plumb_cli> ${PROJECT_SOURCE_DIR} ${PLUMB_SHARED_DATA})
set_tests_properties(fuzz.seeds PROPERTIES FIXTURES_SETUP plumb_fuzz_seeds TIMEOUT 300)

math(EXPR plumb_fuzz_timeout "${PLUMB_FUZZ_SECONDS} + 120")
foreach(name log_reader calibration_file imu_tk_calib line_parser mcap cdr rosbag2 ulog
    dataflash)
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE plumb_fuzz_readers)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)  # cdr: internal
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(plumb_tests fuzz_${name})
  # New inputs go to corpus/NAME (kept between runs), findings to artifacts/.
  add_test(NAME fuzz.${name}
    COMMAND fuzz_${name} -max_total_time=${PLUMB_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
            -max_len=65536 -print_final_stats=1 -artifact_prefix=${PLUMB_FUZZ_DIR}/artifacts/${name}-
            ${PLUMB_FUZZ_DIR}/corpus/${name} ${PLUMB_FUZZ_DIR}/seeds/${name})
  set_tests_properties(fuzz.${name} PROPERTIES FIXTURES_REQUIRED plumb_fuzz_seeds
    TIMEOUT ${plumb_fuzz_timeout} LABELS fuzz)
endforeach()
file(MAKE_DIRECTORY ${PLUMB_FUZZ_DIR}/artifacts)
