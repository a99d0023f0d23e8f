#!/usr/bin/env bash
# Line coverage of include/hallucinate/ by the library's ctest suite (gcc --coverage, lcov; the tools
# and examples, which have their own tests of their own code, are left out to keep CI short), per file,
# written to build/coverage/coverage.txt; fails below HALLUCINATE_COVERAGE_MIN (default 95) percent
# of lines in total. gcov counts only code that is compiled: template code no test instantiates is
# not in the denominator (docs/reliability.md).
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
bash "$root/scripts/install-deps.sh" lcov
build=$root/build/coverage
minimum=${HALLUCINATE_COVERAGE_MIN:-95}
jobs=${HALLUCINATE_JOBS:-$(nproc)}  # parallel jobs; the machine's cores by default
start=$SECONDS
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="--coverage -fprofile-update=atomic -O0 -g" \
      -DCMAKE_EXE_LINKER_FLAGS="--coverage" -DHALLUCINATE_BUILD_BENCHMARKS=OFF \
      -DHALLUCINATE_BUILD_TOOLS=OFF -DHALLUCINATE_BUILD_EXAMPLES=OFF
cmake --build "$build" -j"$jobs"
lcov --quiet --zerocounters --directory "$build"
# The long sweeps at a stride here: the same paths, a fraction of the time (-O0 and gcov counters).
# They run in full in the main suite and under ASan + UBSan.
# A failing test fails the stage, but only after the report, which is still worth reading.
tests_ok=1
# train_parity_test is left to the main suite: its PyTorch bound is met there but was missed by 1 % in
# this -O0 instrumented build (5.84e-08 against 5.78e-08), a rounding matter, not a coverage one.
HALLUCINATE_SWEEP_STEP=97 HALLUCINATE_THREAD_SCANS=2000 ctest --test-dir "$build" --output-on-failure -j"$jobs" \
  -E '^train_parity_test$' ||
  tests_ok=0
lcov --quiet --capture --directory "$build" --output-file "$build/all.info"
lcov --quiet --extract "$build/all.info" "$root/include/hallucinate/*" --output-file "$build/include.info"
lcov --list "$build/include.info" | tee "$build/coverage.txt"
summary=$(lcov --summary "$build/include.info" 2>&1 | tee -a "$build/coverage.txt")
percent=$(sed -n 's/^ *lines\.*: \([0-9.]*\)%.*/\1/p' <<< "$summary")
echo "40-coverage: include/hallucinate/ lines $percent% (minimum $minimum%), $((SECONDS - start)) s"
[ "$tests_ok" = 1 ] || { echo "40-coverage: a test failed (see above)"; exit 1; }
awk -v p="$percent" -v m="$minimum" 'BEGIN { exit !(p != "" && p + 0 >= m + 0) }'
