# libFuzzer builds of the harnesses: a project of its own, configured with clang by
# scripts/stages/30-fuzz.sh (cmake -S tests/fuzz -DCMAKE_CXX_COMPILER=clang++).
# Every <name>_fuzz.cpp here is one harness, fuzz_<name>, seeded from corpus/<name>/; to add one,
# drop in the file and its corpus folder (the ctest replay in tests/reliability picks it up too).
cmake_minimum_required(VERSION 3.16)
project(hallucinate_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# ASan + UBSan under the fuzzer: a bad read or UB is a crash the fuzzer keeps, not a silent pass.
set(_hl_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O2)
# Except infer: UBSan's checks in the convolution loops make it ten times slower (110 against 1400
# runs/s, measured), and infer has no data-dependent branch for coverage to guide, so the number of
# scans is what counts. UBSan sees the same code in the ASan+UBSan stage (corpus replay and
# hostile_input_test's random bit patterns).
set(_hl_fuzz_flags_infer -fsanitize=fuzzer,address -fno-omit-frame-pointer -g -O2)

file(GLOB _hl_harnesses ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
set(_hl_names "")
foreach(_h ${_hl_harnesses})
  get_filename_component(_name ${_h} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" _name ${_name})
  add_executable(fuzz_${_name} ${_h})
  set(_flags ${_hl_fuzz_flags})
  if(DEFINED _hl_fuzz_flags_${_name})
    set(_flags ${_hl_fuzz_flags_${_name}})
  endif()
  target_include_directories(fuzz_${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
  target_link_libraries(fuzz_${_name} PRIVATE Eigen3::Eigen)
  target_compile_options(fuzz_${_name} PRIVATE ${_flags} -Wall -Wextra -Wpedantic)
  target_link_options(fuzz_${_name} PRIVATE ${_flags})
  list(APPEND _hl_names ${_name})
endforeach()
# The list, for the stage script: one name per line.
string(REPLACE ";" "\n" _hl_lines "${_hl_names}")
file(WRITE ${CMAKE_BINARY_DIR}/harnesses.txt "${_hl_lines}\n")
