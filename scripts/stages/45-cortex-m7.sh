#!/usr/bin/env bash
# The Cortex-M7 firmware (examples/mcu/, docs/embedded.md): built bare metal with gcc-arm-none-eabi
# (no heap, no exceptions, no RTTI: the build fails otherwise), run on qemu-system-arm's mps2-an500,
# where it checks every golden scan against PyTorch and exits non-zero on any difference.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh" gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib \
  qemu-system-arm
out=$root/build/m7
start=$SECONDS
# The build machine's hallucinate-embed and PyTorch's goldens: the main build's when it made them.
main_build=${HALLUCINATE_BUILD_DIR:-$root/build/test}
embed=$main_build/tools/embed/hallucinate-embed
golden=$main_build/golden
if [ ! -x "$embed" ]; then
  cmake -S "$root" -B "$out/host" -DCMAKE_BUILD_TYPE=Release -DHALLUCINATE_BUILD_TESTS=OFF \
    -DHALLUCINATE_BUILD_EXAMPLES=OFF -DHALLUCINATE_BUILD_PYTHON=OFF > /dev/null
  cmake --build "$out/host" --target hallucinate-embed -j2 > /dev/null
  embed=$out/host/tools/embed/hallucinate-embed
fi
if [ ! -f "$golden/stamp" ]; then
  golden=$out/golden
  /usr/bin/python3 "$root/python/make_goldens.py" --out "$golden" > /dev/null
fi
cmake -S "$root/examples/mcu" -B "$out/fw" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/arm-none-eabi.cmake" \
  -DHALLUCINATE_EMBED="$embed" -DHALLUCINATE_MCU_GOLDEN_DIR="$golden" > /dev/null
cmake --build "$out/fw" -j2
if ! ctest --test-dir "$out/fw" --output-on-failure -V > "$out/run.log" 2>&1; then
  cat "$out/run.log"
  echo "45-cortex-m7: the firmware failed"
  exit 1
fi
grep -o "hallucinate-m7: .*" "$out/run.log"
echo "45-cortex-m7: $((SECONDS - start)) s"
