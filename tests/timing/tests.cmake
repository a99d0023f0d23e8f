# Data-independent time: callgrind counts the instructions of infer for several input kinds.
add_executable(instruction_count timing/instruction_count.cpp)
target_link_libraries(instruction_count PRIVATE hallucinate::hallucinate)
target_compile_options(instruction_count PRIVATE -O2 -march=x86-64-v3)  # no AVX-512 for valgrind 3.19
add_dependencies(instruction_count hallucinate_goldens)
add_test(NAME infer_instruction_count_is_data_independent
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/timing/instruction_count.sh $<TARGET_FILE:instruction_count>
          ${HALLUCINATE_GOLDEN_DIR}/authors_add_g2.safetensors ${CMAKE_CURRENT_BINARY_DIR}/callgrind)
