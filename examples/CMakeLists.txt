# Examples; each is also built by the test suite so that none rots.

# control_loop: a 25 Hz loop with a statically allocated network stopping a simulated robot before a
# table top its laser misses. It runs the point model (weights/point.safetensors, Network<DefaultSpec>).
if(TARGET hallucinate_sim)
  add_executable(control_loop control_loop.cpp)
  target_link_libraries(control_loop PRIVATE hallucinate::hallucinate hallucinate_sim hallucinate_warnings)
  target_compile_definitions(control_loop PRIVATE
    HALLUCINATE_EXAMPLE_WEIGHTS="${PROJECT_SOURCE_DIR}/weights/point.safetensors")
  if(HALLUCINATE_BUILD_TESTS)
    # It runs (random golden weights, which see no table: only that the loop works, no sleeping).
    add_test(NAME control_loop_runs
             COMMAND control_loop ${CMAKE_BINARY_DIR}/golden/authors_add_g2.safetensors --cycles 40 --no-sleep)
    # With a perfect model (the simulator's ground truth) the loop must stop before the table.
    add_test(NAME control_loop_oracle_stops
             COMMAND control_loop ${CMAKE_BINARY_DIR}/golden/authors_add_g2.safetensors --oracle --no-sleep)
    set_tests_properties(control_loop_oracle_stops PROPERTIES PASS_REGULAR_EXPRESSION "stopped before the table")
    # On the raw laser alone the robot drives into the table top: the scene is a real test.
    add_test(NAME control_loop_laser_only_touches
             COMMAND control_loop ${CMAKE_BINARY_DIR}/golden/authors_add_g2.safetensors --laser-only --no-sleep)
    set_tests_properties(control_loop_laser_only_touches PROPERTIES WILL_FAIL TRUE)
    # With the point model it must stop before the table (exit 1 if it touches it).
    if(EXISTS ${PROJECT_SOURCE_DIR}/weights/point.safetensors)
      add_test(NAME control_loop_stops_before_table COMMAND control_loop --no-sleep)
      set_tests_properties(control_loop_stops_before_table PROPERTIES PASS_REGULAR_EXPRESSION "stopped before the table")
    else()
      message(STATUS "control_loop_stops_before_table: no weights/point.safetensors, test not added")
    endif()
  endif()
endif()
