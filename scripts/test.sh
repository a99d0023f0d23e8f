#!/usr/bin/env bash
# Every test, from a fresh Debian 12 machine: installs packages, builds, runs ctest, then the extra
# stages in scripts/stages/ (sanitizers, strict warnings, fuzzing, ...), each of which must pass.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
build=${HALLUCINATE_BUILD_DIR:-$root/build/test}
jobs=$(nproc)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHALLUCINATE_BUILD_BENCHMARKS=ON
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure -j"$jobs"
for stage in "$root"/scripts/stages/*.sh; do
  [ -e "$stage" ] || continue
  echo "== stage $(basename "$stage")"
  bash "$stage"
done
echo "all tests passed"
