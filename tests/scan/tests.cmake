# Issue 3: the scan front end (include/hallucinate/scan) and the log parsers (include/hallucinate/formats).
# Included from tests/CMakeLists.txt, so source paths are relative to tests/.

# The front-end headers must compile warning-free under the strict set; -Werror makes that a build failure.
add_library(hallucinate_scan_strict OBJECT scan/strict_headers.cpp)
target_link_libraries(hallucinate_scan_strict PRIVATE hallucinate::hallucinate)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(hallucinate_scan_strict PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)
endif()

function(hallucinate_scan_test name)
  hallucinate_test(${name} ${ARGN})
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${name} PRIVATE -Wconversion -Wshadow)
  endif()
endfunction()

hallucinate_scan_test(scan_sanitise_test scan/sanitise_test.cpp)
hallucinate_scan_test(scan_grid_windows_test scan/grid_windows_test.cpp)
hallucinate_scan_test(scan_hallucinator_test scan/hallucinator_test.cpp)
hallucinate_scan_test(scan_seam_test scan/seam_test.cpp)
hallucinate_scan_test(scan_ring_test scan/ring_test.cpp)
find_package(Threads REQUIRED)
target_link_libraries(scan_ring_test PRIVATE Threads::Threads)
hallucinate_scan_test(scan_formats_test scan/formats_test.cpp)
hallucinate_scan_test(scan_risk_test scan/risk_test.cpp)

# Every scan of the real CARMEN logs, in a binary of its own (it replaces the global operator new).
# The logs are gzip files in ../shared: a fixture unpacks them with gzip into the build tree.
set(_hl_scan_logs ${CMAKE_BINARY_DIR}/scan-logs)
add_test(NAME scan_logs_unpack
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${HALLUCINATE_SHARED_DIR}/data/real-scans -DDESTINATION=${_hl_scan_logs}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/scan/unpack_logs.cmake)
set_tests_properties(scan_logs_unpack PROPERTIES FIXTURES_SETUP scan_logs)
hallucinate_scan_test(scan_real_logs_test scan/real_logs_test.cpp)
target_compile_definitions(scan_real_logs_test PRIVATE HALLUCINATE_SCAN_LOG_DIR="${_hl_scan_logs}")
set_tests_properties(scan_real_logs_test PROPERTIES FIXTURES_REQUIRED scan_logs)

# The README's scan example: the ```cpp block after <!-- scan-example -->; this compiles and runs it.
set(_hl_snippet_md ${PROJECT_SOURCE_DIR}/README.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_hl_snippet_md})
file(READ ${_hl_snippet_md} _hl_snippet_text)
string(REGEX MATCH "<!-- scan-example -->[\r\n]+```cpp[\r\n]+(.*)" _hl_snippet_rest "${_hl_snippet_text}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "README.md has no ```cpp block after <!-- scan-example -->")
endif()
string(FIND "${CMAKE_MATCH_1}" "```" _hl_snippet_end)
string(SUBSTRING "${CMAKE_MATCH_1}" 0 ${_hl_snippet_end} _hl_snippet)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/scan_snippet/readme_scan_snippet.inc "${_hl_snippet}")
# The promise is ten lines of code: includes, blank lines and comment lines are not counted.
string(REPLACE ";" "," _hl_snippet_lines "${_hl_snippet}")  # a ';' would split a CMake list
string(REGEX REPLACE "\n" ";" _hl_snippet_lines "${_hl_snippet_lines}")
set(_hl_code_lines 0)
foreach(_line IN LISTS _hl_snippet_lines)
  if(NOT _line MATCHES "^[ \t]*$" AND NOT _line MATCHES "^[ \t]*//" AND NOT _line MATCHES "^#include")
    math(EXPR _hl_code_lines "${_hl_code_lines} + 1")
  endif()
endforeach()
if(_hl_code_lines GREATER 10)
  message(FATAL_ERROR "README.md scan example: ${_hl_code_lines} lines of code; the README promises 10")
endif()
hallucinate_scan_test(scan_readme_snippet scan/readme_snippet.cpp)
target_include_directories(scan_readme_snippet PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/scan_snippet)
