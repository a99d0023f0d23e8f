#!/usr/bin/env bash
# The library's whole test suite (every ctest entry of tests/) built with AddressSanitizer and
# UndefinedBehaviorSanitizer (g++), every report fatal: an out-of-bounds access, a leak, or UB
# anywhere fails the stage. The tools and examples are left out (HALLUCINATE_ASAN_TOOLS=ON puts them
# back): their biggest units (tools/train's train_main.cpp, eval_main.cpp) took over 40 minutes each
# to compile under ASan on the shared 2-core machine, which no CI budget holds; with them go the
# tests that need a tool (tests/cli, tests/embed, tools/sim's sim_tests).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh"
build=$root/build/asan
jobs=${HALLUCINATE_JOBS:-$(nproc)}  # parallel jobs; the machine's cores by default
start=$SECONDS
flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="$flags" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DHALLUCINATE_BUILD_BENCHMARKS=OFF \
      -DHALLUCINATE_BUILD_TOOLS="${HALLUCINATE_ASAN_TOOLS:-OFF}" -DHALLUCINATE_BUILD_EXAMPLES="${HALLUCINATE_ASAN_TOOLS:-OFF}"
cmake --build "$build" -j"$jobs"
# No detect_stack_use_after_return: its fake stack frames are not aligned for the 64-byte AVX-512
# spills of parity_test_native (-march=native), which then crashes under ASan only (measured: passes
# with the option off, SIGSEGV with it on).
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Valgrind (callgrind) cannot run an ASan binary; the instruction-count test runs in the main suite.
ctest --test-dir "$build" --output-on-failure -j"$jobs" -E '^infer_instruction_count_is_data_independent$'
echo "20-sanitizers: $((SECONDS - start)) s"
