# Weights compiled in: the header hallucinate-embed makes from a golden file loads to the same network.
if(TARGET hallucinate-embed)
  set(_hl_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_weights.hpp)
  add_custom_command(OUTPUT ${_hl_embedded}
    COMMAND hallucinate-embed ${HALLUCINATE_GOLDEN_DIR}/authors_add_g2.safetensors ${_hl_embedded}
            --name embedded_weights
    DEPENDS hallucinate-embed ${HALLUCINATE_GOLDEN_DIR}/stamp
    COMMENT "hallucinate-embed: golden weights -> header")
  # The tool copies bytes, whatever the spec: a mixture head's file embeds the same way.
  set(_hl_embedded_mixture ${CMAKE_CURRENT_BINARY_DIR}/embedded_mixture_weights.hpp)
  add_custom_command(OUTPUT ${_hl_embedded_mixture}
    COMMAND hallucinate-embed ${HALLUCINATE_GOLDEN_DIR}/head_mixture2_authors_add_g2.safetensors
            ${_hl_embedded_mixture} --name embedded_mixture_weights
    DEPENDS hallucinate-embed ${HALLUCINATE_GOLDEN_DIR}/stamp
    COMMENT "hallucinate-embed: mixture head golden weights -> header")
  hallucinate_test(embedded_weights_test embed/embedded_weights_test.cpp ${_hl_embedded} ${_hl_embedded_mixture})
  target_include_directories(embedded_weights_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

  # --network: the paper's configuration with int8 and fp16 weights as compile-time networks.
  foreach(_storage int8 fp16)
    set(_hl_net_${_storage} ${CMAKE_CURRENT_BINARY_DIR}/embedded_${_storage}_network.hpp)
    add_custom_command(OUTPUT ${_hl_net_${_storage}}
      COMMAND hallucinate-embed ${HALLUCINATE_GOLDEN_DIR}/quant_paper_config0_${_storage}.safetensors
              ${_hl_net_${_storage}} --name embedded_${_storage}_network --network
      DEPENDS hallucinate-embed ${HALLUCINATE_GOLDEN_DIR}/stamp
      COMMENT "hallucinate-embed --network: ${_storage} golden weights -> header")
  endforeach()
  # --network of a mixture head whose file carries a risk calibration (risk_calibration.hpp).
  set(_hl_net_calibrated ${CMAKE_CURRENT_BINARY_DIR}/embedded_calibrated_network.hpp)
  add_custom_command(OUTPUT ${_hl_net_calibrated}
    COMMAND hallucinate-embed ${HALLUCINATE_GOLDEN_DIR}/head_mixture2_calibrated.safetensors
            ${_hl_net_calibrated} --name embedded_calibrated_network --network
    DEPENDS hallucinate-embed ${HALLUCINATE_GOLDEN_DIR}/stamp
    COMMENT "hallucinate-embed --network: calibrated mixture golden weights -> header")
  hallucinate_test(embedded_network_test embed/embedded_network_test.cpp ${_hl_net_int8} ${_hl_net_fp16}
                   ${_hl_net_calibrated})
  target_include_directories(embedded_network_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

  # The tool refuses what is not a weights file, and leaves no header behind.
  add_test(NAME embed_refuses_bad_file
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:hallucinate-embed> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/embed-bad
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed/refuses_bad_file.cmake)
endif()
