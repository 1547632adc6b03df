#!/usr/bin/env python3
"""Issue #7's scaling and threading table from `demlab bench` runs.

For every case and particle count, runs `demlab bench --repeat K` on 1 and
on T threads (the runs alternate, so a change of machine load hits both),
and prints one markdown table: median particle-steps per second, the
spread (max - min)/median of the K runs, bytes per particle, the cost per
particle-step relative to the case at 20,000 particles (linear scaling: 1),
and the parallel efficiency rate(T) / (T rate(1)). Also the load average
before and after, the measure of how shared the machine was.

usage: bench/scaling.py [--demlab build/demlab] [--sizes 2000,20000,200000]
                        [--cases bonded_block_3d,settling_3d,bonded_block_2d]
                        [--threads 2] [--repeat 3] [--steps N] [--out table.md]
"""
import argparse
import json
import os
import subprocess
import sys


def bench_once(demlab, case, n, threads, steps):
    cmd = [demlab, "bench", "--case", case, "--particles", str(n), "--threads", str(threads), "--steps", str(steps)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.splitlines()[-1])


def bench(demlab, case, n, thread_counts, repeat, steps):
    """Alternates the thread counts run by run; returns per count the median
    run's fields with the spread of the rates."""
    runs = {t: [] for t in thread_counts}
    for _ in range(repeat):
        for t in thread_counts:
            runs[t].append(bench_once(demlab, case, n, t, steps))
    out = {}
    for t, rs in runs.items():
        rs.sort(key=lambda r: r["particle_steps_per_s"])
        rates = [r["particle_steps_per_s"] for r in rs]
        med = dict(rs[len(rs) // 2])
        med["spread"] = (rates[-1] - rates[0]) / med["particle_steps_per_s"]
        out[t] = med
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--demlab", default="build/demlab")
    ap.add_argument("--sizes", default="2000,20000,200000")
    ap.add_argument("--cases", default="bonded_block_3d,settling_3d,bonded_block_2d")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--steps", type=int, default=-1, help="timed steps per run (-1: each case's default)")
    ap.add_argument("--out")
    a = ap.parse_args()
    if not os.access(a.demlab, os.X_OK):
        sys.exit(f"scaling.py: {a.demlab}: not an executable (build first, or pass --demlab)")
    sizes = [int(s) for s in a.sizes.split(",")]
    cases = a.cases.split(",")
    load0 = os.getloadavg()
    rows = []
    for case in cases:
        res = {}
        for n in sizes:
            res[n] = bench(a.demlab, case, n, (1, a.threads), a.repeat, a.steps)
        ref = res.get(20000, res[sizes[0]])[1]["particle_steps_per_s"]
        for n in sizes:
            one, many = res[n][1], res[n][a.threads]
            r1, rt = one["particle_steps_per_s"], many["particle_steps_per_s"]
            rows.append([case, n, one["contacts"], f"{r1 / 1e6:.2f} ({one['spread'] * 100:.1f} %)",
                         f"{rt / 1e6:.2f} ({many['spread'] * 100:.1f} %)", f"{ref / r1:.2f}",
                         f"{rt / (a.threads * r1) * 100:.0f} %", f"{one['bytes_per_particle']:.0f}"])
    load1 = os.getloadavg()
    head = ["case", "particles", "contacts", "M p-steps/s, 1 thread (spread)",
            f"M p-steps/s, {a.threads} threads (spread)", "cost per p-step vs 20k", "parallel efficiency",
            "bytes/particle"]
    lines = [f"median of {a.repeat} runs; load average {load0[0]:.2f} before, {load1[0]:.2f} after", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
