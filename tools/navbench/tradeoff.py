"""The navigation benchmark's trade-off: collision rate on blocked scenarios against false-block rate
on reachable goals, one point per row, a distributional model's risk levels joined into a curve.

    /usr/bin/python3 tools/navbench/tradeoff.py RESULTS.csv OUT.svg [--styles seen|held_out]
    /usr/bin/python3 tools/navbench/tradeoff.py RESULTS.csv --budget 20,30   # a table, no plot

RESULTS.csv is what `hallucinate-navbench --csv` writes (several may be concatenated). --budget B: each
model's collision rate at a false-block rate of B %, read off its curve over the risk levels by linear
interpolation between neighbouring levels ('-' where its curve does not reach B), per geometry and
style: one number per curve to compare models whose levels mean different things.
"""
import argparse
import csv
import re
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def family_of(name, row=None):
    """'mixture a=0.05' -> 'mixture', 'mixture a=0.05 far=3:0.5' -> 'mixture far=3:0.5': the rows one
    model gives at its risk levels (with one far level). A row whose CSV says it has a far level its
    name does not (a file's default_far) is its own family, not a point of the one-level curve."""
    family = re.sub(r" a=[0-9.e-]+( |$)", r"\1", name)
    if row is not None and row.get("far_risk") and " far=" not in family:
        family += f" ({float(row['far_risk']):g} beyond {float(row['far_from']):g} m)"
    return family


def collisions_at(points, fb):
    """The lowest collision rate on the curve through `points` (false blocks, collisions) at false-block
    rate fb, by linear interpolation between neighbouring points; None if no segment spans fb."""
    pts = sorted(set(points))
    best = None
    for (f1, c1), (f2, c2) in zip(pts, pts[1:]):
        if f1 <= fb <= f2 and f2 > f1:
            c = c1 + (c2 - c1) * (fb - f1) / (f2 - f1)
            best = c if best is None else min(best, c)
    return best


def budget_table(path, budgets):
    curves = defaultdict(list)
    for r in csv.DictReader(open(path)):
        if r["row"] == "row" or not r["collision_rate"]:
            continue
        key = (family_of(r["row"], r), int(r["beams"]), r["styles"])
        curves[key].append((100 * float(r["false_block_rate"] or 0), 100 * float(r["collision_rate"])))
    names = list(dict.fromkeys(k[0] for k in curves))
    head = [f"{g} beams {s.replace('_', '-')}, FB {b:g} %" for g in (126, 541) for s in ("seen", "held_out") for b in budgets]
    print("| model | " + " | ".join(head) + " |")
    print("| --- |" + " ---: |" * len(head))
    for n in names:
        cells = []
        for g in (126, 541):
            for s in ("seen", "held_out"):
                for b in budgets:
                    c = collisions_at(curves.get((n, g, s), []), b)
                    cells.append("-" if c is None else f"{c:.1f} %")
        print(f"| {n} | " + " | ".join(cells) + " |")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("csv")
    p.add_argument("svg", nargs="?")
    p.add_argument("--styles", default="held_out", choices=["seen", "held_out"])
    p.add_argument("--budget", help="false-block rates in %%, e.g. 20,30: print collisions there")
    a = p.parse_args()
    if a.budget:
        return budget_table(a.csv, [float(b) for b in a.budget.split(",")])
    if not a.svg:
        p.error("OUT.svg is needed without --budget")
    rows = [r for r in csv.DictReader(open(a.csv)) if r["styles"] == a.styles and r["collision_rate"]]
    if not rows:
        raise SystemExit(f"tradeoff.py: no '{a.styles}' rows in {a.csv}")
    geometries = sorted({int(r["beams"]) for r in rows})
    fig, axes = plt.subplots(1, len(geometries), figsize=(5.2 * len(geometries), 4.6), squeeze=False)
    for ax, beams in zip(axes[0], geometries):
        curves = defaultdict(list)
        for r in rows:
            if int(r["beams"]) == beams:
                curves[family_of(r["row"], r)].append(r)
        for name, pts in curves.items():
            pts.sort(key=lambda r: float(r["risk"] or 0.5))
            x = [100 * float(r["false_block_rate"] or 0) for r in pts]
            y = [100 * float(r["collision_rate"]) for r in pts]
            style = "-o" if len(pts) > 1 else "s"
            ax.plot(x, y, style, label=name, markersize=5)
            if len(pts) > 1:
                for xi, yi, r in zip(x, y, pts):
                    ax.annotate(f"{float(r['risk']):g}", (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=7)
        ax.axhline(2, color="grey", lw=0.6, ls=":")
        ax.axvline(10, color="grey", lw=0.6, ls=":")
        ax.set_xlim(-2, 102)
        ax.set_ylim(-2, 102)
        ax.set_xlabel("false blocks: reachable goals refused (%)")
        ax.set_ylabel("collisions: blocked scenarios hit (%)")
        ax.set_title(f"{beams} beams, {a.styles.replace('_', '-')} styles")
        ax.grid(alpha=0.3)
    axes[0][-1].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(a.svg)


if __name__ == "__main__":
    main()
