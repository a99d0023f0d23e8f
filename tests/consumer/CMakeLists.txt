# A user's project: nothing but find_package and the imported target.
cmake_minimum_required(VERSION 3.16)
project(hallucinate_consumer CXX)
find_package(hallucinate 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hallucinate::hallucinate)
