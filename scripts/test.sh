#!/usr/bin/env bash
# Every test, from a fresh Debian 12 machine: installs packages, builds, runs ctest, then the extra
# stages in scripts/stages/ (sanitizers, strict warnings, fuzzing, ...), each of which must pass.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
build=${HALLUCINATE_BUILD_DIR:-$root/build/test}
jobs=$(nproc)
# Each step says how long it took: CI has 30 minutes for all of them (docs/reliability.md).
start=$SECONDS
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHALLUCINATE_BUILD_BENCHMARKS=ON
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure -j"$jobs"
echo "== main build and ctest: $((SECONDS - start)) s"
for stage in "$root"/scripts/stages/*.sh; do
  [ -e "$stage" ] || continue
  echo "== stage $(basename "$stage")"
  stage_start=$SECONDS
  bash "$stage"
  echo "== stage $(basename "$stage"): $((SECONDS - stage_start)) s"
done
echo "all tests passed in $((SECONDS - start)) s (after the package installs)"
