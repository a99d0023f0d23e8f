#!/usr/bin/env bash
# Which of the real-laser keys of tools/sim/recipes/real_lasers.recipe does what (docs/navigation.md,
# "Real lasers, one key at a time"): the paper's configuration trained as tools/train/train_paper_config.sh
# trains it on that recipe with every key but one removed from both real sensors (none: a plain S300
# in both; all: the recipe as it is), then all of them on the navigation benchmark with the real logs,
# and on the real-geometry test when ../shared/data/real-3d is there.
#   usage: bash tools/train/real_laser_keys.sh BUILD WORK    (writes WORK/navbench.md, WORK/real_geometry.md)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
work=$2
mkdir -p "$work"
shared=$root/../shared/data
variants=(none laser_height mixed_pixel grazing_dropout angular_jitter one_degree all)
/usr/bin/python3 - "$root/tools/sim/recipes/real_lasers.recipe" "$work" <<'EOF'
import sys
src, work = sys.argv[1:]
keys = {"none": [], "laser_height": ["laser_height"], "mixed_pixel": ["mixed_pixel_probability"],
        "grazing_dropout": ["grazing_dropout_probability", "grazing_angle_deg"],
        "angular_jitter": ["angular_jitter_deg"], "one_degree": ["laser_increment_deg"]}
text = open(src).read()
head, rest = text.split("[sensor real_half_degree]", 1)
sensors, splits = rest.split("[split ", 1)
for name, keep in keys.items():
    lines = [l for l in ("[sensor real_half_degree]" + sensors).splitlines()
             if "=" not in l or l.lstrip().startswith("#") or l.split("=")[0].strip() in keep]
    open(f"{work}/{name}.recipe", "w").write(head + "\n".join(lines) + "\n[split " + splits)
EOF
cp "$root/tools/sim/recipes/real_lasers.recipe" "$work/all.recipe"
weights=()
geometry=()
for v in "${variants[@]}"; do
  RECIPE=$work/$v.recipe TRAIN="train_real_half_degree train_real_one_degree" VAL=val_real \
    bash "$root/tools/train/train_paper_config.sh" "$build" "$work/$v" > "$work/$v.log"
  rm -f "$work/$v/dataset/train_all_"*.npy
  weights+=(--weights "$work/$v/model.safetensors" --name "$v")
  geometry+=(--weights "$v=$work/$v/model.safetensors")
done
logs=()
[ -d "$shared/real-scans" ] && logs=(--real-logs "$shared/real-scans")
"$build/tools/navbench/hallucinate-navbench" --no-default-models "${weights[@]}" "${logs[@]}" --csv "$work/navbench.csv" \
  > "$work/navbench.md"
echo "wrote $work/navbench.md"
if [ -d "$shared/real-3d" ]; then
  /usr/bin/python3 "$root/tools/navbench/real_geometry.py" --cli "$build/tools/cli/hallucinate" --real-3d "$shared/real-3d" \
    "${geometry[@]}" > "$work/real_geometry.md"
  echo "wrote $work/real_geometry.md"
fi
