# The planner figure (tools/planner): raw-scan path through the table, hallucinated path clear of it.
if(TARGET hallucinate_planner_figure)
  hallucinate_test(planner_test ${CMAKE_CURRENT_LIST_DIR}/planner_test.cpp)
  target_link_libraries(planner_test PRIVATE hallucinate_planner_figure)
  target_compile_definitions(planner_test PRIVATE HALLUCINATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
