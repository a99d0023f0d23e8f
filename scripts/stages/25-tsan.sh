#!/usr/bin/env bash
# thread_test under ThreadSanitizer: two threads call infer() on one shared Network with their own
# Workspaces and must match the single-threaded outputs bit for bit, with no race reported. Also
# ring_test and scan_ring_test: one inference split over two threads (SecondCore, parallel.hpp).
# HALLUCINATE_THREAD_SCANS sets the number of scans (default 20000 here; the once-off 10^6 run is in
# docs/reliability.md).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh"
build=$root/build/tsan
jobs=${HALLUCINATE_JOBS:-$(nproc)}  # parallel jobs; the machine's cores by default
start=$SECONDS
# -g1 (line tables: file:line in every report) and no Debug -g after it: a faster build than full -g.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="-fsanitize=thread -g1 -O2" -DCMAKE_CXX_FLAGS_DEBUG="" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DHALLUCINATE_BUILD_BENCHMARKS=OFF \
      -DHALLUCINATE_BUILD_TOOLS=OFF -DHALLUCINATE_BUILD_EXAMPLES=OFF
cmake --build "$build" -j"$jobs" --target thread_test ring_test scan_ring_test
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1"
export HALLUCINATE_THREAD_SCANS=${HALLUCINATE_THREAD_SCANS:-20000}
ctest --test-dir "$build" --output-on-failure -R '^(thread_test|ring_test|scan_ring_test)$'
echo "25-tsan: $HALLUCINATE_THREAD_SCANS scans, $((SECONDS - start)) s"
