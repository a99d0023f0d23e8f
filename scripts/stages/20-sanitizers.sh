#!/usr/bin/env bash
# The library's whole test suite (every ctest entry of tests/) built with AddressSanitizer and
# UndefinedBehaviorSanitizer (g++), every report fatal: an out-of-bounds access, a leak, or UB
# anywhere fails the stage. The tools and examples are left out (HALLUCINATE_ASAN_TOOLS=ON puts them
# back): their biggest units (tools/train's train_main.cpp, eval_main.cpp) took over 40 minutes each
# to compile under ASan on the shared 2-core machine, which no CI budget holds; with them go the
# tests that need a tool (tests/cli, tests/embed, tools/sim's sim_tests).
# train_head_training_test runs without its two 500-step NLL trainings (HALLUCINATE_TEST_TRAINING_EFFECTS=OFF):
# they check a statistical effect, took 288 s here, and their kernels run here in train_head_parity_test.
# The same build counts line coverage (gcc --coverage; one instrumented build instead of two): after
# the tests, lcov reports the lines of include/hallucinate/ they ran, per file, in
# build/asan/coverage.txt, and the stage fails below HALLUCINATE_COVERAGE_MIN (default 95) percent.
# gcov counts only code that is compiled: template code no test instantiates is not in the
# denominator. At -O1 a few lines fold into their neighbours; the figure is of the lines gcov sees.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh" lcov
build=$root/build/asan
minimum=${HALLUCINATE_COVERAGE_MIN:-95}
jobs=${HALLUCINATE_JOBS:-$(nproc)}  # parallel jobs; the machine's cores by default
start=$SECONDS
# -g1: line tables only, enough for file:line in every report, and a faster build than -g.
flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g1 -O1"
# Single-threaded counter updates: atomic ones made the compute-heavy tests several times slower
# under ASan; a racy count in the threaded tests can only be off by some hits, not turn a run line
# into a missed one.
flags="$flags --coverage -fprofile-update=single"
# The flags' own (SSE2) path only, as every test but the parity tests runs anyway: the run-time
# dispatch would compile parity_test and quant_parity_test three times over under ASan; their AVX2
# and AVX-512 paths run, unsanitised, in the main suite.
flags="$flags -DHALLUCINATE_NO_DISPATCH"
# CMAKE_CXX_FLAGS_DEBUG="": the Debug configuration's own -g came after -g1 and won (full debug
# information: one unit, train_parity_test.cpp, took 364 s to compile against 205 s with -g1 alone).
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_DEBUG="" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined --coverage" -DHALLUCINATE_BUILD_BENCHMARKS=OFF \
      -DHALLUCINATE_BUILD_TOOLS="${HALLUCINATE_ASAN_TOOLS:-OFF}" -DHALLUCINATE_BUILD_EXAMPLES="${HALLUCINATE_ASAN_TOOLS:-OFF}" \
      -DHALLUCINATE_TEST_NATIVE_VARIANTS=OFF -DHALLUCINATE_TEST_TRAINING_EFFECTS=OFF
cmake --build "$build" -j"$jobs"
# The -march=native copies of the parity tests (parity_test_native, ring_test_native,
# train_parity_test_native) are left out: the same code as their portable builds, which run here,
# and three heavy instrumented compiles (the whole stage took 763 s with them on a quiet machine).
# No detect_stack_use_after_return: its fake stack frames are not aligned for the 64-byte AVX-512
# spills of parity_test_native (-march=native), which then crashed under ASan only (measured: passes
# with the option off, SIGSEGV with it on).
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
lcov --quiet --zerocounters --directory "$build"
# Valgrind (callgrind) cannot run an ASan binary; the instruction-count tests (point, laplace and
# mixture heads) run in the main suite.
# A failing test fails the stage, but only after the coverage report.
tests_ok=1
ctest --test-dir "$build" --output-on-failure -j"$jobs" -E '_instruction_count_is_data_independent$' ||
  tests_ok=0
lcov --quiet --capture --directory "$build" --output-file "$build/all.info"
lcov --quiet --extract "$build/all.info" "$root/include/hallucinate/*" --output-file "$build/include.info"
lcov --list "$build/include.info" > "$build/coverage.txt"
summary=$(lcov --summary "$build/include.info" 2>&1 | tee -a "$build/coverage.txt")
percent=$(sed -n 's/^ *lines\.*: \([0-9.]*\)%.*/\1/p' <<< "$summary")
echo "20-sanitizers: include/hallucinate/ lines $percent% covered (minimum $minimum%), $((SECONDS - start)) s"
[ "$tests_ok" = 1 ] || { echo "20-sanitizers: a test failed (see above)"; exit 1; }
awk -v p="$percent" -v m="$minimum" 'BEGIN { exit !(p != "" && p + 0 >= m + 0) }' ||
  { cat "$build/coverage.txt"; echo "20-sanitizers: coverage below $minimum%"; exit 1; }
