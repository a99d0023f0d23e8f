# The navigation benchmark (tools/navbench): fixed verdicts, a perfect model, determinism; and the
# program itself on a few scenarios per family with the shipped and the paper's models.
if(TARGET hallucinate-navbench)
  hallucinate_test(navbench_test ${CMAKE_CURRENT_LIST_DIR}/navbench_test.cpp)
  target_link_libraries(navbench_test PRIVATE hallucinate_navbench)
  add_test(NAME navbench_program
    COMMAND hallucinate-navbench --per-family 2 --markdown ${CMAKE_CURRENT_BINARY_DIR}/navbench_smoke.md)
  set_tests_properties(navbench_program PROPERTIES
    PASS_REGULAR_EXPRESSION "\\| ground truth \\| 0\\.0 % \\| 0\\.0 % \\| 0\\.0 % \\| 0\\.00 \\| 0\\.00 \\| 0\\.0000 \\|")
endif()
# The real-geometry test's casting (tools/navbench/real_geometry.py) on a synthetic cloud.
add_test(NAME navbench_real_geometry_test COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/real_geometry_test.py)
