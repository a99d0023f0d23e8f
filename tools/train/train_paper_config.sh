#!/usr/bin/env bash
# Trains weights/paper_config0.safetensors: the paper's configuration as the paper trained it, for
# the navigation benchmark's "paper's configuration" row (docs/navigation.md). Table I configuration
# 0 (skip add, gamma 2, noise 0.02 m), Adam lr 1e-3, batch 32, flip p = 0.5, on the default recipe's
# training split only (the domain randomisation the paper proposes, none of the passage and doorway
# splits the shipped model adds), 40 epochs, the best epoch by validation, one thread.
#   usage: tools/train/train_paper_config.sh BUILD WORK   (BUILD: a build with the tools; WORK: scratch)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
work=$2
mkdir -p "$work"
data=$work/dataset
"$build/tools/sim/hallucinate-sim" generate --recipe "$root/tools/sim/recipes/default.recipe" --out "$data" --quiet
"$build/tools/train/hallucinate-train" --train-x "$data/train_x.npy" --train-y "$data/train_y.npy" \
  --val-x "$data/val_x.npy" --val-y "$data/val_y.npy" --skip add --gamma 2 --noise 0.02 --threads 1 \
  --epochs 40 --seed 0 --out "$work/paper_config0.safetensors" | tee "$work/train.log"
"$build/tools/train/hallucinate-eval" --weights "$work/paper_config0.safetensors" --data "$data" --split test \
  --split test_perpendicular_tables --split test_lone_objects --split test_glass | tee "$work/eval.txt"
echo "trained: $work/paper_config0.safetensors (copy it into weights/ to ship)"
