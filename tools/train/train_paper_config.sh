#!/usr/bin/env bash
# Trains weights/paper_config0.safetensors: the paper's configuration as the paper trained it, for
# the navigation benchmark's "paper's configuration" row (docs/navigation.md). Table I configuration
# 0 (skip add, gamma 2, noise 0.02 m), Adam lr 1e-3, batch 32, flip p = 0.5, on the default recipe's
# training split only (the domain randomisation the paper proposes, none of the passage and doorway
# splits the shipped model adds), 40 epochs, the best epoch by validation, one thread.
#   usage: tools/train/train_paper_config.sh BUILD WORK   (BUILD: a build with the tools; WORK: scratch)
# The same recipe on other data, for experiments judged by the benchmark (docs/navigation.md):
#   RECIPE=tools/sim/recipes/real_lasers.recipe TRAIN="train_real_half_degree train_real_one_degree" \
#   VAL=val_real tools/train/train_paper_config.sh BUILD WORK
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
work=$2
recipe=${RECIPE:-$root/tools/sim/recipes/default.recipe}
read -r -a train_splits <<< "${TRAIN:-train}"
val=${VAL:-val}
mkdir -p "$work"
data=$work/dataset
"$build/tools/sim/hallucinate-sim" generate --recipe "$recipe" --out "$data" --quiet
/usr/bin/python3 - "$data" "${train_splits[@]}" <<'PY'
import sys
import numpy as np
d = sys.argv[1]
for axis in ("x", "y"):
    np.save(f"{d}/train_all_{axis}.npy", np.concatenate([np.load(f"{d}/{s}_{axis}.npy") for s in sys.argv[2:]]))
PY
"$build/tools/train/hallucinate-train" --train-x "$data/train_all_x.npy" --train-y "$data/train_all_y.npy" \
  --val-x "$data/${val}_x.npy" --val-y "$data/${val}_y.npy" --skip add --gamma 2 --noise 0.02 --threads 1 \
  --epochs 40 --seed 0 --out "$work/model.safetensors" | tee "$work/train.log"
tests=()
for f in "$data"/test*_x.npy; do tests+=(--split "$(basename "$f" _x.npy)"); done
"$build/tools/train/hallucinate-eval" --weights "$work/model.safetensors" --data "$data" "${tests[@]}" | tee "$work/eval.txt"
echo "trained: $work/model.safetensors (weights/paper_config0.safetensors when run with the defaults)"
