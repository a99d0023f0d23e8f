#!/usr/bin/env bash
# libFuzzer (Debian's clang 14): builds every harness of tests/fuzz/, replays its committed corpus
# (seeds and the inputs of crashes found and fixed), then fuzzes it for a bounded time
# (HALLUCINATE_FUZZ_SECONDS, default 45) on a scratch copy, as many harnesses at once as there are
# cores. Any crash, leak, timeout or violated property fails the stage; the input is kept under
# build/fuzz/crashes/<harness>/.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh" clang libclang-rt-14-dev
build=$root/build/fuzz
seconds=${HALLUCINATE_FUZZ_SECONDS:-45}
start=$SECONDS
cmake -S "$root/tests/fuzz" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"${HALLUCINATE_JOBS:-$(nproc)}"
jobs=${HALLUCINATE_JOBS:-$(nproc)}

# One harness: replay its corpus, then fuzz it; everything it prints goes to $build/$h.out.
fuzz_one() {
  local h=$1 corpus=$root/tests/fuzz/corpus/$1 work=$build/work/$1 crashes=$build/crashes/$1 failed=0
  rm -rf "$work" && mkdir -p "$work" "$crashes"
  cp "$corpus"/* "$work"/
  local dict=()
  [ -f "$root/tests/fuzz/$h.dict" ] && dict=(-dict="$root/tests/fuzz/$h.dict")
  echo "== fuzz_$h: replaying $(ls "$corpus" | wc -l) committed inputs"
  if ! "$build/fuzz_$h" -runs=0 -artifact_prefix="$crashes/" "$corpus" 2>&1 | tail -n 2; then failed=1; fi
  echo "== fuzz_$h: $seconds s"
  # One process (-workers=1 -jobs=1 would log to fuzz-0.log; a plain run is one process already).
  if ! (cd "$work" && "$build/fuzz_$h" -max_total_time="$seconds" -timeout=10 -print_final_stats=1 \
          -artifact_prefix="$crashes/" "${dict[@]}" "$work" > "$build/$h.log" 2>&1); then
    echo "fuzz_$h FAILED; log $build/$h.log, input(s) in $crashes"
    grep -E "ERROR|violated|SUMMARY" "$build/$h.log" | head -n 5 || true
    failed=1
  fi
  grep -E "^stat::(number_of_executed_units|average_exec_per_sec)|DONE" "$build/$h.log" || true
  return $failed
}

# The harnesses run side by side, one per core (each is one single-threaded process).
harnesses=()
while IFS= read -r h; do [ -n "$h" ] && harnesses+=("$h"); done < "$build/harnesses.txt"
failed=0
running=0
for h in "${harnesses[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
  fuzz_one "$h" > "$build/$h.out" 2>&1 &
  running=$((running + 1))
done
while [ "$running" -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
for h in "${harnesses[@]}"; do cat "$build/$h.out"; done
echo "30-fuzz: $((SECONDS - start)) s"
exit $failed
