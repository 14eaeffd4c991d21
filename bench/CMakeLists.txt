# Google Benchmark suite: `make bench` runs build/bench/hmpc_bench.
# Speed is measured here, never asserted in tests.
find_package(benchmark REQUIRED)
file(GLOB HMPC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(hmpc_bench ${HMPC_BENCH_SOURCES})
# The levels (src/control/level.hpp) are private headers of the library:
# the build and solve benchmarks time them directly.
target_include_directories(hmpc_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hmpc_bench PRIVATE ${HMPC_WARNINGS})
target_compile_definitions(hmpc_bench PRIVATE HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hmpc_bench PRIVATE hmpc::hmpc benchmark::benchmark)
