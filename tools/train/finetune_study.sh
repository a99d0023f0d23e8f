#!/usr/bin/env bash
# The fine-tuning study of docs/finetune.md, in simulation: the shipped model in a building it never
# saw (tools/sim/recipes/new_building.recipe), a 10-minute drive recorded there, fine-tuned on it with
# the paper's per-frame camera labels and with the labels accumulated over the drive, beside
# references fine-tuned on the exact truth; every model measured on unseen scans of the driven rooms
# (test_building) and of rooms never driven (test_sister), fused at its default risk level through
# the scan front end (hallucinate-navbench --pairs: RMSLE, near miss, near phantom).
#   usage: bash tools/train/finetune_study.sh BUILD WORK     (writes WORK/finetune_study.md)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
work=$2
mkdir -p "$work/models"
recipe=$root/tools/sim/recipes/new_building.recipe
base=$root/weights/default.safetensors
sim=$build/tools/sim/hallucinate-sim
label=$build/tools/train/hallucinate-label
train=$build/tools/train/hallucinate-train
"$sim" generate --recipe "$recipe" --out "$work/building" --quiet
"$sim" record --recipe "$recipe" --split building --minutes 10 --out "$work/drive" --quiet
"$label" "$work/drive" --out "$work/labels_per_frame" | tee "$work/labels_per_frame.txt"
"$label" "$work/drive" --out "$work/labels_accumulated" --accumulate 60 | tee "$work/labels_accumulated.txt"
"$label" "$work/drive" --out "$work/labels_truth" --labels truth
finetune() {  # NAME DATA LR EPOCHS
  "$train" --train-x "$2/train_x.npy" --train-y "$2/train_y.npy" --train-mask "$2/train_mask.npy" --init "$base" \
    --lr "$3" --epochs "$4" --threads 2 --quiet --out "$work/models/$1.safetensors"
}
finetune per_frame "$work/labels_per_frame" 3e-5 3
finetune accumulated "$work/labels_accumulated" 3e-5 3
finetune accumulated_1e-4 "$work/labels_accumulated" 1e-4 3
finetune truth_drive "$work/labels_truth" 1e-4 3
# The exact truth on 24,000 scans of the same rooms (not a drive: random poses).
"$train" --train-x "$work/building/train_full_x.npy" --train-y "$work/building/train_full_y.npy" --init "$base" \
  --lr 1e-4 --epochs 3 --threads 2 --quiet --out "$work/models/truth_full.safetensors"
rows=()
for m in per_frame accumulated accumulated_1e-4 truth_drive truth_full; do
  rows+=(--weights "$work/models/$m.safetensors" --name "$m")
done
"$build/tools/navbench/hallucinate-navbench" "${rows[@]}" --pairs "$work/building/test_building" \
  --pairs "$work/building/test_sister" --markdown "$work/finetune_study.md"
