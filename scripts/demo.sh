#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs packages, builds the programs, hallucinates
# the simulator's demo scenes with the shipped weights and draws them (out/demo/).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
build=${HALLUCINATE_DEMO_BUILD_DIR:-$root/build/demo}
out=${HALLUCINATE_DEMO_OUT:-$root/out/demo}
jobs=$(nproc)
[ "$jobs" -gt 2 ] || jobs=2

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
targets=(hallucinate_cli hallucinate-sim hallucinate-planner)
weights=${HALLUCINATE_WEIGHTS:-$root/weights/default.safetensors}
if [ ! -e "$weights" ]; then
  # No shipped model in this checkout: show the pipeline with PyTorch's random golden weights.
  echo "demo: $weights is missing; falling back to RANDOM golden weights: the pictures show the pipeline, not obstacles" >&2
  targets+=(hallucinate_goldens)
  weights="$build/golden/authors_add_g2.safetensors"
fi
cmake --build "$build" -j"$jobs" --target "${targets[@]}"

build=$(cd "$build" && pwd)
weights=$(realpath "$weights")
cli="$build/tools/cli/hallucinate"
rm -rf "$out"
mkdir -p "$out/scenes"
"$build/tools/sim/hallucinate-sim" demos --out "$out/scenes" 2> /dev/null
out=$(cd "$out" && pwd)
for x in "$out"/scenes/*_x.txt; do
  name=$(basename "$x" _x.txt)
  # From inside scenes/, so the pictures' titles name the scan file, not this machine's path.
  (cd "$out/scenes" && "$cli" --weights "$weights" --truth "${name}_y.txt" --svg "$out/$name.svg" \
     --output "$out/${name}_hallucinated.txt" --verbose "${name}_x.txt" 2>&1)
done
"$build/tools/planner/hallucinate-planner" --weights "$weights" --svg "$out/planner_table_blocking_door.svg"
echo
echo "demo: pictures in $out/"
echo "  NAME.svg                          top-down view and range-vs-beam plot per demo scene"
echo "  planner_table_blocking_door.svg   A* on the raw scan vs on the hallucinated scan"
echo "  scenes/NAME.svg                   the simulator's own view of each scene (footprints, heights)"
echo "  NAME_hallucinated.txt             the hallucinated scans, authors' text format"
