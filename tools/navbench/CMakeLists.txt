# hallucinate-navbench: the navigation benchmark (docs/navigation.md). The fixed planner's verdicts on
# the simulator's navigation scenarios, for the raw laser, the ground truth and any model.
add_library(hallucinate_navbench INTERFACE)
target_include_directories(hallucinate_navbench INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hallucinate_navbench INTERFACE hallucinate_planner_figure hallucinate_sim)

add_executable(hallucinate-navbench main.cpp)
target_link_libraries(hallucinate-navbench PRIVATE hallucinate_navbench hallucinate_warnings)
target_compile_definitions(hallucinate-navbench PRIVATE
  HALLUCINATE_PAPER_WEIGHTS="${PROJECT_SOURCE_DIR}/weights/paper_config0.safetensors"
  HALLUCINATE_POINT_WEIGHTS="${PROJECT_SOURCE_DIR}/weights/point.safetensors")
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  target_compile_options(hallucinate-navbench PRIVATE -O2)
endif()
install(TARGETS hallucinate-navbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
