#!/usr/bin/env bash
# Fine-tunes a model on the robot's own building from a recording of a drive (docs/finetune.md):
#   bash tools/train/finetune.sh BUILD RECORDING OUT.safetensors [BASE.safetensors]
# 1. hallucinate-label: the paper's labels y = min(laser, depth camera), built from what the camera saw
#    within FINETUNE_ACCUMULATE seconds (default 60) of each scan; a beam whose way out the camera
#    never saw is unlabelled (label mask 0) and teaches nothing.
# 2. hallucinate-train: BASE (default: the shipped model, weights/default.safetensors) trained on the
#    labelled beams for FINETUNE_EPOCHS epochs (default 3) but at most FINETUNE_MINUTES minutes
#    (default 10) on two threads, at FINETUNE_LR (default 3e-5, a thirtieth of the from-scratch rate),
#    every BatchNorm normalising by BASE's running statistics and keeping them (--frozen-statistics:
#    re-estimated on one building they alone raised its near misses there); OUT is its last epoch and
#    keeps BASE's default risk levels (default_risk, default_far) and risk calibration. What this does to a model, measured: docs/finetune.md.
# BUILD is a build with the tools (e.g. build/release); the labelled pairs go to OUT's folder.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
if [ $# -lt 3 ]; then
  echo "usage: bash tools/train/finetune.sh BUILD RECORDING OUT.safetensors [BASE.safetensors]" >&2
  exit 2
fi
build=$1 recording=$2 out=$3
base=${4:-$root/weights/default.safetensors}
labels="${out%.safetensors}.labels"
"$build/tools/train/hallucinate-label" "$recording" --out "$labels" --accumulate "${FINETUNE_ACCUMULATE:-60}"
"$build/tools/train/hallucinate-train" --train-x "$labels/train_x.npy" --train-y "$labels/train_y.npy" \
  --train-mask "$labels/train_mask.npy" --init "$base" --lr "${FINETUNE_LR:-3e-5}" --epochs "${FINETUNE_EPOCHS:-3}" \
  --time-limit "${FINETUNE_MINUTES:-10}" --frozen-statistics --threads 2 --out "$out"
