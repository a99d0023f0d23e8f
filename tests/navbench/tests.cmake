# The navigation benchmark (tools/navbench): fixed verdicts, a perfect model, determinism; and the
# program itself on a few scenarios per family with the shipped and the paper's models.
if(TARGET hallucinate-navbench)
  hallucinate_test(navbench_test ${CMAKE_CURRENT_LIST_DIR}/navbench_test.cpp)
  target_link_libraries(navbench_test PRIVATE hallucinate_navbench)
  add_test(NAME navbench_program
    COMMAND hallucinate-navbench --per-family 2 --markdown ${CMAKE_CURRENT_BINARY_DIR}/navbench_smoke.md)
  set_tests_properties(navbench_program PROPERTIES
    PASS_REGULAR_EXPRESSION "\\| ground truth \\| 0\\.0 % \\| 0\\.0 % \\| 0\\.0 % \\| 0\\.00 \\| 0\\.00 \\| 0\\.0000 \\|")
  # A model against itself, scenario by scenario: no difference and no error, in every column.
  add_test(NAME navbench_paired_self
    COMMAND hallucinate-navbench --per-family 2 --no-default-models --weights ${PROJECT_SOURCE_DIR}/weights/default.safetensors
            --name base --weights ${PROJECT_SOURCE_DIR}/weights/default.safetensors --name again)
  set_tests_properties(navbench_paired_self PROPERTIES
    PASS_REGULAR_EXPRESSION "#### Against base, scenario by scenario[^\n]*\n\n[^\n]*\n[^\n]*\n\\| again \\| 126 beams \\| \\+0\\.0 ± 0\\.0 \\(0/0\\) / \\+0\\.0 ± 0\\.0 \\(0/0\\) \\| \\+0\\.0 ± 0\\.0 \\(0/0\\) / \\+0\\.0 ± 0\\.0 \\(0/0\\) \\|\n\\| again \\| 541 beams \\| \\+0\\.0 ± 0\\.0 \\(0/0\\) / \\+0\\.0 ± 0\\.0 \\(0/0\\) \\| \\+0\\.0 ± 0\\.0 \\(0/0\\) / \\+0\\.0 ± 0\\.0 \\(0/0\\) \\|\n")
  # Bad input: one line naming it, no tables.
  add_test(NAME navbench_bad_count COMMAND hallucinate-navbench --per-family 0)
  set_tests_properties(navbench_bad_count PROPERTIES
    PASS_REGULAR_EXPRESSION "^hallucinate-navbench: --per-family '0' is not a whole number in \\[1, 100000\\]\n$")
  add_test(NAME navbench_missing_weights COMMAND hallucinate-navbench --weights ${CMAKE_CURRENT_BINARY_DIR}/no-such.safetensors)
  set_tests_properties(navbench_missing_weights PROPERTIES
    PASS_REGULAR_EXPRESSION "^hallucinate-navbench: cannot read weights '[^']*no-such.safetensors': No such file or directory\n$")
  # --risk: only after a --weights of a distributional model, and only probabilities.
  add_test(NAME navbench_risk_on_point_model
           COMMAND hallucinate-navbench --weights ${PROJECT_SOURCE_DIR}/weights/paper_config0.safetensors --risk 0.1)
  set_tests_properties(navbench_risk_on_point_model PROPERTIES
    PASS_REGULAR_EXPRESSION "^hallucinate-navbench: --risk needs a distributional head; '[^']*paper_config0.safetensors' is a point model\n$")
  add_test(NAME navbench_bad_risk
           COMMAND hallucinate-navbench --weights ${PROJECT_SOURCE_DIR}/weights/default.safetensors --risk 0.1,1.5)
  set_tests_properties(navbench_bad_risk PROPERTIES
    PASS_REGULAR_EXPRESSION "^hallucinate-navbench: --risk '1.5' is not a probability in \\[0.001, 0.999\\]\n$")
  add_test(NAME navbench_risk_not_a_number
           COMMAND hallucinate-navbench --weights ${PROJECT_SOURCE_DIR}/weights/default.safetensors --risk 0.2x)
  set_tests_properties(navbench_risk_not_a_number PROPERTIES
    PASS_REGULAR_EXPRESSION "^hallucinate-navbench: --risk '0.2x' is not a probability in \\[0.001, 0.999\\]\n$")
  # --far: D:B levels after a distributional model's --weights, never below its risk level; every
  # pair of the --risk and --far lists is a row.
  add_test(NAME navbench_far_rows
           COMMAND hallucinate-navbench --no-default-models --per-family 1 --weights ${PROJECT_SOURCE_DIR}/weights/default.safetensors
                   --name m --risk 0.2,0.3 --far off,3:0.5)
  set_tests_properties(navbench_far_rows PROPERTIES
    PASS_REGULAR_EXPRESSION "\\| m a=0\\.2 \\|.*\\| m a=0\\.2 far=3:0\\.5 \\|.*\\| m a=0\\.3 \\|.*\\| m a=0\\.3 far=3:0\\.5 \\|")
  add_test(NAME navbench_far_on_point_model
           COMMAND hallucinate-navbench --weights ${PROJECT_SOURCE_DIR}/weights/paper_config0.safetensors --far 3:0.5)
  set_tests_properties(navbench_far_on_point_model PROPERTIES
    PASS_REGULAR_EXPRESSION "^hallucinate-navbench: --far needs a distributional head; '[^']*paper_config0.safetensors' is a point model\n$")
  add_test(NAME navbench_bad_far
           COMMAND hallucinate-navbench --weights ${PROJECT_SOURCE_DIR}/weights/default.safetensors --far 3:0.5,3)
  set_tests_properties(navbench_bad_far PROPERTIES
    PASS_REGULAR_EXPRESSION "^hallucinate-navbench: --far '3': D:B expected, beyond D metres \\(> 0\\) the risk level B in \\[0.001, 0.999\\], e.g. 3:0.5; or off\n$")
  add_test(NAME navbench_far_below_risk
           COMMAND hallucinate-navbench --weights ${PROJECT_SOURCE_DIR}/weights/default.safetensors --risk 0.4 --far 3:0.3)
  set_tests_properties(navbench_far_below_risk PROPERTIES
    PASS_REGULAR_EXPRESSION "^hallucinate-navbench: --far 3:0.3 with risk 0.4 for '[^']*default.safetensors': the far level must be at least the risk level\n$")
  # --laser-range: a number of metres the simulated laser can have, nothing after it.
  foreach(_bad 5.6m nan 0.4 31)
    add_test(NAME navbench_bad_laser_range_${_bad} COMMAND hallucinate-navbench --laser-range ${_bad})
    set_tests_properties(navbench_bad_laser_range_${_bad} PROPERTIES
      PASS_REGULAR_EXPRESSION "^hallucinate-navbench: --laser-range '${_bad}' is not a range in metres in \\[0.5, 30\\]\n$")
  endforeach()
endif()
# The real-geometry test's casting (tools/navbench/real_geometry.py) on a synthetic cloud.
add_test(NAME navbench_real_geometry_test COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/real_geometry_test.py)
# The doorway-ambiguity bound (tools/navbench/ambiguity.py) on hand-made doorways.
add_test(NAME navbench_ambiguity_test COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/ambiguity_test.py)
