# hallucinate-planner: the paper's planner figure on the simulator's "table blocking a door" scene.
add_library(hallucinate_planner_figure STATIC figure_svg.cpp)
target_include_directories(hallucinate_planner_figure PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hallucinate_planner_figure PUBLIC hallucinate_runtime hallucinate_sim PRIVATE hallucinate_warnings)

add_executable(hallucinate-planner main.cpp)
target_link_libraries(hallucinate-planner PRIVATE hallucinate_planner_figure hallucinate_warnings)
install(TARGETS hallucinate-planner RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
