# hallucinate-embed: a .safetensors file -> a C++ header with the bytes as constexpr data (weights in flash).
add_executable(hallucinate-embed embed.cpp)
target_link_libraries(hallucinate-embed PRIVATE hallucinate::hallucinate hallucinate_warnings)
install(TARGETS hallucinate-embed)
