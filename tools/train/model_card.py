#!/usr/bin/python3
"""Writes weights/POINT_MODEL.md and the file to ship from one run of tools/train/train_shipped.sh:
every figure is read from that run's logs (stage*.log) and its hallucinate-eval output (eval.txt),
none is typed. The shipped file is the run's model.safetensors, tensors unchanged, with the test
figures and the recipe added to its metadata (and its crc32 renewed)."""
import argparse
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from hallucinate_ref import load_file, save_file  # noqa: E402

SPLITS = [("test", "test (unseen scenes of the default mix)"),
          ("test_perpendicular_tables", "perpendicular tables"),
          ("test_lone_objects", "lone objects"),
          ("test_glass", "glass"),
          ("test_passages", "corridors blocked by tables"),
          ("test_doorways", "tables in front of doorways"),
          ("test_doorway_tables", "tables spanning a doorway"),
          ("test_doorway_tables_deep", "tables spanning a doorway, deep rooms behind")]


def stage(path):
    text = open(path).read()
    best = re.search(r"best val_rmsle ([0-9.]+) at epoch (\d+)", text)
    epochs = re.findall(r"^epoch \d+/(\d+)", text, re.M)
    pairs = re.search(r"training on (\d+) pairs", text)
    return dict(val=float(best.group(1)), best_epoch=int(best.group(2)), epochs=int(epochs[-1]),
                pairs=int(pairs.group(1)))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--work", required=True)
    p.add_argument("--out", required=True, help="the model card to write")
    p.add_argument("--weights-out", required=True, help="the weights file to write")
    p.add_argument("--train-splits", required=True, nargs="+", help="the training splits, in the order joined")
    a = p.parse_args()
    st = [stage(f"{a.work}/stage{i}.log") for i in (1, 2, 3)]
    ev = {}
    for line in open(f"{a.work}/eval.txt"):
        m = re.match(r"split (\S+) samples (\d+) rmsle ([0-9.]+) baseline_rmsle ([0-9.]+)", line)
        if m:
            ev[m.group(1)] = (int(m.group(2)), float(m.group(3)), float(m.group(4)))
    rows = "\n".join(f"| {label} | {ev[k][0]} | **{ev[k][1]:.5f}** | {ev[k][2]:.5f} |" for k, label in SPLITS if k in ev)
    lrs = ("1e-3", "2e-4", "5e-5")
    stages = "\n".join(f"  {i + 1}. lr {lrs[i]}, seed {i}, {s['epochs']} epochs, kept the best by validation: epoch "
                       f"{s['best_epoch']} (val RMSLE {s['val']:.5f})" for i, s in enumerate(st))
    card = f"""# weights/point.safetensors: the point model (shipped as default.safetensors until session 6)

Written by `tools/train/model_card.py` from the run of `tools/train/train_shipped.sh` that made the
file; every figure below comes from that run's logs and `hallucinate-eval`.

- Network: the authors' shape (N = 126 beams, channels 16-32-64-128, kernel 5, stride 2), skip
  connections (add), gamma 2: Table I configuration 0, `hallucinate::DefaultSpec` (and, with the same
  file, `hallucinate::DefaultRingSpec` for a 720-beam ring). State_dict with the authors' key names and
  a `crc32` checksum; loads with `hallucinate::io::load_safetensors_file` into
  `hallucinate::Network<hallucinate::DefaultSpec>` and with `python/hallucinate_ref` (`load_file` +
  `AutoEncoder.load_state_dict`).
- Data: `hallucinate-sim generate --recipe tools/sim/recipes/tables_passages.recipe` (seed 2018, S300
  preset: 0.5 degree beams, 30 m max range, laser at 0.21 m, robot height 1.5 m, analytic ground
  truth, domain-randomised furniture). That is the default recipe's splits, unchanged, plus corridors
  blocked by tables, rooms with tables in front of doorways and tables spanning doorways (why:
  [docs/tables.md](../docs/tables.md)).
  Trained on {" + ".join(a.train_splits)}
  ({st[0]['pairs']} pairs), validated on the default val split; every test split holds scenes no
  training split has. The simulator's demo scenes are not in any split.
- Preprocessing: NaN and +inf -> 30 m, / 30, clamp to [0, 1]; target min(x, y).
- Recipe: Adam, batch 32, RMSLE on scaled values, flip p = 0.5, Gaussian input noise sigma 0.02 m,
  one thread, in three stages, each starting from the previous stage's best:
{stages}
- Test RMSLE (scaled, mean over batches of 32), against the raw laser (predict y = x):

| split | pairs | model | raw laser |
| --- | ---: | ---: | ---: |
{rows}

- Reproduce, from the repository root, with a build of the tools in BUILD (about 15 minutes on one
  core of the development machine):

      bash tools/train/train_shipped.sh BUILD WORK

  Training is deterministic for a given seed, thread count (here 1), trainer build and CPU vector
  width (this file: AVX-512). Another thread count, another -march or a later change to the
  trainer's summation order gives a slightly different model, not the same bits.
- Limits: trained on simulated scans only. It does not yet see the table top in the demo scene
  "table blocking a door" well enough for the planner to route around it (see README and
  docs/tables.md); how the recipe compares with the paper: docs/table1.md and docs/training.md.
"""
    open(a.out, "w").write(card)

    tensors, meta = load_file(f"{a.work}/model.safetensors")
    for k in ("dataset", "init"):  # this run's scratch paths
        meta.pop(k, None)
    meta["dataset"] = "hallucinate-sim, tools/sim/recipes/tables_passages.recipe: " + " + ".join(a.train_splits)
    meta["recipe"] = "tools/train/train_shipped.sh: " + "; ".join(
        f"lr {lrs[i]} seed {i} {s['epochs']} epochs best {s['best_epoch']}" for i, s in enumerate(st))
    meta["test_rmsle"] = f"{ev['test'][1]:.6f}"
    meta["test_baseline_rmsle"] = f"{ev['test'][2]:.6f}"
    for k, _ in SPLITS[1:]:
        if k in ev:
            meta[k + "_rmsle"] = f"{ev[k][1]:.6f}"
    save_file(tensors, a.weights_out + ".tmp", meta)
    os.replace(a.weights_out + ".tmp", a.weights_out)


if __name__ == "__main__":
    main()
