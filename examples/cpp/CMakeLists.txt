# A program that calibrates with plumb as a library, built against an installed plumb:
#   cmake --install build --prefix /tmp/plumb
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/tmp/plumb
#   cmake --build build-example && ./build-example/calibrate_log examples/mems_protocol.csv calib.yaml
cmake_minimum_required(VERSION 3.22)
project(plumb_example LANGUAGES CXX)
find_package(plumb REQUIRED)
add_executable(calibrate_log calibrate_log.cpp)
target_link_libraries(calibrate_log PRIVATE plumb::plumb)
