# hallucinate-sim: domain-randomised 2.5D indoor scenes -> (laser scan, ground truth) pairs.
# Header-only library (std only) + the generator program + its tests and benchmark.

add_library(hallucinate_sim INTERFACE)
add_library(hallucinate::sim ALIAS hallucinate_sim)
target_include_directories(hallucinate_sim INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/include)   # hallucinate/groundtruth/ (std-only, no Eigen needed)
target_compile_features(hallucinate_sim INTERFACE cxx_std_17)

add_executable(hallucinate-sim src/main.cpp)
target_link_libraries(hallucinate-sim PRIVATE hallucinate_sim hallucinate_warnings)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Generation speed matters (CI regenerates the dataset); optimise even in untyped builds.
  target_compile_options(hallucinate-sim PRIVATE -O2)
endif()

set(HALLUCINATE_SIM_RECIPES ${CMAKE_CURRENT_SOURCE_DIR}/recipes)
# `cmake --build BUILD --target sim-dataset` writes the default dataset and demo scenes into BUILD.
add_custom_target(sim-dataset
  COMMAND hallucinate-sim generate --recipe ${HALLUCINATE_SIM_RECIPES}/default.recipe --out ${CMAKE_BINARY_DIR}/dataset
  COMMAND hallucinate-sim demos --out ${CMAKE_BINARY_DIR}/dataset/demos
  DEPENDS hallucinate-sim
  COMMENT "Generating the default simulated dataset into ${CMAKE_BINARY_DIR}/dataset"
  VERBATIM)

if(HALLUCINATE_BUILD_TESTS)
  find_package(doctest REQUIRED)
  set(_sim_tests ${PROJECT_SOURCE_DIR}/tests/sim)
  file(GLOB _sim_test_sources CONFIGURE_DEPENDS ${_sim_tests}/*.cpp)
  add_executable(sim_tests ${_sim_test_sources})
  target_link_libraries(sim_tests PRIVATE hallucinate_sim hallucinate_warnings doctest::doctest)
  target_compile_definitions(sim_tests PRIVATE
    HALLUCINATE_SIM_RECIPES="${HALLUCINATE_SIM_RECIPES}"
    HALLUCINATE_SIM_TEST_DATA="${_sim_tests}/data"
    HALLUCINATE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    target_compile_options(sim_tests PRIVATE -O2)
  endif()
  add_test(NAME sim_tests COMMAND sim_tests)
  # The program itself: a bad recipe must fail with file:line and leave no output behind.
  add_test(NAME sim_cli_bad_recipe
    COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:hallucinate-sim> -DRECIPE=${_sim_tests}/data/unknown_key.recipe
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_bad_out -P ${_sim_tests}/cli_bad_recipe.cmake)
  add_test(NAME sim_default_recipe_generates
    COMMAND hallucinate-sim generate --recipe ${HALLUCINATE_SIM_RECIPES}/default.recipe
            --out ${CMAKE_CURRENT_BINARY_DIR}/default_dataset --quiet)
endif()

if(HALLUCINATE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(simulator_bench ${PROJECT_SOURCE_DIR}/bench/simulator_bench.cpp)
  target_link_libraries(simulator_bench PRIVATE hallucinate_sim benchmark::benchmark)
  target_compile_options(simulator_bench PRIVATE -O3 -march=native)
  target_compile_definitions(simulator_bench PRIVATE HALLUCINATE_SIM_RECIPES="${HALLUCINATE_SIM_RECIPES}")
endif()
