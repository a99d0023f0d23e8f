# hallucinate._core, the Python extension (Debian's pybind11-dev), linked against the CLI's
# hallucinate_runtime so that no spec is compiled twice. Built when HALLUCINATE_BUILD_PYTHON is on and
# pybind11 is found. The package is assembled in ${CMAKE_BINARY_DIR}/python/hallucinate: the module
# next to copies of python/hallucinate/*, importable from the build tree with PYTHONPATH.
if(NOT HALLUCINATE_BUILD_PYTHON OR NOT TARGET hallucinate_runtime)
  return()
endif()
# Debian's interpreter, the one with numpy and rosbag (a pyenv python3 may come first on PATH).
set(HALLUCINATE_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with torch and numpy, for goldens")
set(PYTHON_EXECUTABLE ${HALLUCINATE_PYTHON})
# pybind11's own search for Python's headers is REQUIRED: without them it would stop the configure.
execute_process(COMMAND ${HALLUCINATE_PYTHON} -c "import sysconfig; print(sysconfig.get_path('include'))"
                OUTPUT_VARIABLE _hl_py_include OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _hl_py_rc)
if(NOT _hl_py_rc EQUAL 0 OR NOT EXISTS "${_hl_py_include}/Python.h")
  message(STATUS "hallucinate Python module: no Python.h for ${HALLUCINATE_PYTHON}, not built (apt-get install python3-dev)")
  return()
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "hallucinate Python module: pybind11 not found, not built (apt-get install pybind11-dev python3-pybind11)")
  return()
endif()

set(HALLUCINATE_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python/hallucinate)
# NO_EXTRAS: no LTO (the network code is in the static hallucinate_runtime, which LTO cannot see into).
pybind11_add_module(hallucinate_python NO_EXTRAS module.cpp)
target_link_libraries(hallucinate_python PRIVATE hallucinate_runtime hallucinate_warnings)
target_compile_definitions(hallucinate_python PRIVATE
  HALLUCINATE_SOURCE_WEIGHTS="${PROJECT_SOURCE_DIR}/weights/default.safetensors")
set_target_properties(hallucinate_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${HALLUCINATE_PYTHON_PACKAGE})

# The pure-Python files, copied beside the module at build time.
file(GLOB _hl_py_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/hallucinate/*.py
     ${PROJECT_SOURCE_DIR}/python/hallucinate/*.pyi ${PROJECT_SOURCE_DIR}/python/hallucinate/py.typed)
set(_hl_py_copies)
foreach(_f ${_hl_py_sources})
  get_filename_component(_n ${_f} NAME)
  add_custom_command(OUTPUT ${HALLUCINATE_PYTHON_PACKAGE}/${_n}
                     COMMAND ${CMAKE_COMMAND} -E copy ${_f} ${HALLUCINATE_PYTHON_PACKAGE}/${_n} DEPENDS ${_f})
  list(APPEND _hl_py_copies ${HALLUCINATE_PYTHON_PACKAGE}/${_n})
endforeach()
add_custom_target(hallucinate_python_package ALL DEPENDS ${_hl_py_copies})
add_dependencies(hallucinate_python hallucinate_python_package)

# Installed where this interpreter looks: its site directory under CMAKE_INSTALL_PREFIX
# (/usr/local/lib/python3.X/dist-packages on Debian), unless HALLUCINATE_PYTHON_INSTALL_DIR says otherwise.
execute_process(COMMAND ${HALLUCINATE_PYTHON} -c
  "import site, sys; p = sys.argv[1].rstrip('/') + '/'; d = [s for s in site.getsitepackages() if s.startswith(p)]; print(d[0][len(p):] if d else 'lib/python%d.%d/site-packages' % sys.version_info[:2])"
  ${CMAKE_INSTALL_PREFIX} OUTPUT_VARIABLE _hl_site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(HALLUCINATE_PYTHON_INSTALL_DIR ${_hl_site} CACHE STRING "Python package directory, relative to the install prefix")
install(TARGETS hallucinate_python LIBRARY DESTINATION ${HALLUCINATE_PYTHON_INSTALL_DIR}/hallucinate COMPONENT python)
install(FILES ${_hl_py_sources} DESTINATION ${HALLUCINATE_PYTHON_INSTALL_DIR}/hallucinate COMPONENT python)
