#!/usr/bin/env python3
"""Turns a Google Benchmark JSON file of hallucinate_bench into the markdown table of bench/README.md:
median of the repetitions, and the ratios the performance issue asks for, all from the same run."""
import json
import sys


def main(path):
    with open(path) as f:
        run = json.load(f)
    rows = {}
    for b in run["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        rows[b["run_name"]] = b
    ctx = run["context"]
    print(f"Run on {ctx.get('host_name', '?')}, {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz, "
          f"{ctx.get('date')}; medians of {next(iter(rows.values())).get('repetitions', 1)} repetitions, CPU time.\n")
    print("| benchmark | label | CPU time (us) | wall time (us) | GFLOP/s | efficiency (of measured peak) |")
    print("|---|---|---|---|---|---|")
    for name, b in rows.items():
        gflops = b.get("GFLOPs")
        eff = b.get("efficiency")
        print(f"| {name} | {b.get('label', '')} | {b['cpu_time']:.1f} | {b['real_time']:.1f} | "
              f"{'' if gflops is None else f'{gflops:.1f}'} | {'' if eff is None else f'{eff:.3f}'} |")
    single = rows.get("BM_SingleScan/0")
    torch1 = rows.get("BM_Libtorch/1")
    ring1 = rows.get("BM_Ring360/cores:1")
    ring2 = rows.get("BM_Ring360/cores:2/real_time")
    windows = rows.get("BM_Ring360Windows")
    print()
    if single and torch1:
        print(f"- libtorch batch 1 / hallucinate single scan: **{torch1['cpu_time'] / single['cpu_time']:.1f}x**")
    if single and ring1:
        print(f"- 360 deg scan (3 lasers, 720-beam ring network, front end) on one core / single scan, CPU "
              f"time: **{ring1['cpu_time'] / single['cpu_time']:.2f}x**")
    if single and ring2:
        print(f"- the same on two cores / single scan, wall time: **{ring2['real_time'] / single['real_time']:.2f}x**")
    net1, net2 = rows.get("BM_RingNetwork/cores:1"), rows.get("BM_RingNetwork/cores:2/real_time")
    if ring1 and net1:
        print(f"- the front end's share of the one-core 360 deg scan (BM_Ring360/cores:1 - BM_RingNetwork/cores:1): "
              f"{ring1['cpu_time'] - net1['cpu_time']:.1f} us")
    if single and windows:
        print(f"- the 360 deg scan through 126-beam windows (blended) on one core / single scan, CPU time: "
              f"{windows['cpu_time'] / single['cpu_time']:.2f}x")
    if single and net2:
        print(f"- the ring network alone on two cores / single scan, wall time: {net2['real_time'] / single['real_time']:.2f}x")
    if net1 and net2:
        print(f"- the ring network, one core / two cores: {net1['cpu_time'] / net2['real_time']:.2f}x faster")
    window2 = rows.get("BM_WindowNetwork/cores:2/real_time")
    if single and window2:
        print(f"- one 126-beam window, one core / two cores: {single['cpu_time'] / window2['real_time']:.2f}x faster")
    if single:
        print(f"- single-scan efficiency: **{single['efficiency']:.3f}** of the measured FMA peak "
              f"({single.get('peak_GFLOPs', 0):.0f} GFLOP/s)")
    default = rows.get("BM_DefaultBuild/dispatch")
    if single and default:
        print(f"- the default-flags build (no -march; the dispatch ran {default.get('label', '?').split(', ')[-1]}) / "
              f"the -march=native single scan, CPU time: **{default['cpu_time'] / single['cpu_time']:.3f}x**")
    for isa in ("avx2", "sse2"):
        forced = rows.get(f"BM_DefaultBuild/{isa}")
        if forced:
            print(f"- the default-flags build forced to {isa}: {forced['cpu_time']:.1f} us, **{forced['efficiency']:.3f}** "
                  f"of the {isa} FMA peak measured in the same run ({forced.get('peak_GFLOPs', 0):.0f} GFLOP/s)")


if __name__ == "__main__":
    main(sys.argv[1])
