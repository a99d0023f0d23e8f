# The Python module (tools/python/): each test_*.py is one ctest entry, run by Debian's interpreter
# with the build tree's package first on its path. Skips without the module (no pybind11).
if(TARGET hallucinate_python AND TARGET hallucinate_cli)
  file(GLOB _hl_py_tests ${CMAKE_CURRENT_LIST_DIR}/test_*.py)
  # test_lasers.py's reference: several lasers through scan::Hallucinator itself, not cli::Model.
  add_executable(python_multi_laser_reference ${CMAKE_CURRENT_LIST_DIR}/multi_laser_reference.cpp)
  target_link_libraries(python_multi_laser_reference PRIVATE hallucinate::hallucinate hallucinate_warnings)
  if(NOT HALLUCINATE_TOOLS_DISPATCH)  # the module's width, so the two can agree bit for bit
    target_compile_definitions(python_multi_laser_reference PRIVATE HALLUCINATE_NO_DISPATCH)
  endif()
  set(_hl_py_env
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python:${CMAKE_CURRENT_LIST_DIR}:${PROJECT_SOURCE_DIR}/python"
    "HALLUCINATE_GOLDEN_DIR=${HALLUCINATE_GOLDEN_DIR}"
    "HALLUCINATE_CLI=$<TARGET_FILE:hallucinate_cli>"
    "HALLUCINATE_MULTI_LASER_REFERENCE=$<TARGET_FILE:python_multi_laser_reference>"
    "HALLUCINATE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "HALLUCINATE_SHARED_DIR=${HALLUCINATE_SHARED_DIR}"
    "PYTHONDONTWRITEBYTECODE=1"
    "HALLUCINATE_BUILD_DIR=${CMAKE_BINARY_DIR}"
    "HALLUCINATE_CMAKE=${CMAKE_COMMAND}"
    "HALLUCINATE_INSTALL_PREFIX=${CMAKE_INSTALL_PREFIX}"
    "HALLUCINATE_PYTHON_INSTALL_DIR=${HALLUCINATE_PYTHON_INSTALL_DIR}")
  if(TARGET hallucinate_node)  # built when libroscpp-dev is installed (scripts/stages/50-ros.sh)
    list(APPEND _hl_py_env "HALLUCINATE_ROS_NODE=$<TARGET_FILE:hallucinate_node>")
  endif()
  if(TARGET hallucinate-sim)
    list(APPEND _hl_py_env "HALLUCINATE_SIM=$<TARGET_FILE:hallucinate-sim>")
  endif()
  if(TARGET hallucinate-eval)
    list(APPEND _hl_py_env "HALLUCINATE_EVAL=$<TARGET_FILE:hallucinate-eval>")
  endif()
  if(TARGET hallucinate-label)
    list(APPEND _hl_py_env "HALLUCINATE_LABEL=$<TARGET_FILE:hallucinate-label>")
  endif()
  # The benchmark runs and prints its table (docs/python.md). Its --max-ratio goal is not checked
  # here: beside a parallel build on two cores the batch-32 ratio swung between 0.93 and 1.11.
  add_test(NAME python_benchmark COMMAND ${HALLUCINATE_PYTHON} -m hallucinate.benchmark --rounds 3
           --weights ${HALLUCINATE_GOLDEN_DIR}/authors_add_g2.safetensors)
  set_tests_properties(python_benchmark PROPERTIES ENVIRONMENT "${_hl_py_env}"
                       PASS_REGULAR_EXPRESSION "\n +32 +[0-9.]+ +[0-9.]+ +[0-9.]+ ")
  foreach(_t ${_hl_py_tests})
    get_filename_component(_n ${_t} NAME_WE)
    add_test(NAME python_${_n} COMMAND ${HALLUCINATE_PYTHON} ${_t})
    set_tests_properties(python_${_n} PROPERTIES ENVIRONMENT "${_hl_py_env}" SKIP_RETURN_CODE 77)
  endforeach()
endif()
