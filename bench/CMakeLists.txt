# Google Benchmark suite, one binary so that every figure comes from the same run. Built with
# -O3 -march=native: the library itself never forces architecture flags on its users.
find_package(benchmark REQUIRED)

set(HALLUCINATE_BENCH_FLAGS -O3 -march=native)
find_package(Threads REQUIRED)
add_executable(hallucinate_bench core_bench.cpp ring_bench.cpp storage_bench.cpp risk_bench.cpp)
target_link_libraries(hallucinate_bench PRIVATE hallucinate::hallucinate benchmark::benchmark Threads::Threads)
target_compile_options(hallucinate_bench PRIVATE ${HALLUCINATE_BENCH_FLAGS})
target_compile_definitions(hallucinate_bench PRIVATE HALLUCINATE_GOLDEN_DIR="${CMAKE_BINARY_DIR}/golden"
                           HALLUCINATE_SHIPPED_WEIGHTS="${PROJECT_SOURCE_DIR}/weights/default.safetensors")
# The same network built with the library's default flags (no -march), so that its run-time
# dispatch is timed against the -march=native build in the same run: a shared library whose symbols
# are hidden but its entry points (default_build.hpp), since the two builds' inline functions differ.
add_library(hallucinate_default_build SHARED default_build.cpp)
target_link_libraries(hallucinate_default_build PRIVATE hallucinate::hallucinate)
set_target_properties(hallucinate_default_build PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(hallucinate_bench PRIVATE hallucinate_default_build)
if(TARGET hallucinate_goldens)
  add_dependencies(hallucinate_bench hallucinate_goldens)
endif()

# libtorch, when Debian's libtorch-dev is installed: the TorchScript model is traced at build time.
find_package(Torch QUIET)
if(Torch_FOUND AND TARGET hallucinate_goldens)
  set(_hl_model ${CMAKE_CURRENT_BINARY_DIR}/authors_add_g2.pt)
  add_custom_command(OUTPUT ${_hl_model}
    COMMAND ${HALLUCINATE_PYTHON} ${PROJECT_SOURCE_DIR}/python/trace_model.py
            ${CMAKE_BINARY_DIR}/golden/authors_add_g2.safetensors ${_hl_model}
    DEPENDS hallucinate_goldens ${PROJECT_SOURCE_DIR}/python/trace_model.py
    COMMENT "PyTorch: tracing the reference model for the libtorch benchmark")
  add_custom_target(hallucinate_torchscript DEPENDS ${_hl_model})
  target_sources(hallucinate_bench PRIVATE libtorch_bench.cpp)
  target_link_libraries(hallucinate_bench PRIVATE ${TORCH_LIBRARIES})
  # Which BLAS libtorch will get: the alternative libblas.so.3 points to.
  get_filename_component(_hl_blas /usr/lib/x86_64-linux-gnu/libblas.so.3 REALPATH)
  target_compile_definitions(hallucinate_bench PRIVATE HALLUCINATE_TORCHSCRIPT_MODEL="${_hl_model}"
                             HALLUCINATE_BLAS_LABEL="BLAS ${_hl_blas}")
  add_dependencies(hallucinate_bench hallucinate_torchscript)
  message(STATUS "hallucinate: libtorch ${Torch_VERSION} found, the benchmark compares with it")
else()
  message(STATUS "hallucinate: libtorch not found, the benchmark runs without it")
endif()
