# Specs that must not compile, each with the words its error must print (which layer, which lengths).
# A test passes when the compiler's output matches; CMake ignores the exit code then.
function(hallucinate_compile_fail name source regex)
  add_test(NAME compile_fail_${name}
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only
            -I${PROJECT_SOURCE_DIR}/include -I${EIGEN3_INCLUDE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/${source})
  set_tests_properties(compile_fail_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}")
endfunction()
hallucinate_compile_fail(lengths_do_not_close lengths_do_not_close.cpp
  "decoder_output_length_must_equal_beams<7, 128, 126>")
hallucinate_compile_fail(skip_shapes skip_shapes.cpp
  "skip_shapes_must_match<4, 22, 64, 2, 18, 64>")
hallucinate_compile_fail(padding_list_length padding_list_length.cpp
  "EncPad needs one padding per encoder layer")
hallucinate_compile_fail(padding_order padding_order.cpp
  "the padding lists must be EncoderPaddings<...>, DecoderPaddings<...>, OutputPaddings<...>, in that order")
hallucinate_compile_fail(scan_length scan_length.cpp
  "scan_length_must_equal_network_beams<128, 126>")
hallucinate_compile_fail(output_padding output_padding.cpp
  "output_padding_must_be_below_stride<4, 2, 2>")
hallucinate_compile_fail(one_core_hallucinator one_core_hallucinator.cpp
  "process\\(\\) on a SecondCore needs Hallucinator<Spec, MaxBeams, MaxLasers, 2>")
# The control: a valid spec in the same harness compiles (so the harness itself works).
add_test(NAME compile_ok_control
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -I${PROJECT_SOURCE_DIR}/include -I${EIGEN3_INCLUDE_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/control.cpp)
