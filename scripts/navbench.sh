#!/usr/bin/env bash
# The navigation benchmark (docs/navigation.md), from a fresh Debian 12 machine: installs packages,
# builds the programs, runs hallucinate-navbench on the raw laser, the ground truth, the shipped model,
# the paper's configuration and every weights file given as an argument, then the RMSLE of the same
# models on the simulator's test split and on the held-out splits (tools/sim/recipes/held_out.recipe).
# Writes out/navbench/results.md (and .csv), the scenario files, one drawing per family and, for a
# distributional shipped model, its trade-off over the risk level (tradeoff_{seen,held_out}.svg).
#   usage: bash scripts/navbench.sh [WEIGHTS.safetensors ...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
build=${HALLUCINATE_NAVBENCH_BUILD_DIR:-$root/build/navbench}
out=${HALLUCINATE_NAVBENCH_OUT:-$root/out/navbench}
jobs=$(nproc)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" -j"$jobs" --target hallucinate-navbench hallucinate-sim hallucinate-eval hallucinate_cli
build=$(cd "$build" && pwd)
rm -rf "$out"
mkdir -p "$out"
start=$SECONDS
extra=()
for w in "$@"; do extra+=(--weights "$(realpath "$w")"); done
# The real CARMEN logs of ../shared, when this checkout has them beside it (no ground truth there).
logs=$root/../shared/data/real-scans
[ -d "$logs" ] && extra+=(--real-logs "$logs") || echo "navbench: no real logs in $logs; that table is skipped"
"$build/tools/navbench/hallucinate-navbench" "${extra[@]}" --markdown "$out/results.md" \
  --scenarios "$out/scenarios" --draw "$out/drawings" --csv "$out/results.csv"
# The shipped model's trade-off over the risk level a (a distributional model: one row per level).
shipped=$root/weights/default.safetensors
if /usr/bin/python3 -c "import json,struct,sys; f=open(sys.argv[1],'rb'); n=struct.unpack('<Q',f.read(8))[0]; sys.exit(0 if 'head' in json.loads(f.read(n)).get('__metadata__',{}) else 1)" "$shipped"; then
  # One level everywhere; and, when the file has a default_far D:B, the same levels up to B with it.
  far=$(/usr/bin/python3 -c "import json,struct,sys; f=open(sys.argv[1],'rb'); n=struct.unpack('<Q',f.read(8))[0]; print(json.loads(f.read(n)).get('__metadata__',{}).get('default_far',''))" "$shipped")
  far_args=()
  if [ -n "$far" ] && [ "$far" != off ]; then
    levels=$(/usr/bin/python3 -c "import sys; b=float(sys.argv[1].split(':')[1]); print(','.join(a for a in '0.05,0.1,0.15,0.2,0.3,0.5,0.6,0.7,0.8'.split(',') if float(a) <= b))" "$far")
    "$build/tools/navbench/hallucinate-navbench" --no-default-models --weights "$shipped" --name "shipped model" \
      --risk "$levels" --far "$far" --csv "$out/tradeoff_far.csv" > "$out/tradeoff_far.md"
    far_args=("$out/tradeoff_far.csv")
  fi
  "$build/tools/navbench/hallucinate-navbench" --no-default-models --weights "$shipped" --name "shipped model" \
    --risk 0.05,0.1,0.2,0.3,0.5,0.6,0.7,0.8 --csv "$out/tradeoff.csv" > "$out/tradeoff.md"
  { cat "$out/results.csv"
    for f in "$out/tradeoff.csv" "${far_args[@]}"; do tail -n +2 "$f" | grep '^"shipped model a='; done; } > "$out/tradeoff_all.csv"
  for styles in seen held_out; do
    /usr/bin/python3 "$root/tools/navbench/tradeoff.py" "$out/tradeoff_all.csv" "$out/tradeoff_$styles.svg" --styles "$styles"
  done
  { echo; echo "#### The shipped model over its risk level a (seed 2026)"; echo; awk '/^#### Summary/{f=1; next} f && /^#### /{exit} f' "$out/tradeoff.md"
    if [ ${#far_args[@]} -gt 0 ]; then
      echo; echo "#### The same with its far level $far (seed 2026)"; echo; awk '/^#### Summary/{f=1; next} f && /^#### /{exit} f' "$out/tradeoff_far.md"
    fi; } | tee -a "$out/results.md"
fi
# RMSLE on the paper's terms beside it: the default recipe's unseen test scenes and the held-out splits.
sim=$build/tools/sim/hallucinate-sim
"$sim" generate --recipe "$root/tools/sim/recipes/default.recipe" --split test --out "$out/data/default" --quiet
"$sim" generate --recipe "$root/tools/sim/recipes/held_out.recipe" --out "$out/data/held_out" --quiet
models=("$root/weights/default.safetensors" "$root/weights/point.safetensors" "$root/weights/paper_config0.safetensors" "$@")
{
  echo
  echo "#### RMSLE on the simulator's splits (hallucinate-eval; raw laser = predict y = x)"
  echo
  echo "| model | test (default recipe) | held-out styles | held-out layout |"
  echo "| --- | ---: | ---: | ---: |"
  baseline=""
  for m in "${models[@]}"; do
    a=$("$build/tools/train/hallucinate-eval" --weights "$m" --data "$out/data/default" --split test | grep '^split ')
    b=$("$build/tools/train/hallucinate-eval" --weights "$m" --data "$out/data/held_out" --split test_held_out_styles --split test_held_out_layout | grep '^split ')
    echo "| $(basename "$m") | $(echo "$a" | awk '{print $6}') | $(echo "$b" | awk 'NR==1{print $6}') | $(echo "$b" | awk 'NR==2{print $6}') |"
    baseline="| raw laser | $(echo "$a" | awk '{print $8}') | $(echo "$b" | awk 'NR==1{print $8}') | $(echo "$b" | awk 'NR==2{print $8}') |"
  done
  echo "$baseline"
} | tee -a "$out/results.md"
rm -rf "$out/data"
# Real geometry: scans cast through the two real 3D scans of an office, when ../shared has them.
real3d=$root/../shared/data/real-3d
if [ -d "$real3d" ]; then
  args=(--cli "$build/tools/cli/hallucinate" --real-3d "$real3d")
  for m in "${models[@]}"; do args+=(--weights "$(basename "$m" .safetensors)=$m"); done
  { echo; echo "#### Real geometry (tools/navbench/real_geometry.py)"; echo
    /usr/bin/python3 "$root/tools/navbench/real_geometry.py" "${args[@]}"; } | tee -a "$out/results.md"
else
  echo "navbench: no real 3D scans in $real3d; the real-geometry table is skipped"
fi
echo
echo "navbench: $((SECONDS - start)) s after the build; tables in $out/results.md, drawings in $out/drawings/"
