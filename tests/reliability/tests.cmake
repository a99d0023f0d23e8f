# Reliability tests (issue 8): hostile input, truncated and bit-flipped weights files, threads, timing,
# known gaps in the core, and the committed fuzz corpora replayed through their harnesses.
set(_hl_rel ${CMAKE_CURRENT_LIST_DIR})

hallucinate_test(hostile_input_test ${_hl_rel}/hostile_input_test.cpp)
hallucinate_test(truncation_test ${_hl_rel}/truncation_test.cpp)
hallucinate_test(known_gaps_test ${_hl_rel}/known_gaps_test.cpp)
hallucinate_test(thread_test ${_hl_rel}/thread_test.cpp)
# ctest -j: the longest tests under the sanitizers start first (77 s and 42 s there).
set_tests_properties(truncation_test PROPERTIES COST 500)
set_tests_properties(thread_test PROPERTIES COST 300)
find_package(Threads REQUIRED)
target_link_libraries(thread_test PRIVATE Threads::Threads)
foreach(_t hostile_input_test truncation_test known_gaps_test thread_test)
  # weights/point.safetensors is used when it exists (support.hpp).
  target_compile_definitions(${_t} PRIVATE HALLUCINATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# One replay test per harness: tests/fuzz/<name>_fuzz.cpp with its corpus tests/fuzz/corpus/<name>/.
# A new harness (and corpus folder) is picked up here and by tests/fuzz/CMakeLists.txt by itself.
file(GLOB _hl_fuzz_harnesses ${_hl_rel}/../fuzz/*_fuzz.cpp)
foreach(_h ${_hl_fuzz_harnesses})
  get_filename_component(_name ${_h} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" _name ${_name})
  hallucinate_test(fuzz_replay_${_name} ${_h} ${_hl_rel}/../fuzz/replay_test.cpp)
  get_filename_component(_corpus ${_hl_rel}/../fuzz/corpus/${_name} ABSOLUTE)
  target_compile_definitions(fuzz_replay_${_name} PRIVATE HALLUCINATE_FUZZ_NAME="${_name}"
                                                           HALLUCINATE_FUZZ_CORPUS="${_corpus}")
endforeach()
