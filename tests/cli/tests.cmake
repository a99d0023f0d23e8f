# The `hallucinate` program: PyTorch parity in raw mode, every input format, every error, exit codes.
if(TARGET hallucinate_cli)
  set(_cli_tests ${CMAKE_CURRENT_LIST_DIR})
  if(HALLUCINATE_TOOLS_DISPATCH)  # they compare the CLI's bits with their own: the same width
    list(APPEND HALLUCINATE_DISPATCH_TESTS cli_parity_test cli_errors_test cli_formats_test)
  endif()
  foreach(_t cli_parity_test cli_errors_test cli_formats_test)
    hallucinate_test(${_t} ${_cli_tests}/${_t}.cpp)
    add_dependencies(${_t} hallucinate_cli)
    target_compile_definitions(${_t} PRIVATE HALLUCINATE_CLI="$<TARGET_FILE:hallucinate_cli>"
                                             HALLUCINATE_CLI_SCRATCH="${CMAKE_CURRENT_BINARY_DIR}/cli_scratch/${_t}")
  endforeach()
endif()
