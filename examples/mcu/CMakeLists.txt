# The Cortex-M7 firmware (qemu-system-arm -machine mps2-an500). A project of its own, configured with
# the bare-metal toolchain; scripts/stages/45-cortex-m7.sh builds and runs it, docs/embedded.md explains it.
#   cmake -S examples/mcu -B build/m7 -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake \
#         -DHALLUCINATE_EMBED=<host hallucinate-embed> -DHALLUCINATE_MCU_GOLDEN_DIR=<python/make_goldens.py --out>
cmake_minimum_required(VERSION 3.16)
project(hallucinate_mcu CXX)

set(HALLUCINATE_EMBED "" CACHE FILEPATH "hallucinate-embed built for the build machine (tools/embed)")
set(HALLUCINATE_MCU_GOLDEN_DIR "" CACHE PATH "Where python/make_goldens.py and make_quant_goldens.py wrote")
# The model: a weights file (its metadata names the spec and the weight storage: float, fp16, int8) and
# the golden scans PyTorch ran through the same weights. The default is DefaultSpec with float weights
# (make_goldens.py); -DHALLUCINATE_MCU_MODEL=quant_paper_config0_int8 is the paper's trained configuration
# with int8 weights (make_quant_goldens.py), _fp16 with fp16.
set(HALLUCINATE_MCU_MODEL "authors_add_g2" CACHE STRING "Golden model name: <dir>/<name>.safetensors and .io.safetensors")
set(HALLUCINATE_MCU_WEIGHTS "${HALLUCINATE_MCU_GOLDEN_DIR}/${HALLUCINATE_MCU_MODEL}.safetensors")
set(HALLUCINATE_MCU_SCANS "${HALLUCINATE_MCU_GOLDEN_DIR}/${HALLUCINATE_MCU_MODEL}.io.safetensors")
if(NOT EXISTS "${HALLUCINATE_EMBED}")
  message(FATAL_ERROR "HALLUCINATE_EMBED must name the build machine's hallucinate-embed")
endif()

set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(OUTPUT ${_gen}/model_network.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${HALLUCINATE_EMBED} ${HALLUCINATE_MCU_WEIGHTS} ${_gen}/model_network.hpp --name model_network --network
  DEPENDS ${HALLUCINATE_MCU_WEIGHTS} COMMENT "hallucinate-embed --network: weights -> a const Network in flash")
add_custom_command(OUTPUT ${_gen}/golden_scans.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${HALLUCINATE_EMBED} ${HALLUCINATE_MCU_SCANS} ${_gen}/golden_scans.hpp --name golden_scans
  DEPENDS ${HALLUCINATE_MCU_SCANS} COMMENT "hallucinate-embed: golden scans -> flash")

set(_cpu -mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16)
add_executable(hallucinate_m7 main.cpp startup.cpp no_heap.cpp ${_gen}/model_network.hpp ${_gen}/golden_scans.hpp)
set_target_properties(hallucinate_m7 PROPERTIES SUFFIX .elf CXX_STANDARD 17 CXX_EXTENSIONS OFF)
target_include_directories(hallucinate_m7 PRIVATE ${_gen} ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
target_compile_options(hallucinate_m7 PRIVATE ${_cpu} -O2 -fno-exceptions -fno-rtti -fno-threadsafe-statics
                       -ffunction-sections -fdata-sections -Wall -Wextra -Wpedantic)
# No libnosys: nothing provides _sbrk, so anything that pulls in malloc fails to link; the check after
# the link names what did (operator new, malloc, exceptions).
target_link_options(hallucinate_m7 PRIVATE ${_cpu} -nostartfiles --specs=nano.specs -Wl,--gc-sections
                    -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/hallucinate_m7.map)
set_target_properties(hallucinate_m7 PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
string(REGEX REPLACE "g\\+\\+$" "size" _size "${CMAKE_CXX_COMPILER}")
add_custom_command(TARGET hallucinate_m7 POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:hallucinate_m7> -DMAP=${CMAKE_CURRENT_BINARY_DIR}/hallucinate_m7.map -P ${CMAKE_CURRENT_SOURCE_DIR}/no_heap.cmake
  COMMAND ${_size} -A $<TARGET_FILE:hallucinate_m7>)

# The run: qemu's Cortex-M7 board, semihosting for the output and the exit code, one instruction per
# nanosecond of virtual time (-icount shift=0) so that the timer counts instructions (main.cpp).
enable_testing()
find_program(HALLUCINATE_QEMU_SYSTEM_ARM qemu-system-arm)
if(HALLUCINATE_QEMU_SYSTEM_ARM)
  add_test(NAME hallucinate_m7_golden_scans
    COMMAND ${HALLUCINATE_QEMU_SYSTEM_ARM} -machine mps2-an500 -nographic -monitor none -serial none
            -semihosting-config enable=on,target=native -icount shift=0 -kernel $<TARGET_FILE:hallucinate_m7>)
  set_tests_properties(hallucinate_m7_golden_scans PROPERTIES TIMEOUT 120)  # the exit code decides
endif()
