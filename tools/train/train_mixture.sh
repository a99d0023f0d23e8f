#!/usr/bin/env bash
# Trains the shipped model, weights/default.safetensors, from nothing: a mixture of two Laplace
# hypotheses per beam (head.hpp) on DeepMixtureSpec (five levels, 16-32-64-128-256), by negative
# log-likelihood (Adam, its rate falling from 1e-3 to 1e-5 over 20 epochs on a cosine), on the point
# model's data (tables_passages.recipe, the five training splits of train_shipped.sh) plus training
# pairs from navigation-benchmark-like scenes, in the seen styles and in the varied furniture style
# (docs/dataset.md), drawn with another seed than the benchmark's (tools/train/navbench_windows.py);
# then fits its risk calibration on the validation split (tools/train/fit_risk_calibration.py), chooses
# its default risk level on validation scenes of the benchmark (seed 11, seen styles;
# tools/train/choose_risk.py), then a farther level beyond a distance beside it (default_far, the
# same scenes at full count), and evaluates it. One thread; a rerun with the same build gives the same file.
#   usage: tools/train/train_mixture.sh BUILD WORK      (BUILD: a build with the tools; WORK: scratch)
#   TRAIN_STYLES (default "seen varied", the shipped model's): the styles of the benchmark-like scenes,
#   one set of scenes per word (seen: the model shipped before this one; varied: docs/dataset.md).
#   EXTRA_SPLITS="train_varied ...": more training splits of tables_passages.recipe.
#   LOSS (default nll, the shipped model's): nll or truncated_nll (hallucinate-train --loss).
#   SEED (default 3, the shipped model's): the trainer's seed.
#   HEAD (default mixture2_deep, the shipped model's): the network, hallucinate-train --head (e.g.
#   mixture2_wide: twice the channels). THREADS (default 1): the trainer's threads.
#   SCENES_FROM=DIR: take the benchmark-like scenes' pairs from an earlier run's WORK (DIR/scene_pairs_STYLE)
#   instead of drawing them again (about 4 minutes a style).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
work=$2
mkdir -p "$work"
py=/usr/bin/python3
data=$work/dataset
"$build/tools/sim/hallucinate-sim" generate --recipe "$root/tools/sim/recipes/tables_passages.recipe" --out "$data" --quiet
scene_sets=()
for styles in ${TRAIN_STYLES:-seen varied}; do
  if [ -n "${SCENES_FROM:-}" ]; then  # another run's drawn scenes (the same build's): the same pairs
    [ -f "$SCENES_FROM/scene_pairs_$styles/train_x.npy" ] || { echo "train_mixture.sh: SCENES_FROM: no $SCENES_FROM/scene_pairs_$styles/train_x.npy" >&2; exit 2; }
    scene_sets+=("$SCENES_FROM/scene_pairs_$styles")
    continue
  fi
  "$build/tools/navbench/hallucinate-navbench" --seed 7 --per-family 1500 --scenarios "$work/scenes_$styles" --scenarios-only \
    --train-styles "$styles"
  $py "$root/tools/train/navbench_windows.py" "$work/scenes_$styles" "$work/scene_pairs_$styles"
  scene_sets+=("$work/scene_pairs_$styles")
done
train_splits=(train train_passages train_doorways train_doorway_tables train_doorway_tables_deep ${EXTRA_SPLITS:-})
$py - "$data" "$(IFS=,; echo "${scene_sets[*]}")" "${train_splits[@]}" <<'EOF'
import sys
import numpy as np
d, scenes = sys.argv[1:3]
for axis in ("x", "y"):
    parts = [np.load(f"{d}/{split}_{axis}.npy") for split in sys.argv[3:]]
    parts += [np.load(f"{s}/train_{axis}.npy") for s in scenes.split(",")]
    np.save(f"{d}/train_all_{axis}.npy", np.concatenate(parts).astype(np.float32))
EOF
"$build/tools/train/hallucinate-train" --train-x "$data/train_all_x.npy" --train-y "$data/train_all_y.npy" \
  --val-x "$data/val_x.npy" --val-y "$data/val_y.npy" --head "${HEAD:-mixture2_deep}" --loss "${LOSS:-nll}" --noise 0.02 --threads "${THREADS:-1}" \
  --lr 0.001 --lr-schedule cosine --lr-final 0.00001 --seed "${SEED:-3}" --epochs 20 --out "$work/model.safetensors" | tee "$work/train.log"
# The risk calibration first, so that the levels the benchmark tries, and the one chosen, are asked levels.
"$build/tools/train/hallucinate-eval" --weights "$work/model.safetensors" --data "$data" --split val \
  --calibration "$work/tables_passages_val_calibration.csv" > "$work/eval_val.txt"
$py "$root/tools/train/fit_risk_calibration.py" --csv "$work/tables_passages_val_calibration.csv" \
  --weights "$work/model.safetensors" --out "$work/default.safetensors" | tee "$work/risk_calibration.txt"
"$build/tools/navbench/hallucinate-navbench" --no-default-models --seed 11 --per-family 10 \
  --weights "$work/default.safetensors" --name model --risk 0.05,0.1,0.15,0.2,0.25,0.3,0.4,0.5,0.6,0.7,0.8 \
  --csv "$work/validation.csv" > "$work/validation.md"
$py "$root/tools/train/choose_risk.py" --csv "$work/validation.csv" --name model --weights "$work/default.safetensors" \
  | tee "$work/choose_risk.txt"
# Beside that level, a farther one beyond a distance (default_far, or none), on all of seed 11's
# validation scenes (940, the benchmark's counts): only the far levels at or above the chosen one.
risk=$($py -c "import sys; sys.path.insert(0, sys.argv[2]); from hallucinate_ref import load_file; print(load_file(sys.argv[1])[1]['default_risk'])" \
  "$work/default.safetensors" "$root/python")
fars=$($py -c "import sys; a=float(sys.argv[1]); print(','.join(['off'] + [f'{d}:{b}' for d in (1.5, 2, 2.5, 3, 4) for b in (0.4, 0.5, 0.6) if b >= a]))" "$risk")
"$build/tools/navbench/hallucinate-navbench" --no-default-models --seed 11 --weights "$work/default.safetensors" \
  --name model --risk "$risk" --far "$fars" --csv "$work/validation_far.csv" > "$work/validation_far.md"
$py "$root/tools/train/choose_risk.py" --csv "$work/validation_far.csv" --name model --weights "$work/default.safetensors" \
  --risk "$risk" | tee -a "$work/choose_risk.txt"
held=$work/held_out
"$build/tools/sim/hallucinate-sim" generate --recipe "$root/tools/sim/recipes/held_out.recipe" --out "$held" --quiet
"$build/tools/train/hallucinate-eval" --weights "$work/default.safetensors" --data "$data" --split test \
  --split test_perpendicular_tables --split test_lone_objects --split test_glass --split test_passages \
  --split test_doorways --split test_doorway_tables --split test_doorway_tables_deep \
  --calibration "$work/calibration_test.csv" | tee "$work/eval.txt"
"$build/tools/train/hallucinate-eval" --weights "$work/default.safetensors" --data "$held" \
  --split test_held_out_styles --split test_held_out_layout --calibration "$work/calibration_held_out.csv" \
  | tee "$work/eval_held_out.txt"
echo "trained: $work/default.safetensors (copy into weights/ to ship; the card is weights/MODEL_CARD.md)"
