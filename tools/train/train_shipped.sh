#!/usr/bin/env bash
# Trains the point model, weights/point.safetensors (the shipped model until the mixture of
# tools/train/train_mixture.sh replaced it), from nothing (Table I configuration 0: skip
# add, gamma 2, noise 0.02 m): the tables_passages dataset (the default recipe plus corridors blocked
# by tables, tables in front of doorways and tables spanning doorways, docs/tables.md), its five
# training splits joined in the order of train_splits below, then three stages at falling learning
# rates, one thread (a run is bit-for-bit repeatable for a given thread count and CPU vector width),
# and the evaluation and the model card (tools/train/model_card.py) that quote what this run printed.
#   usage: tools/train/train_shipped.sh BUILD WORK      (BUILD: a build with the tools; WORK: scratch)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
work=$2
mkdir -p "$work"
data=$work/dataset
"$build/tools/sim/hallucinate-sim" generate --recipe "$root/tools/sim/recipes/tables_passages.recipe" --out "$data"
train_splits=(train train_passages train_doorways train_doorway_tables train_doorway_tables_deep)
/usr/bin/python3 - "$data" "${train_splits[@]}" <<'EOF'
import sys
import numpy as np
d = sys.argv[1]
for axis in ("x", "y"):
    parts = [np.load(f"{d}/{split}_{axis}.npy") for split in sys.argv[2:]]
    np.save(f"{d}/train_all_{axis}.npy", np.concatenate(parts))
EOF
train=$build/tools/train/hallucinate-train
common=(--train-x "$data/train_all_x.npy" --train-y "$data/train_all_y.npy" --val-x "$data/val_x.npy"
        --val-y "$data/val_y.npy" --skip add --gamma 2 --noise 0.02 --threads 1)
"$train" "${common[@]}" --out "$work/stage1.safetensors" --epochs 40 --seed 0 | tee "$work/stage1.log"
"$train" "${common[@]}" --init "$work/stage1.safetensors" --lr 0.0002 --out "$work/stage2.safetensors" \
  --epochs 12 --seed 1 | tee "$work/stage2.log"
"$train" "${common[@]}" --init "$work/stage2.safetensors" --lr 0.00005 --out "$work/model.safetensors" \
  --epochs 15 --seed 2 | tee "$work/stage3.log"
"$build/tools/train/hallucinate-eval" --weights "$work/model.safetensors" --data "$data" --split test \
  --split test_perpendicular_tables --split test_lone_objects --split test_glass --split test_passages \
  --split test_doorways --split test_doorway_tables --split test_doorway_tables_deep | tee "$work/eval.txt"
/usr/bin/python3 "$root/tools/train/model_card.py" --work "$work" --out "$work/MODEL_CARD.md" \
  --weights-out "$work/default.safetensors" --train-splits "${train_splits[@]}"
echo "trained: $work/default.safetensors and $work/MODEL_CARD.md (copy into weights/ as point.safetensors and POINT_MODEL.md)"
