file(GLOB PLUMB_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
add_executable(plumb_bench ${PLUMB_BENCH_SOURCES})
target_link_libraries(plumb_bench PRIVATE plumb::plumb benchmark::benchmark benchmark::benchmark_main fmt::fmt)
target_compile_definitions(plumb_bench PRIVATE PLUMB_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
# track_bench runs the tracking filter on the tests' simulations (tests/track/track_truth.hpp).
target_include_directories(plumb_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
