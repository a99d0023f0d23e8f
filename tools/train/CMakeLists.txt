# hallucinate-train and hallucinate-eval: training and evaluation on this CPU, no Python.
# Both build with -O3 (and -march=native: the trainer is built on the robot it trains on); the
# library headers themselves force no flags on users.
option(HALLUCINATE_TRAIN_NATIVE "Build the trainer programs with -march=native" ON)

function(_hl_train_program name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE hallucinate::hallucinate hallucinate_warnings)
  find_package(Threads REQUIRED)
  target_link_libraries(${name} PRIVATE Threads::Threads)
  # -fno-math-errno: lets sqrt vectorise in Adam (no errno is ever read).
  target_compile_options(${name} PRIVATE -O3 -fno-math-errno)
  if(HALLUCINATE_TRAIN_NATIVE)
    target_compile_options(${name} PRIVATE -march=native)
  endif()
endfunction()

_hl_train_program(hallucinate-train train_main.cpp)
_hl_train_program(hallucinate-eval eval_main.cpp)
# hallucinate-label: fine-tuning pairs from a robot's recording (reads the recording format of
# tools/sim/include/hallucinate_sim/recording.hpp, std only).
_hl_train_program(hallucinate-label label_main.cpp)
target_link_libraries(hallucinate-label PRIVATE hallucinate_sim)
install(TARGETS hallucinate-train hallucinate-eval hallucinate-label RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(HALLUCINATE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(train_bench ${PROJECT_SOURCE_DIR}/bench/train_bench.cpp)
  target_link_libraries(train_bench PRIVATE hallucinate::hallucinate benchmark::benchmark)
  target_compile_options(train_bench PRIVATE -O3 -march=native -fno-math-errno)
endif()
