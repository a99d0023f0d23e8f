#!/usr/bin/env bash
# The Cortex-M7 firmware (examples/mcu/, docs/embedded.md): built bare metal with gcc-arm-none-eabi
# (no heap, no exceptions, no RTTI: the build fails otherwise), run on qemu-system-arm's mps2-an500,
# where it checks every golden scan against PyTorch and exits non-zero on any difference. Two builds:
# DefaultSpec with float weights (make_goldens.py) and the paper's configuration with int8 weights
# (make_quant_goldens.py), each a const Network in flash made by hallucinate-embed --network.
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
if [ ! -f "$golden/stamp" ] || [ ! -f "$golden/quant_paper_config0_int8.io.safetensors" ]; then
  golden=$out/golden
  /usr/bin/python3 "$root/python/make_goldens.py" --out "$golden" > /dev/null
  /usr/bin/python3 "$root/python/make_quant_goldens.py" --out "$golden" > /dev/null
fi
for model in authors_add_g2 quant_paper_config0_int8; do
  fw=$out/$model
  cmake -S "$root/examples/mcu" -B "$fw" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/arm-none-eabi.cmake" \
    -DHALLUCINATE_EMBED="$embed" -DHALLUCINATE_MCU_GOLDEN_DIR="$golden" -DHALLUCINATE_MCU_MODEL=$model > /dev/null
  if ! cmake --build "$fw" -j2 > "$fw/build.log" 2>&1; then
    cat "$fw/build.log"
    echo "45-cortex-m7: the $model firmware does not build"
    exit 1
  fi
  grep -E "^-- no_heap|^\.(text|rodata|data|bss|stack) " "$fw/build.log"
  if ! ctest --test-dir "$fw" --output-on-failure -V > "$fw/run.log" 2>&1; then
    cat "$fw/run.log"
    echo "45-cortex-m7: the $model firmware failed"
    exit 1
  fi
  grep -o "hallucinate-m7: .*" "$fw/run.log"
done
echo "45-cortex-m7: $((SECONDS - start)) s"
