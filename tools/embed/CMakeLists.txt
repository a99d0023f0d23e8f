# hallucinate-embed: a .safetensors file -> a C++ header with the bytes as constexpr data, or (--network)
# the loaded network as a compile-time constant (weights in flash). It reads the file's shape as the
# CLI does (tools/cli/shape.cpp) but compiles no model.
add_executable(hallucinate-embed embed.cpp ${PROJECT_SOURCE_DIR}/tools/cli/shape.cpp)
target_include_directories(hallucinate-embed PRIVATE ${PROJECT_SOURCE_DIR}/tools/cli)
target_link_libraries(hallucinate-embed PRIVATE hallucinate::hallucinate hallucinate_warnings)
install(TARGETS hallucinate-embed)
