# Google Benchmark suite, one binary so that every figure comes from the same run. Built with
# -O3 -march=native: the library itself never forces architecture flags on its users.
find_package(benchmark REQUIRED)

set(HALLUCINATE_BENCH_FLAGS -O3 -march=native)
add_executable(hallucinate_bench core_bench.cpp)
target_link_libraries(hallucinate_bench PRIVATE hallucinate::hallucinate benchmark::benchmark)
target_compile_options(hallucinate_bench PRIVATE ${HALLUCINATE_BENCH_FLAGS})
target_compile_definitions(hallucinate_bench PRIVATE HALLUCINATE_GOLDEN_DIR="${CMAKE_BINARY_DIR}/golden")
if(TARGET hallucinate_goldens)
  add_dependencies(hallucinate_bench hallucinate_goldens)
endif()
