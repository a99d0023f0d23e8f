# Data-independent time: callgrind counts the instructions of infer for several input kinds.
add_executable(instruction_count timing/instruction_count.cpp)
target_link_libraries(instruction_count PRIVATE hallucinate::hallucinate)
target_compile_options(instruction_count PRIVATE -O2 -march=x86-64-v3)  # no AVX-512 for valgrind 3.19
add_dependencies(instruction_count hallucinate_goldens)
add_test(NAME infer_instruction_count_is_data_independent
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/timing/instruction_count.sh $<TARGET_FILE:instruction_count>
          ${HALLUCINATE_GOLDEN_DIR}/authors_add_g2.safetensors ${CMAKE_CURRENT_BINARY_DIR}/callgrind)
# The distributional heads: their decode, quantile (a mixture's bisection), probability_within, spread.
foreach(_hl_head laplace mixture)
  if(_hl_head STREQUAL "laplace")
    set(_hl_head_weights head_laplace_authors_add_g2)
  else()
    # with a risk calibration (risk_calibration.hpp): hallucinate_at_risk and asked_levels read through it
    set(_hl_head_weights head_mixture2_calibrated)
  endif()
  add_test(NAME ${_hl_head}_head_instruction_count_is_data_independent
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/timing/instruction_count.sh $<TARGET_FILE:instruction_count>
            ${HALLUCINATE_GOLDEN_DIR}/${_hl_head_weights}.safetensors ${CMAKE_CURRENT_BINARY_DIR}/callgrind-${_hl_head}
            ${_hl_head})
endforeach()
# fp16 and int8 weights (layers/weight_storage.hpp): their loads and epilogue, on the paper's configuration.
foreach(_hl_storage fp16 int8)
  add_test(NAME ${_hl_storage}_instruction_count_is_data_independent
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/timing/instruction_count.sh $<TARGET_FILE:instruction_count>
            ${HALLUCINATE_GOLDEN_DIR}/quant_paper_config0_${_hl_storage}.safetensors
            ${CMAKE_CURRENT_BINARY_DIR}/callgrind-${_hl_storage} ${_hl_storage})
endforeach()
# The scan front end with both risk levels (scan::Options::far_risk / far_from), the sanitiser, the
# window blending, fusion, spread and P(within): process() on an S300 through the calibrated mixture,
# for every reading kind, with far_from at 3 m (walls: some beams beyond it, some within), beyond every
# beam (near) and below every beam (far); the program checks each of those three premises.
add_test(NAME front_end_far_risk_instruction_count_is_data_independent
  COMMAND ${CMAKE_COMMAND} -E env "HALLUCINATE_KINDS=walls near far zeros ones nan inf denormal huge"
          ${CMAKE_CURRENT_SOURCE_DIR}/timing/instruction_count.sh $<TARGET_FILE:instruction_count>
          ${HALLUCINATE_GOLDEN_DIR}/head_mixture2_calibrated.safetensors ${CMAKE_CURRENT_BINARY_DIR}/callgrind-front-end
          front_end)
