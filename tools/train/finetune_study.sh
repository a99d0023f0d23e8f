#!/usr/bin/env bash
# The fine-tuning study of docs/finetune.md, in simulation: the shipped model in a building it never
# saw (tools/sim/recipes/new_building.recipe), a 10-minute drive recorded there, fine-tuned on it with
# the paper's per-frame camera labels and with the labels accumulated over the drive, beside
# references fine-tuned on the exact truth; every model measured on unseen scans of the driven rooms
# (test_building) and of rooms never driven (test_sister), fused at its default risk level through
# the scan front end (hallucinate-navbench --pairs: RMSLE, near miss, near phantom). Fine-tuned copies
# keep the base's risk levels (hallucinate-train --init), so every model runs at the base's default a,
# and every fine-tuning keeps the base's BatchNorm statistics (--frozen-statistics, as finetune.sh).
# Also 2- and 5-minute drives (STUDY_SHORT_MINUTES, default "2 5"); WORK/finetune_gap.md: the share of
# the gap to the fully supervised reference each copy closes, and the near miss at the base's near
# phantom over risk levels (WORK/finetune_curve.md).
#   usage: bash tools/train/finetune_study.sh BUILD WORK     (writes WORK/finetune_study.md)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
work=$2
mkdir -p "$work/models"
recipe=${STUDY_RECIPE:-$root/tools/sim/recipes/new_building.recipe}  # another building: the same split names
base=$root/weights/default.safetensors
sim=$build/tools/sim/hallucinate-sim
label=$build/tools/train/hallucinate-label
train=$build/tools/train/hallucinate-train
"$sim" generate --recipe "$recipe" --out "$work/building" --quiet
"$sim" record --recipe "$recipe" --split building --minutes 10 --out "$work/drive" --quiet
"$label" "$work/drive" --out "$work/labels_per_frame" | tee "$work/labels_per_frame.txt"
"$label" "$work/drive" --out "$work/labels_accumulated" --accumulate 60 | tee "$work/labels_accumulated.txt"
"$label" "$work/drive" --out "$work/labels_truth" --labels truth
# Shorter drives (the same rooms, the same time in each), labelled as finetune.sh labels them.
short_minutes=${STUDY_SHORT_MINUTES-2 5}  # set empty: none
for m in $short_minutes; do
  "$sim" record --recipe "$recipe" --split building --minutes "$m" --out "$work/drive_${m}min" --quiet
  "$label" "$work/drive_${m}min" --out "$work/labels_accumulated_${m}min" --accumulate 60 | tee "$work/labels_accumulated_${m}min.txt"
done
finetune() {  # NAME DATA LR EPOCHS
  "$train" --train-x "$2/train_x.npy" --train-y "$2/train_y.npy" --train-mask "$2/train_mask.npy" --init "$base" \
    --lr "$3" --epochs "$4" --frozen-statistics --threads 2 --quiet --out "$work/models/$1.safetensors"
}
finetune per_frame "$work/labels_per_frame" 3e-5 3
finetune accumulated "$work/labels_accumulated" 3e-5 3
finetune accumulated_1e-4 "$work/labels_accumulated" 1e-4 3
finetune truth_drive "$work/labels_truth" 1e-4 3
for m in $short_minutes; do finetune "accumulated_${m}min" "$work/labels_accumulated_${m}min" 3e-5 3; done
# The exact truth on 24,000 scans of the same rooms (not a drive: random poses).
"$train" --train-x "$work/building/train_full_x.npy" --train-y "$work/building/train_full_y.npy" --init "$base" \
  --lr 1e-4 --epochs 3 --frozen-statistics --threads 2 --quiet --out "$work/models/truth_full.safetensors"
rows=()
for m in per_frame $(for m in $short_minutes; do echo "accumulated_${m}min"; done) accumulated accumulated_1e-4 truth_drive truth_full; do
  rows+=(--weights "$work/models/$m.safetensors" --name "$m")
done
"$build/tools/navbench/hallucinate-navbench" "${rows[@]}" --pairs "$work/building/test_building" \
  --pairs "$work/building/test_sister" --markdown "$work/finetune_study.md"
# The same models over risk levels: the miss/phantom trade-off, whatever level each needs.
curve=(--no-default-models --weights "$base" --name "shipped model" --risk 0.05,0.1,0.15,0.2,0.3,0.4,0.5,0.6)
for ((i = 1; i < ${#rows[@]}; i += 4)); do curve+=("${rows[@]:i-1:4}" --risk 0.05,0.1,0.15,0.2,0.3,0.4,0.5,0.6); done
"$build/tools/navbench/hallucinate-navbench" "${curve[@]}" --pairs "$work/building/test_building" \
  --pairs "$work/building/test_sister" --markdown "$work/finetune_curve.md"
# The share of the gap between the base and each fully supervised reference that every copy closes,
# and each model's near miss at the base's near phantom.
/usr/bin/python3 "$root/tools/train/finetune_gap.py" "$work/finetune_study.md" --base "shipped model" --reference truth_drive \
  --reference truth_full --curve "$work/finetune_curve.md" | tee "$work/finetune_gap.md"
