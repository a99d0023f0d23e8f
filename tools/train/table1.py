#!/usr/bin/python3
"""Table I of the paper, reproduced with hallucinate-train on the simulator's dataset.

    table1.py run   --data DIR --runs DIR --epochs E [--seeds 0 1 2] [--jobs 2] [--bin BUILD/tools/train]
    table1.py table --runs DIR --out docs/table1.md
    table1.py ship  --runs DIR --weights weights/ [--data DIR]

`run` trains the paper's 7 configurations x seeds (each training single-threaded, `--jobs` at a time,
seed-major order so an interrupted run still covers every configuration), then evaluates each model
on the test split and the hard splits with hallucinate-eval. Logs: RUNS/cN_sS.log, RUNS/cN_sS.eval.
`table` reads those files and writes the table (generated, never typed). `ship` copies the best
configuration-0 model by validation RMSLE to weights/default.safetensors, adds the test figures to
its metadata and writes weights/MODEL_CARD.md."""
import argparse
import concurrent.futures as cf
import math
import os
import shlex
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))

# The paper's Table I: n -> (skip, gamma, noise in metres or 0), and its figures (mean x1e-2, std x1e-3).
CONFIGS = {
    0: ("add", "2", 0.02), 1: ("none", "2", 0.02), 2: ("add", "2", 0.0), 3: ("add", "1/2", 0.02),
    4: ("add", "1", 0.02), 5: ("add", "4", 0.02), 6: ("none", "1", 0.0),
}
PAPER = {0: (2.865, 0.31), 1: (3.059, 1.45), 2: (2.838, 0.57), 3: (2.885, 1.27), 4: (2.938, 1.01),
         5: (2.869, 0.47), 6: (3.065, 0.76)}
HARD = ["test_perpendicular_tables", "test_lone_objects", "test_glass"]


def name(n, seed):
    return f"c{n}_s{seed}"


def train_command(a, n, seed):
    skip, gamma, noise = CONFIGS[n]
    return [os.path.join(a.bin, "hallucinate-train"), "--data", a.data, "--out", os.path.join(a.runs, name(n, seed) + ".safetensors"),
            "--epochs", str(a.epochs), "--seed", str(seed), "--skip", skip, "--gamma", gamma, "--noise", str(noise),
            "--threads", "1"]


def one_run(a, n, seed):
    base = os.path.join(a.runs, name(n, seed))
    if os.path.exists(base + ".eval"):
        return f"{name(n, seed)}: already done"
    cmd = train_command(a, n, seed)
    if os.path.exists(base + ".safetensors.ckpt"):
        cmd.append("--resume")
    t0 = time.time()
    with open(base + ".log", "a") as log:
        log.write("$ " + " ".join(map(shlex.quote, cmd)) + "\n")
        log.flush()
        r = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        return f"{name(n, seed)}: training failed ({r.returncode}), see {base}.log"
    ev = [os.path.join(a.bin, "hallucinate-eval"), "--weights", base + ".safetensors", "--data", a.data, "--threads", "1",
          "--split", "test"] + sum((["--split", h] for h in HARD if os.path.exists(os.path.join(a.data, h + "_x.npy"))), [])
    r = subprocess.run(ev, capture_output=True, text=True)
    if r.returncode != 0:
        return f"{name(n, seed)}: evaluation failed: {r.stderr.strip()}"
    with open(base + ".eval.tmp", "w") as f:
        f.write("$ " + " ".join(map(shlex.quote, ev)) + "\n" + r.stdout)
    os.replace(base + ".eval.tmp", base + ".eval")
    return f"{name(n, seed)}: done in {time.time() - t0:.0f} s"


def run(a):
    os.makedirs(a.runs, exist_ok=True)
    jobs = [(n, s) for s in a.seeds for n in CONFIGS]
    print(f"{len(jobs)} trainings, {a.epochs} epochs each, {a.jobs} at a time", flush=True)
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        for msg in pool.map(lambda j: one_run(a, *j), jobs):
            print(time.strftime("%H:%M:%S"), msg, flush=True)


def read_eval(path):
    out = {}
    for line in open(path):
        f = line.split()
        if f and f[0] == "split":
            out[f[1]] = dict(samples=int(f[3]), rmsle=float(f[5]), baseline=float(f[7]))
    return out


def read_log(path):
    """Epochs run, best validation RMSLE and its epoch, mean seconds per epoch, the command."""
    epochs, best, best_epoch, times, cmd = 0, math.inf, 0, [], ""
    for line in open(path):
        if line.startswith("$ ") and not cmd:
            cmd = line[2:].strip()
        f = line.split()
        if f and f[0] == "epoch":
            epochs = int(f[1].split("/")[0])
            v = float(f[f.index("val_rmsle") + 1])
            if v < best:
                best, best_epoch = v, epochs
            times.append(float(f[f.index("time") + 1].rstrip("s")))
    return dict(epochs=epochs, best_val=best, best_epoch=best_epoch, seconds=statistics.mean(times) if times else 0, cmd=cmd)


def collect(runs):
    res = {}
    for n in CONFIGS:
        for fn in sorted(os.listdir(runs)):
            if fn.startswith(f"c{n}_s") and fn.endswith(".eval"):
                seed = int(fn[len(f"c{n}_s"):-5])
                base = os.path.join(runs, fn[:-5])
                res.setdefault(n, []).append(dict(seed=seed, eval=read_eval(base + ".eval"), log=read_log(base + ".log")))
    return res


def mean_std(v):
    return statistics.mean(v), (statistics.stdev(v) if len(v) > 1 else float("nan"))


def table(a):
    res = collect(a.runs)
    if 0 not in res:
        sys.exit("no finished configuration-0 runs in " + a.runs)
    L = []
    w = L.append
    epochs = sorted({r["log"]["epochs"] for rs in res.values() for r in rs})
    secs = [r["log"]["seconds"] for rs in res.values() for r in rs]
    any_eval = res[0][0]["eval"]
    w("# Table I, reproduced on the simulated dataset")
    w("")
    w(f"Generated by `tools/train/table1.py table --runs {os.path.relpath(a.runs, ROOT) if a.runs.startswith(ROOT) else a.runs}` "
      "from the training logs and hallucinate-eval outputs; do not edit by hand.")
    w("")
    w(f"- Data: the simulator's default recipe (`tools/sim/recipes/default.recipe`), "
      f"{any_eval['test']['samples']} test pairs; models trained on the train split, best epoch by validation RMSLE.")
    w(f"- Budget: {', '.join(map(str, epochs))} epochs per training (the paper: 2000), batch 32, Adam 1e-3, flip p = 0.5, "
      f"noise sigma in metres; one thread per training, two trainings at a time on a shared 2-core machine "
      f"(mean {statistics.mean(secs):.1f} s per epoch including validation).")
    w("- RMSLE on scaled values, mean of per-batch (32) values over the test split, as in the paper. "
      "std is the sample standard deviation over seeds (n - 1).")
    w("")
    w("| n | skip | gamma | sigma_n | seeds | mean (x1e-2) | std (x1e-3) | vs. n = 0 | paper mean (x1e-2) | paper std (x1e-3) |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    m0 = mean_std([r["eval"]["test"]["rmsle"] for r in res[0]])[0]
    stats = {}
    for n, (skip, gamma, noise) in CONFIGS.items():
        if n not in res:
            w(f"| {n} | {'yes' if skip == 'add' else 'no'} | {gamma} | {noise or 'none'} | 0 | not run | | | {PAPER[n][0]} | {PAPER[n][1]} |")
            continue
        v = [r["eval"]["test"]["rmsle"] for r in res[n]]
        m, s = mean_std(v)
        stats[n] = (m, s, len(v))
        w(f"| {n} | {'yes' if skip == 'add' else 'no'} | {gamma} | {noise if noise else 'none'} | {len(v)} | {100 * m:.3f} | "
          f"{1000 * s:.2f} | {100 * (m - m0) / m0:+.1f} % | {PAPER[n][0]} | {PAPER[n][1]} |")
    base = any_eval["test"]["baseline"]
    w(f"| raw laser | | | | | {100 * base:.3f} | | {100 * (base - m0) / m0:+.1f} % | | |")
    w("")
    w("## Hard splits (mean test RMSLE x1e-2 over seeds; unseen scenes of the paper's failure cases)")
    w("")
    hard = [h for h in HARD if h in any_eval]
    w("| n | " + " | ".join(h.replace("test_", "") for h in hard) + " |")
    w("|---|" + "---|" * len(hard))
    for n in CONFIGS:
        if n in res:
            w(f"| {n} | " + " | ".join(f"{100 * statistics.mean(r['eval'][h]['rmsle'] for r in res[n]):.3f}" for h in hard) + " |")
    w("| raw laser | " + " | ".join(f"{100 * any_eval[h]['baseline']:.3f}" for h in hard) + " |")
    w("")
    w("## The paper's claims, checked against these numbers")
    w("")
    w("A difference counts as real when it exceeds twice the standard error of the difference of the two means.")
    w("")

    def compare(a_, b_):
        (ma, sa, na), (mb, sb, nb) = stats[a_], stats[b_]
        se = math.sqrt((sa ** 2 if sa == sa else 0) / na + (sb ** 2 if sb == sb else 0) / nb)
        return ma - mb, se

    def claim(text, a_, b_, want_lower, verdicts=None):
        if a_ not in stats or b_ not in stats:
            w(f"- {text}: not measured (configuration missing).")
            return
        d, se = compare(a_, b_)
        if stats[a_][2] < 2 or stats[b_][2] < 2:
            w(f"- {text}: n={a_} minus n={b_} = {100 * d:+.3f}e-2: **too few seeds to tell**.")
            return
        v = verdicts or {"none": "no measurable difference here", "as_claimed": "holds",
                         "opposite": "does not hold (the opposite is measured)"}
        if abs(d) <= 2 * se:
            verdict = v["none"]
        elif (d < 0) == want_lower:
            verdict = v["as_claimed"]
        else:
            verdict = v["opposite"]
        w(f"- {text}: n={a_} minus n={b_} = {100 * d:+.3f}e-2 (2 SE = {200 * se:.3f}e-2): **{verdict}**.")

    claim("Skip connections help (n=0 vs n=1, with gamma 2 and noise)", 0, 1, True)
    claim("Skip connections help (n=4 vs n=6, gamma 1; noise differs)", 4, 6, True)
    claim("gamma 2 beats gamma 1 (n=0 vs n=4)", 0, 4, True)
    claim("gamma 2 beats gamma 1/2 (n=0 vs n=3)", 0, 3, True)
    claim("gamma 4 is too much: gamma 2 beats gamma 4 (n=0 vs n=5)", 0, 5, True)
    claim("Noise barely changes the mean (n=0 with noise vs n=2 without; the paper has n=2 0.9 % better)", 0, 2, False,
          {"none": "holds (no measurable difference)", "as_claimed": "does not hold: without noise is measurably better",
           "opposite": "does not hold: noise measurably improves the mean here"})
    if 0 in stats and 2 in stats and stats[0][2] > 1 and stats[2][2] > 1:
        ratio = stats[2][1] / stats[0][1] if stats[0][1] > 0 else float("inf")
        w(f"- Noise roughly halves the spread across trainings (paper: std 0.57 -> 0.31): here std without noise / with noise = "
          f"{ratio:.2f} (from {stats[0][2]} and {stats[2][2]} seeds; a standard deviation from 3 seeds is itself uncertain by "
          "about +-50 %).")
    stalled = [(n, r) for n in CONFIGS for r in res.get(n, []) if r["eval"]["test"]["rmsle"] >= r["eval"]["test"]["baseline"]]
    if stalled:
        w("- Trainings that ended worse than the raw laser (stalled early at a poor solution; the cause is not "
          "diagnosed here): " + ", ".join(
              f"{name(n, r['seed'])} (test {r['eval']['test']['rmsle']:.4f}, best val at epoch {r['log']['best_epoch']})"
              for n, r in stalled) + ". Without them: " + "; ".join(
              f"n={n} mean {100 * statistics.mean(x['eval']['test']['rmsle'] for x in res[n] if (n, x) not in stalled):.3f}e-2"
              for n in sorted({n for n, _ in stalled}) if any((n, x) not in stalled for x in res[n])) + ".")
    else:
        w("- No training ended worse than the raw laser.")
    w("")
    w("## Caveats")
    w("")
    w(f"- The budget is {', '.join(map(str, epochs))} epochs, not 2000: every model is still improving "
      "(see the best epochs below), so these are early-training comparisons. Differences that need long training "
      "to appear (or that long training removes) cannot show here.")
    w("- The data are simulated scenes (domain-randomised furniture, analytic ground truth), not the authors' two "
      "building floors, so absolute figures are not comparable with the paper's; the relative ones are the point.")
    w("- Three seeds per configuration (the paper: five). A standard deviation from three values is itself "
      "uncertain by roughly +-50 %, so spread comparisons are weak evidence either way.")
    w("")
    w("## Runs")
    w("")
    w("| run | epochs | best epoch | val RMSLE | test RMSLE | s/epoch |")
    w("|---|---|---|---|---|---|")
    for n in CONFIGS:
        for r in sorted(res.get(n, []), key=lambda r: r["seed"]):
            lg = r["log"]
            w(f"| {name(n, r['seed'])} | {lg['epochs']} | {lg['best_epoch']} | {lg['best_val']:.5f} | "
              f"{r['eval']['test']['rmsle']:.5f} | {lg['seconds']:.1f} |")
    w("")
    w(f"Command of the first run: `{res[0][0]['log']['cmd']}`")
    text = "\n".join(L) + "\n"
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, a.out)
    print(f"wrote {a.out}")


def ship(a):
    from hallucinate_ref import load_file, save_file  # noqa: E402
    res = collect(a.runs)
    best = min(res[0], key=lambda r: r["log"]["best_val"])
    src = os.path.join(a.runs, name(0, best["seed"]) + ".safetensors")
    tensors, meta = load_file(src)
    ev = best["eval"]
    meta["test_rmsle"] = f"{ev['test']['rmsle']:.6f}"
    meta["test_baseline_rmsle"] = f"{ev['test']['baseline']:.6f}"
    for h in HARD:
        if h in ev:
            meta[h + "_rmsle"] = f"{ev[h]['rmsle']:.6f}"
    meta["dataset"] = "hallucinate-sim default recipe (tools/sim/recipes/default.recipe), train split"
    os.makedirs(a.weights, exist_ok=True)
    out = os.path.join(a.weights, "default.safetensors")
    # save_file replaces the run's crc32 (from hallucinate-train) with the checksum of the new file.
    save_file(tensors, out + ".tmp", meta)
    os.replace(out + ".tmp", out)
    lg = best["log"]
    cmd = lg["cmd"].replace(a.runs + "/", "").replace(a.data, "DATASET") if a.data else lg["cmd"]
    cmd = "BUILD/tools/train/hallucinate-train" + cmd.split("hallucinate-train", 1)[1]
    card = f"""# weights/default.safetensors: model card

Generated by `tools/train/table1.py ship`; the numbers come from the run's log and hallucinate-eval.

- Network: the authors' shape (N = 126 beams, channels 16-32-64-128, kernel 5, stride 2), skip connections
  (add), gamma 2: Table I configuration 0, `hallucinate::DefaultSpec`. State_dict with the authors' key
  names; loads with `hallucinate::io::load_safetensors_file` into `hallucinate::Network<hallucinate::DefaultSpec>`
  and with `python/hallucinate_ref` (`load_file` + `AutoEncoder.load_state_dict`).
- Data recipe: `hallucinate-sim generate --recipe tools/sim/recipes/default.recipe` (seed 2018, S300 preset:
  0.5 degree beams, 30 m max range, 0.21 m laser height, robot height 1.5 m, analytic ground truth, domain
  randomised furniture); trained on the train split ({res[0][0]['eval']['test']['samples']} test pairs held out by scene).
  Preprocessing: NaN and +inf -> 30 m, / 30, clamp to [0, 1]; target min(x, y).
- Recipe: Adam lr 1e-3, batch 32, RMSLE on scaled values, flip p = 0.5, Gaussian input noise sigma 0.02 m,
  {lg['epochs']} epochs (the paper: 2000; this is the budget that fit the machine), best epoch by validation:
  {lg['best_epoch']} (val RMSLE {lg['best_val']:.5f}). Seed {best['seed']}, the best of {len(res[0])} seeds by validation.
- Test RMSLE (scaled, mean over batches of 32): **{ev['test']['rmsle']:.5f}**; raw-laser baseline (y = x):
  {ev['test']['baseline']:.5f}.
- Hard splits (unseen scenes): """ + "; ".join(
        f"{h.replace('test_', '')} {ev[h]['rmsle']:.5f} (baseline {ev[h]['baseline']:.5f})" for h in HARD if h in ev) + f""".
- Reproduce (from the repository root, with the dataset in DATASET and a build in BUILD):

      BUILD/tools/sim/hallucinate-sim generate --recipe tools/sim/recipes/default.recipe --out DATASET
      {cmd}

  Training is deterministic for a given seed, thread count (here 1 thread), trainer build and CPU
  vector width: another thread count, another -march or a later change to the trainer's summation
  order gives a slightly different model (within the seed-to-seed spread of docs/table1.md), not
  the same bits.
- Limits: trained on simulated scans only; see docs/table1.md for how it compares with the paper and
  docs/training.md for the recipe's choices.
"""
    with open(os.path.join(a.weights, "MODEL_CARD.md"), "w") as f:
        f.write(card)
    print(f"shipped {src} (seed {best['seed']}) to {out}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--data", required=True)
    r.add_argument("--runs", required=True)
    r.add_argument("--epochs", type=int, required=True)
    r.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--bin", default=os.path.join(ROOT, "build-train", "tools", "train"))
    t = sub.add_parser("table")
    t.add_argument("--runs", required=True)
    t.add_argument("--out", default=os.path.join(ROOT, "docs", "table1.md"))
    s = sub.add_parser("ship")
    s.add_argument("--runs", required=True)
    s.add_argument("--weights", default=os.path.join(ROOT, "weights"))
    s.add_argument("--data", default="")
    a = p.parse_args()
    for k in ("data", "runs", "out", "weights", "bin"):
        if getattr(a, k, None):
            setattr(a, k, os.path.abspath(getattr(a, k)))
    {"run": run, "table": table, "ship": ship}[a.cmd](a)


if __name__ == "__main__":
    main()
