find_package(doctest REQUIRED)

# Debian's python3-torch lives under /usr/bin/python3, not a pyenv python3 that may come first on PATH.
set(HALLUCINATE_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with torch and numpy, for goldens")
set(HALLUCINATE_GOLDEN_DIR ${CMAKE_BINARY_DIR}/golden)

# Goldens are made by PyTorch at build time from a committed script; none is committed.
file(GLOB _hl_ref_sources ${PROJECT_SOURCE_DIR}/python/hallucinate_ref/*.py)
add_custom_command(
  OUTPUT ${HALLUCINATE_GOLDEN_DIR}/stamp
  COMMAND ${HALLUCINATE_PYTHON} ${PROJECT_SOURCE_DIR}/python/make_goldens.py --out ${HALLUCINATE_GOLDEN_DIR}
  COMMAND ${HALLUCINATE_PYTHON} ${PROJECT_SOURCE_DIR}/python/make_head_goldens.py --out ${HALLUCINATE_GOLDEN_DIR}
  COMMAND ${HALLUCINATE_PYTHON} ${PROJECT_SOURCE_DIR}/python/make_quant_goldens.py --out ${HALLUCINATE_GOLDEN_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${HALLUCINATE_GOLDEN_DIR}/stamp
  DEPENDS ${PROJECT_SOURCE_DIR}/python/make_goldens.py ${PROJECT_SOURCE_DIR}/python/make_head_goldens.py
          ${PROJECT_SOURCE_DIR}/python/make_quant_goldens.py ${PROJECT_SOURCE_DIR}/python/quantise_weights.py
          ${PROJECT_SOURCE_DIR}/weights/default.safetensors ${PROJECT_SOURCE_DIR}/weights/paper_config0.safetensors
          ${_hl_ref_sources}
  COMMENT "PyTorch: writing parity goldens")
add_custom_target(hallucinate_goldens ALL DEPENDS ${HALLUCINATE_GOLDEN_DIR}/stamp)

add_library(hallucinate_test_main OBJECT core/main.cpp)
target_link_libraries(hallucinate_test_main PUBLIC doctest::doctest)

# The run-time instruction-set dispatch (layers/isa.hpp) compiles the layers once per x86 instruction
# set: about three times the compile time of a test that runs networks (ring_test: 160 s against
# 49 s on the loaded machine). The tests run the flags' own path (HALLUCINATE_NO_DISPATCH), but for
# these, which run every path this CPU has.
set(HALLUCINATE_DISPATCH_TESTS parity_test quant_parity_test)

# hallucinate_test(name sources...): one doctest executable, one ctest entry.
function(hallucinate_test name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:hallucinate_test_main>)
  target_link_libraries(${name} PRIVATE hallucinate::hallucinate hallucinate_warnings doctest::doctest)
  target_compile_definitions(${name} PRIVATE HALLUCINATE_GOLDEN_DIR="${HALLUCINATE_GOLDEN_DIR}"
                                             HALLUCINATE_SHARED_DIR="${HALLUCINATE_SHARED_DIR}")
  if(NOT name IN_LIST HALLUCINATE_DISPATCH_TESTS)
    target_compile_definitions(${name} PRIVATE HALLUCINATE_NO_DISPATCH)
  endif()
  add_dependencies(${name} hallucinate_goldens)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native HALLUCINATE_HAS_MARCH_NATIVE)
# The -march=native copies of the parity tests; the sanitizer stage turns them off to fit its time.
option(HALLUCINATE_TEST_NATIVE_VARIANTS "Also build the parity tests with -march=native" ON)
if(NOT HALLUCINATE_TEST_NATIVE_VARIANTS)
  set(HALLUCINATE_HAS_MARCH_NATIVE OFF)
endif()
# The tests that check what many training steps achieve (a statistical effect, not a memory
# property); the sanitizer stage turns them off: the same kernels run there in the parity tests.
option(HALLUCINATE_TEST_TRAINING_EFFECTS "Run the many-step training-effect test cases" ON)

# train/ first: train_parity_test is the longest compile and, under the sanitizers, the longest
# test. Defined first, a parallel build and ctest start it first and overlap it with the rest
# instead of ending on it alone (measured: one core idle for about 170 s at the end of the
# sanitizer stage's build). The other areas follow below.
include(${CMAKE_CURRENT_SOURCE_DIR}/train/tests.cmake)

hallucinate_test(parity_test core/parity_test.cpp)
# The same parity on the other kernel paths: the widest vectors this machine has (-march=native, the
# benchmarks' flags), and the reuse kernel forced on for every layer it can take.
if(HALLUCINATE_HAS_MARCH_NATIVE)
  hallucinate_test(parity_test_native core/parity_test.cpp)
  target_compile_options(parity_test_native PRIVATE -march=native)
endif()
hallucinate_test(parity_test_reuse_kernel core/parity_test.cpp)
target_compile_definitions(parity_test_reuse_kernel PRIVATE HALLUCINATE_REUSE_MAX_VECTORS=64)
# The distributional heads (head.hpp) against PyTorch's (hallucinate_ref/heads.py), per beam.
hallucinate_test(head_parity_test core/head_parity_test.cpp)
if(HALLUCINATE_HAS_MARCH_NATIVE)
  hallucinate_test(head_parity_test_native core/head_parity_test.cpp)
  target_compile_options(head_parity_test_native PRIVATE -march=native)
endif()
# Their outputs in range for any last-layer values, risk levels and input bits.
hallucinate_test(head_range_test core/head_range_test.cpp)
hallucinate_test(loader_test core/loader_test.cpp)
# The map from an asked risk level to the belief's own (risk_calibration.hpp).
hallucinate_test(risk_calibration_test core/risk_calibration_test.cpp)
# fp16 and int8 weights against PyTorch's dequantised model (python/make_quant_goldens.py), on every
# dispatched instruction set this CPU has, and on the plain reference kernel alone.
hallucinate_test(quant_parity_test core/quant_parity_test.cpp)
hallucinate_test(quant_parity_test_plain core/quant_parity_test.cpp)
target_compile_definitions(quant_parity_test_plain PRIVATE HALLUCINATE_NO_SIMD)
# The crc32 integrity checksum: zlib's CRC, the writers' files verify, flips are caught.
hallucinate_test(checksum_test core/checksum_test.cpp)
target_compile_definitions(checksum_test PRIVATE HALLUCINATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hallucinate_test(spec_test core/spec_test.cpp)
hallucinate_test(ring_test core/ring_test.cpp)
find_package(Threads REQUIRED)
target_link_libraries(ring_test PRIVATE Threads::Threads)
if(HALLUCINATE_HAS_MARCH_NATIVE)
  hallucinate_test(ring_test_native core/ring_test.cpp)
  target_compile_options(ring_test_native PRIVATE -march=native)
  target_link_libraries(ring_test_native PRIVATE Threads::Threads)
endif()
hallucinate_test(gamma_no_pow_test core/gamma_no_pow_test.cpp)

# No heap allocation in infer: a counting operator new, and Eigen's own guard.
hallucinate_test(no_allocation_test core/no_allocation_test.cpp)
target_compile_definitions(no_allocation_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)

include(compile_fail.cmake)
include(package.cmake)

# Each test area (scan/, train/, reliability/, ...) registers its own tests in <area>/tests.cmake
# with hallucinate_test(); this file stays the same when an area is added.
file(GLOB _hl_test_areas ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(_area ${_hl_test_areas})
  if(NOT _area STREQUAL "${CMAKE_CURRENT_SOURCE_DIR}/train/tests.cmake")  # included above
    include(${_area})
  endif()
endforeach()
