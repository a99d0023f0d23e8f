cmake_minimum_required(VERSION 3.16)
project(hallucinate VERSION 0.1.0 LANGUAGES CXX)

# Options default to ON only when this is the top-level project, so that a
# navigation stack adding us with add_subdirectory() gets just the library.
set(_hl_top OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(_hl_top ON)
endif()
option(HALLUCINATE_BUILD_TESTS "Build the test suite" ${_hl_top})
option(HALLUCINATE_BUILD_EXAMPLES "Build the examples" ${_hl_top})
option(HALLUCINATE_BUILD_TOOLS "Build the tools (simulator, CLI, converters)" ${_hl_top})
option(HALLUCINATE_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
# The Python module (tools/python/): built when pybind11 is found (Debian: pybind11-dev python3-pybind11).
option(HALLUCINATE_BUILD_PYTHON "Build the Python module hallucinate" ${_hl_top})
# The tools' (and the Python module's) networks with the run-time x86 instruction-set dispatch
# (layers/isa.hpp). Off by default: it compiles every network once per instruction set (about 3.7x
# the compile time of a unit that runs networks, e.g. tools/cli/models_heads.cpp 39 s against 11 s),
# and the tests compare the tools' output bit for bit with their own, which run the flags' path.
# The library itself dispatches in any build whose flags lack AVX2 and FMA; the tools then run the
# flags' own width, so build them with -march=native (or this ON) for full speed.
option(HALLUCINATE_TOOLS_DISPATCH "Compile the tools' networks for every x86 instruction set" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The library: headers only.
add_library(hallucinate INTERFACE)
add_library(hallucinate::hallucinate ALIAS hallucinate)
target_include_directories(hallucinate INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(hallucinate INTERFACE cxx_std_17)
target_link_libraries(hallucinate INTERFACE Eigen3::Eigen)

install(TARGETS hallucinate EXPORT hallucinateTargets)
install(DIRECTORY include/hallucinate DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT hallucinateTargets NAMESPACE hallucinate::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hallucinate)
configure_package_config_file(cmake/hallucinateConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/hallucinateConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hallucinate)
# Header-only: any architecture may consume the package.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hallucinateConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hallucinateConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/hallucinateConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hallucinate)

# Shared warning set for everything this repository builds itself.
add_library(hallucinate_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(hallucinate_warnings INTERFACE -Wall -Wextra -Wpedantic)
endif()

# Where the read-only material of ../shared lives (real laser logs); tests skip without it.
set(HALLUCINATE_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "Project's shared/ folder")

if(HALLUCINATE_BUILD_TESTS)
  enable_testing()  # before tools/, which register tests of their own
endif()
if(HALLUCINATE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(HALLUCINATE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(HALLUCINATE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(HALLUCINATE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
