# hallucinate: the command-line program, and the run-time model library (every Table I spec for
# N = 126 and 128 behind one interface) that the planner figure and the ROS node share.

add_library(hallucinate_runtime STATIC
  models_authors_add.cpp models_authors_none.cpp models_paper_add.cpp models_paper_none.cpp models_heads.cpp
  models_smaller_weights.cpp
  shape.cpp weights.cpp scans.cpp npy.cpp svg.cpp files.cpp)
target_include_directories(hallucinate_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hallucinate_runtime PUBLIC hallucinate::hallucinate PRIVATE hallucinate_warnings)
set_target_properties(hallucinate_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The source tree's shipped model; an installed program looks in ../share/hallucinate first.
target_compile_definitions(hallucinate_runtime PRIVATE
  HALLUCINATE_SOURCE_WEIGHTS="${PROJECT_SOURCE_DIR}/weights/default.safetensors")
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  target_compile_options(hallucinate_runtime PRIVATE -O2)  # inference speed even in untyped builds
endif()

# The target is hallucinate_cli (the name `hallucinate` is the library's); the program is `hallucinate`.
add_executable(hallucinate_cli main.cpp options.cpp)
set_target_properties(hallucinate_cli PROPERTIES OUTPUT_NAME hallucinate)
target_link_libraries(hallucinate_cli PRIVATE hallucinate_runtime hallucinate_warnings)

install(TARGETS hallucinate_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/weights/default.safetensors ${PROJECT_SOURCE_DIR}/weights/MODEL_CARD.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hallucinate OPTIONAL)
