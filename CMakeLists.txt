cmake_minimum_required(VERSION 3.22)
project(plumb VERSION 0.2.0 LANGUAGES CXX)

# Tests and install on by default only when plumb is the top-level project (fmt's habit).
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(PLUMB_MASTER_PROJECT ON)
else()
  set(PLUMB_MASTER_PROJECT OFF)
endif()
option(PLUMB_TESTS "Build the tests" ${PLUMB_MASTER_PROJECT})
option(PLUMB_BENCH "Build the benchmarks" ${PLUMB_MASTER_PROJECT})
option(PLUMB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Precompiled headers for what nearly every file includes (Eigen above all): parsed once per
# target instead of once per file, about 1.3 s of each file's compile on two cores.
option(PLUMB_PCH "Precompile the common third-party headers" ON)
# The Python module (python/): built when pybind11, Python's headers and NumPy are found.
option(PLUMB_PYTHON "Build the Python module plumb (python/)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(PLUMB_SANITIZE)
  # UndefinedBehaviorSanitizer without its alignment, null and object-size checks: a null or
  # out-of-bounds access is AddressSanitizer's to catch, and those checks in Eigen's inlined
  # code were a third of the sanitized build's time. The fuzz targets keep them (fuzz/).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=alignment,null,object-size
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_path(FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h REQUIRED)
# The bag readers (src/io/bag/): SQLite for rosbag2's .db3, the chunk decompressors of ROS 1
# bags (bz2, LZ4 frame) and MCAP (zstd, LZ4 frame), zlib's CRC-32. Linked by path, so the
# installed package's consumers need no find_package of their own for them.
find_package(SQLite3 REQUIRED)
find_package(BZip2 REQUIRED)
find_package(ZLIB REQUIRED)
find_library(PLUMB_ZSTD_LIBRARY zstd REQUIRED)
find_library(PLUMB_LZ4_LIBRARY lz4 REQUIRED)
find_path(PLUMB_ZSTD_INCLUDE_DIR zstd.h REQUIRED)
find_path(PLUMB_LZ4_INCLUDE_DIR lz4frame.h REQUIRED)
set(PLUMB_BAG_LIBRARIES ${SQLite3_LIBRARIES} ${BZIP2_LIBRARIES} ${ZLIB_LIBRARIES}
  ${PLUMB_ZSTD_LIBRARY} ${PLUMB_LZ4_LIBRARY})
set(PLUMB_BAG_INCLUDE_DIRS ${SQLite3_INCLUDE_DIRS} ${BZIP2_INCLUDE_DIR} ${ZLIB_INCLUDE_DIRS}
  ${PLUMB_ZSTD_INCLUDE_DIR} ${PLUMB_LZ4_INCLUDE_DIR})

# The live page's server (src/view/): cpp-httplib, compiled with the definitions its library
# was built with (pkg-config's), linked by path like the bag libraries.
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLUMB_HTTPLIB REQUIRED cpp-httplib)
find_library(PLUMB_HTTPLIB_LIBRARY cpp-httplib HINTS ${PLUMB_HTTPLIB_LIBRARY_DIRS} REQUIRED)

# The live page's static files (web/live/), built into the library as one generated source.
set(PLUMB_PAGE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/web/live/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/web/live/live.js ${CMAKE_CURRENT_SOURCE_DIR}/web/live/live.css)
set(PLUMB_PAGE_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/page_files.cpp)
string(REPLACE ";" "|" plumb_page_list "${PLUMB_PAGE_FILES}")
add_custom_command(OUTPUT ${PLUMB_PAGE_SOURCE}
  COMMAND ${CMAKE_COMMAND} -DOUT=${PLUMB_PAGE_SOURCE} -DFILES=${plumb_page_list}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${PLUMB_PAGE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding the live page (web/live/)" VERBATIM)

# The library: every algorithm lives here. One folder per area (see README "Layout").
file(GLOB_RECURSE PLUMB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(plumb ${PLUMB_SOURCES} ${PLUMB_PAGE_SOURCE})
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/view/live_server.cpp PROPERTIES
  COMPILE_OPTIONS "${PLUMB_HTTPLIB_CFLAGS_OTHER}" SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(${PLUMB_PAGE_SOURCE} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
add_library(plumb::plumb ALIAS plumb)
target_compile_features(plumb PUBLIC cxx_std_20)
target_include_directories(plumb
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${FAST_FLOAT_INCLUDE_DIR} ${PLUMB_BAG_INCLUDE_DIRS})
target_link_libraries(plumb PUBLIC Eigen3::Eigen PRIVATE fmt::fmt)
target_link_libraries(plumb PRIVATE ${PLUMB_HTTPLIB_LIBRARY} Threads::Threads)
# Ceres, yaml-cpp and the bag libraries: shared, or their archives for an executable that asks
# (plumb_link_static_deps, cmake/StaticDeps.cmake). The property is read from the target being
# linked; compiling plumb itself always sees the shared targets' include paths.
include(cmake/StaticDeps.cmake)
set(PLUMB_SHARED_DEPS Ceres::ceres yaml-cpp ${PLUMB_BAG_LIBRARIES})
if(PLUMB_STATIC_LINK_LIBRARIES)
  set(plumb_static "$<BOOL:$<TARGET_PROPERTY:PLUMB_STATIC_DEPS>>")
  # The archives' paths are this machine's: kept out of the installed package's targets.
  target_link_libraries(plumb PRIVATE "$<$<NOT:${plumb_static}>:${PLUMB_SHARED_DEPS}>"
    "$<BUILD_INTERFACE:$<${plumb_static}:${PLUMB_STATIC_LINK_LIBRARIES}>>")
else()
  target_link_libraries(plumb PRIVATE ${PLUMB_SHARED_DEPS})
endif()
target_compile_definitions(plumb PUBLIC PLUMB_VERSION="${PROJECT_VERSION}")
target_compile_options(plumb PRIVATE -Wall -Wextra -Wpedantic)
if(PLUMB_PCH)
  target_precompile_headers(plumb PRIVATE <Eigen/Dense> <Eigen/Geometry> <fmt/format.h>
    <algorithm> <cmath> <functional> <optional> <string> <vector>)
endif()

# The command-line tool: a thin layer over the library.
file(GLOB PLUMB_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/plumb/*.cpp)
add_executable(plumb_cli ${PLUMB_APP_SOURCES})
set_target_properties(plumb_cli PROPERTIES OUTPUT_NAME plumb)
target_link_libraries(plumb_cli PRIVATE plumb::plumb CLI11::CLI11 fmt::fmt)
plumb_link_static_deps(plumb_cli)
target_compile_options(plumb_cli PRIVATE -Wall -Wextra -Wpedantic)
if(PLUMB_PCH)
  target_precompile_headers(plumb_cli PRIVATE <CLI/CLI.hpp> <Eigen/Dense> <fmt/format.h>
    <optional> <string> <vector>)
endif()

# The interpreter the Python module is built for and tested with: the one given
# (-DPython3_EXECUTABLE=...), else the system's /usr/bin/python3 when it has NumPy (a pyenv or
# venv python3 first on PATH often has not), else whatever FindPython finds.
if(PLUMB_PYTHON AND NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  execute_process(COMMAND /usr/bin/python3 -c "import numpy" RESULT_VARIABLE plumb_numpy_rc
    OUTPUT_QUIET ERROR_QUIET)
  if(plumb_numpy_rc EQUAL 0)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter")
  endif()
endif()

if(PLUMB_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(fuzz)  # libFuzzer targets and their bounded runs (PLUMB_FUZZ, clang)
endif()
if(PLUMB_PYTHON)
  add_subdirectory(python)
endif()
if(PLUMB_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

if(PLUMB_MASTER_PROJECT)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS plumb EXPORT plumbTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(TARGETS plumb_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/plumb DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT plumbTargets NAMESPACE plumb:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plumb)
  configure_package_config_file(cmake/plumbConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/plumbConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plumb)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/plumbConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/plumbConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/plumbConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plumb)
endif()
