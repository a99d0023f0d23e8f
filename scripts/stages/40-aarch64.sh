#!/usr/bin/env bash
# The core and the scan front end on 64-bit ARM (docs/embedded.md): cross-compiled with Debian's
# aarch64-linux-gnu-g++ (cmake/aarch64-linux-gnu.cmake) and run under qemu-aarch64: parity against the
# PyTorch goldens, loader, hostile input, no allocation, the scan front end, and the check that the
# kernel is NEON fmla (the suite is tests/arm/tests.cmake's). Any failure fails the stage.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh" g++-aarch64-linux-gnu binutils-aarch64-linux-gnu qemu-user
build=$root/build/aarch64
jobs=${HALLUCINATE_JOBS:-2}
start=$SECONDS
cmake -S "$root" -B "$build" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/aarch64-linux-gnu.cmake" -DCMAKE_BUILD_TYPE=Release \
  -DHALLUCINATE_BUILD_TOOLS=OFF -DHALLUCINATE_BUILD_EXAMPLES=OFF -DHALLUCINATE_BUILD_PYTHON=OFF > /dev/null
cmake --build "$build" -j"$jobs" --target aarch64_suite
echo "40-aarch64: built in $((SECONDS - start)) s"
ctest --test-dir "$build" -L aarch64 --output-on-failure -j"$jobs"
echo "40-aarch64: $((SECONDS - start)) s"
