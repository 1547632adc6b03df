#!/usr/bin/env python3
"""bench/vs/run.py: demlab side by side with LIGGGHTS and YADE (issue 7, part 1).

Prepares each problem once in demlab (one specimen file: parameters,
positions, radii, bonds), runs every code on it `--repeat` times, the codes
in a rotated order each round so that drift in the machine's load hits all
of them alike, and prints one table of medians (also written as Markdown to
OUT/table.md; every single run is in OUT/runs.jsonl). A peer that is not
installed is named and skipped. See bench/vs/README.md for every parameter
and how it is mapped to each peer.

  bench/vs/run.py                      # the full comparison (20,000 + 10,000 spheres, 3 runs each)
  bench/vs/run.py --codes demlab --packing-particles 300 --block-particles 200 --steps 100 --repeat 1
"""
import argparse
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

import specimen  # bench/vs/specimen.py (this script's folder is on sys.path)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ALL_CODES = ["demlab", "demlab2", "liggghts", "yade"]


def die(msg, status=2):
    sys.stderr.write("bench/vs/run.py: error: " + msg + "\n")
    sys.exit(status)


def say(msg):
    sys.stderr.write("bench/vs: " + msg + "\n")
    sys.stderr.flush()


# ------------------------------------------------------------------ the specimen file


def read_specimen(path):
    return specimen.read_specimen(path, die)


# ------------------------------------------------------------------ LIGGGHTS inputs


def liggghts_files(spec, out):
    """Data file and lid mesh for problem (a); returns the -var list."""
    P = spec["param"]
    data = os.path.join(out, "liggghts_packing.data")
    stl = os.path.join(out, "liggghts_lid.stl")
    bx, by, lid = P["box_x"], P["box_y"], P["lid_z"]
    rho = P["density"]
    with open(data, "w") as f:
        f.write("LIGGGHTS data file from %s (bench/vs/run.py)\n\n" % spec["path"])
        f.write("%d atoms\n2 atom types\n\n" % len(spec["x"]))
        m = 0.02 * max(bx, by)
        f.write("%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\n" %
                (-m, bx + m, -m, by + m, -m, lid + 0.2 * (lid + m)))
        f.write("Atoms\n\n")
        for k, ((x, y, z), r) in enumerate(zip(spec["x"], spec["r"])):
            f.write("%d 1 %.17g %.17g %.17g %.17g %.17g\n" % (k + 1, 2.0 * r, rho, x, y, z))
    e = 0.01 * max(bx, by)
    with open(stl, "w") as f:  # the lid: a square of two triangles at z = lid_z
        f.write("solid lid\n")
        for tri in (((-e, -e), (bx + e, -e), (bx + e, by + e)), ((-e, -e), (bx + e, by + e), (-e, by + e))):
            f.write("  facet normal 0 0 -1\n    outer loop\n")
            for (x, y) in tri:
                f.write("      vertex %.17g %.17g %.17g\n" % (x, y, lid))
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid lid\n")
    # demlab's dashpot: c = 2 xi sqrt(m_eff kn); LIGGGHTS hooke/stiffness:
    # c = gamman m_eff, so gamman = 2 xi sqrt(kn / m_eff) at the mean mass
    # (m_eff = m/2 between spheres, m at a wall).
    m_mean = statistics.fmean(rho * 4.0 / 3.0 * math.pi * r ** 3 for r in spec["r"])
    xi, kn = P["xi"], P["kn"]
    v = {"datafile": data, "lidstl": stl, "kn": kn, "kt": P["kt"],
         "gn_pp": 2 * xi * math.sqrt(kn / (0.5 * m_mean)), "gn_pw": 2 * xi * math.sqrt(kn / m_mean),
         "mu": P["mu"], "dt": P["dt"], "g": P["gravity"], "skin": P["skin"], "box_x": bx, "box_y": by,
         "lid_vz": -P["lid_v"], "every": 100}
    return v


def parse_liggghts_log(path, n, steps):
    text = open(path).read()
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    timed = [l for l in loops if int(l[2]) == steps]
    if not timed:
        raise RuntimeError("no 'Loop time ... for %d steps' line in %s" % (steps, path))
    secs, procs, _, atoms = timed[0]
    rows, header = [], None
    for ln in text.split("\n"):
        f = ln.split()
        if f[:2] == ["Step", "Atoms"]:
            header = f
            continue
        if header and len(f) == len(header):
            try:
                rows.append(dict(zip(header, map(float, f))))
            except ValueError:
                header = None
    # thermo prints at absolute steps 100, 200, ... (2 warm-up steps before
    # the timed run), so the lid force is sampled 2 steps off demlab's samples
    timed_rows = [r for r in rows if "nc" not in r and 2 < r["Step"] <= steps + 2]
    tail = [r["lid[3]"] for r in timed_rows if r["Step"] - 2 > steps - steps // 10 and r["Step"] % 100 == 0]
    last = [r for r in rows if "nc" in r]
    end = [r for r in timed_rows if r["Step"] == steps + 2]  # "run 0" re-adds the mesh force: not that row
    if not last:
        raise RuntimeError("no final thermo line with the contact count in %s" % path)
    contacts = last[-1]["nc"] / 2.0  # contact/atom counts each pair twice
    if int(atoms) != n:
        raise RuntimeError("LIGGGHTS lost atoms: %s of %d left (%s)" % (atoms, n, path))
    secs = float(secs)
    return {"code": "liggghts", "problem": "packing", "threads": int(procs), "particles": n, "steps": steps,
            "seconds": secs, "particle_steps_per_s": n * steps / secs, "contacts": int(round(contacts)),
            "coordination": 2 * contacts / n, "lid_force": end[-1]["lid[3]"] if end else float("nan"),
            "lid_force_last10": statistics.fmean(tail) if tail else float("nan")}


# ------------------------------------------------------------------ running the codes


def run_cmd(cmd, env_extra, log_path, timeout):
    env = dict(os.environ)
    env.update(env_extra)
    with open(log_path, "w") as log:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=log, text=True, env=env, timeout=timeout)
    if p.returncode != 0:
        tail = open(log_path).read()[-1500:]
        raise RuntimeError("%s exited with %d; log %s:\n%s" % (cmd[0], p.returncode, log_path, tail))
    return p.stdout


def make_runners(args, spec, out):
    """[(label, function() -> result dict)] and [(label, reason)] skipped."""
    problem, P = spec["problem"], spec["param"]
    steps = {"packing": args.packing_steps, "block": args.block_steps}[problem]
    steps = args.steps if args.steps > 0 else (steps if steps > 0 else int(P["steps"]))
    n = len(spec["x"])
    runners, skipped = [], []

    def demlab(threads):
        def go(round_no):
            log = os.path.join(out, "%s_demlab%d_run%d.log" % (problem, threads, round_no))
            o = run_cmd([args.demlab, "bench", "--vs", "run", "--input", spec["path"], "--steps", str(steps),
                         "--threads", str(threads)], {"OMP_NUM_THREADS": str(threads)}, log, args.timeout)
            return json.loads(o.strip().split("\n")[-1])
        return go

    for code in args.codes:
        if code in ("demlab", "demlab2"):
            t = 1 if code == "demlab" else 2
            runners.append(("demlab %dT" % t, demlab(t)))
        elif code == "liggghts":
            if problem != "packing":
                continue  # (b) is demlab vs YADE only (issue 7)
            exe = shutil.which(args.liggghts)
            if not exe:
                skipped.append(("liggghts", "'%s' not found (apt-get install liggghts, or give --liggghts)" %
                                args.liggghts))
                continue
            v = liggghts_files(spec, out)

            def go(round_no, exe=exe, v=v):
                log = os.path.join(out, "%s_liggghts_run%d.log" % (problem, round_no))
                cmd = [exe, "-in", os.path.join(HERE, "liggghts_packing.in"), "-log", log]
                vv = dict(v, steps=steps)
                for k, val in vv.items():
                    cmd += ["-var", k, "%.17g" % val if isinstance(val, float) else str(val)]
                run_cmd(cmd, {"OMP_NUM_THREADS": "1", "OMPI_ALLOW_RUN_AS_ROOT": "1",
                              "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}, log + ".stderr", args.timeout)
                r = parse_liggghts_log(log, n, steps)
                r["dt"] = P["dt"]
                return r
            runners.append(("liggghts", go))
        elif code == "yade":
            exe = shutil.which(args.yade)
            if not exe:
                skipped.append(("yade", "'%s' not found (apt-get install yade, or give --yade)" % args.yade))
                continue

            def go(round_no, exe=exe):
                res = os.path.join(out, "%s_yade_run%d.json" % (problem, round_no))
                log = os.path.join(out, "%s_yade_run%d.log" % (problem, round_no))
                if os.path.exists(res):
                    os.remove(res)
                run_cmd([exe, "-j1", "-n", "-x", os.path.join(HERE, "yade_bench.py")],
                        {"OMP_NUM_THREADS": "1", "PYTHONPATH": HERE, "YADE_VS_INPUT": spec["path"], "YADE_VS_STEPS": str(steps),
                         "YADE_VS_OUT": res}, log, args.timeout)
                if not os.path.exists(res):
                    raise RuntimeError("YADE wrote no result (%s); log %s" % (res, log))
                return json.loads(open(res).read())
            runners.append(("yade", go))
        else:
            die("unknown code '%s' in --codes (known: %s)" % (code, ", ".join(ALL_CODES)))
    return runners, skipped, steps


# ------------------------------------------------------------------ the table


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    if isinstance(x, int):
        return "{:,}".format(x)
    return "%.*g" % (digits, x)


def physics(r):
    if r["problem"] == "packing":
        return "Z = %s; lid force %s N (mean of last 10 %%: %s N)" % (
            fmt(r.get("coordination")), fmt(r.get("lid_force")), fmt(r.get("lid_force_last10")))
    peak_ok = r.get("peak_step", 0) < r["steps"] and r.get("end_force", 0) < 0.9 * r.get("peak_force", 0)
    return "bonds %s → %s; peak %s N = %s MPa at step %s (strain %s)%s" % (
        fmt(r.get("bonds_start")), fmt(r.get("bonds_end")), fmt(r.get("peak_force")),
        fmt(r.get("peak_stress", float("nan")) / 1e6), fmt(r.get("peak_step")), fmt(r.get("strain_at_peak")),
        "" if peak_ok else "; peak NOT passed (force still rising at the end)")


def summarise(label, runs):
    ok = [r for r in runs if "error" not in r]
    if not ok:
        return {"label": label, "error": runs[-1]["error"] if runs else "no runs"}
    med = statistics.median(r["seconds"] for r in ok)
    rep = min(ok, key=lambda r: abs(r["seconds"] - med))  # the run nearest the median, for the physics
    s = dict(rep)
    s.update({"label": label, "seconds": med, "rate": rep["particles"] * rep["steps"] / med,
              "runs": len(ok), "all_seconds": [r["seconds"] for r in ok]})
    return s


def table(rows_by_problem, skipped_by_problem, load0, load1, specs, prep_info):
    head = ("| problem | code | threads | particles | steps | Δt [s] | contacts / bonds at end | seconds (median) "
            "| M particle-steps/s | demlab 1T / this | demlab 2T / this | physics check |")
    lines = [head, "|" + "---|" * 12]
    for problem, rows in rows_by_problem.items():
        ref = {r["label"]: r.get("rate") for r in rows if "error" not in r}
        d1, d2 = ref.get("demlab 1T"), ref.get("demlab 2T")
        for r in rows:
            if "error" in r:
                lines.append("| %s | %s | | | | | | failed | | | | %s |" % (
                    problem, r["label"], r["error"].split("\n")[0][:200]))
                continue
            cb = r.get("bonds_end") if problem == "block" else r.get("contacts")
            peer = not r["label"].startswith("demlab")
            lines.append("| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                problem, r["label"].split()[0], r["threads"], fmt(r["particles"]), fmt(r["steps"]), fmt(r["dt"]),
                fmt(cb), fmt(r["seconds"]), fmt(r["rate"] / 1e6), fmt(d1 / r["rate"]) if (d1 and peer) else "—",
                fmt(d2 / r["rate"]) if (d2 and peer) else "—", physics(r)))
        for code, why in skipped_by_problem.get(problem, []):
            lines.append("| %s | %s | | | | | | skipped | | | | %s |" % (problem, code, why))
    notes = ["", "Load average (1 min) at start %.2f, at end %.2f; %d CPU(s)." % (load0, load1, os.cpu_count() or 0)]
    for problem, info in prep_info.items():
        notes.append("Specimen %s: %s" % (problem, ", ".join("%s = %s" % (k, fmt(v)) for k, v in info.items())))
    return "\n".join(lines + notes) + "\n"


def tabulate_runs(path):
    """The table of the runs recorded in a runs.jsonl (medians of the rounds there)."""
    try:
        runs = [json.loads(ln) for ln in open(path) if ln.strip()]
    except (OSError, ValueError) as e:
        die("cannot read the runs file '%s': %s" % (path, e))
    out = os.path.dirname(os.path.abspath(path))
    by_problem, prep_info, rounds = {}, {}, 0
    for r in runs:
        problem = r.get("problem") or ("packing" if "lid_force" in r else "block")
        by_problem.setdefault(problem, {}).setdefault(r["label"], []).append(r)
        rounds = max(rounds, r.get("round", 1))
    for problem in by_problem:
        spec_path = os.path.join(out, problem + ".txt")
        if os.path.exists(spec_path):
            spec = read_specimen(spec_path)
            prep_info[problem] = dict(spec["info"])
            if problem == "block":
                prep_info[problem]["bonds_in_file"] = len(spec["bonds"])
    rows = {p: [summarise(label, rs) for label, rs in labels.items()] for p, labels in by_problem.items()}
    loads = [r["load1"] for r in runs if "load1" in r]
    text = table(rows, {}, min(loads) if loads else float("nan"), max(loads) if loads else float("nan"), {}, prep_info)
    text = text.replace("Load average (1 min) at start", "Load average (1 min) after each run: min").replace(
        ", at end ", ", max ")
    print("Median of the runs in %s (up to %d rounds)\n" % (path, rounds))
    print(text)
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--demlab", default=os.path.join(ROOT, "build", "demlab"), help="the demlab binary")
    ap.add_argument("--liggghts", default="liggghts", help="the LIGGGHTS binary (name on PATH or path)")
    ap.add_argument("--yade", default="yade", help="the YADE binary (name on PATH or path)")
    ap.add_argument("--out", default="bench-vs-out", help="folder for specimens, logs, runs.jsonl, table.md")
    ap.add_argument("--problems", default="packing,block", help="packing (a), block (b), or both")
    ap.add_argument("--codes", default=",".join(ALL_CODES), help="of " + ", ".join(ALL_CODES) +
                    " (demlab2: demlab on 2 threads)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per code (median)")
    ap.add_argument("--packing-particles", type=int, default=20000)
    ap.add_argument("--block-particles", type=int, default=10000)
    ap.add_argument("--steps", type=int, default=-1, help="timed steps of both problems (-1: the specimen's, 20000 / 6000)")
    ap.add_argument("--packing-steps", type=int, default=-1, help="timed steps of (a) (-1: the specimen's, 20000)")
    ap.add_argument("--block-steps", type=int, default=-1, help="timed steps of (b) (-1: the specimen's, 6000)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--reuse", action="store_true", help="reuse the specimen files already in --out")
    ap.add_argument("--timeout", type=float, default=7200, help="seconds per single run")
    ap.add_argument("--from-runs", metavar="RUNS_JSONL",
                    help="no runs: tabulate the runs of an earlier (or interrupted) run.py from its runs.jsonl")
    args = ap.parse_args()
    if args.from_runs:
        return tabulate_runs(args.from_runs)
    args.codes = [c for c in args.codes.split(",") if c]
    for c in args.codes:
        if c not in ALL_CODES:
            die("unknown code '%s' in --codes (known: %s)" % (c, ", ".join(ALL_CODES)))
    problems = [p for p in args.problems.split(",") if p]
    for p in problems:
        if p not in ("packing", "block"):
            die("unknown problem '%s' in --problems (known: packing, block)" % p)
    if args.repeat < 1:
        die("--repeat %d: expected at least 1" % args.repeat)
    if not (os.path.isfile(args.demlab) and os.access(args.demlab, os.X_OK)):
        die("the demlab binary '%s' does not exist or is not executable (build it, or give --demlab)" % args.demlab)
    os.makedirs(args.out, exist_ok=True)
    load0 = os.getloadavg()[0]

    specs, prep_info = {}, {}
    for problem in problems:
        path = os.path.join(args.out, problem + ".txt")
        n = args.packing_particles if problem == "packing" else args.block_particles
        if not (args.reuse and os.path.exists(path)):
            say("preparing %s (%d particles) in demlab ..." % (problem, n))
            o = run_cmd([args.demlab, "bench", "--vs", "prepare", "--problem", problem, "--particles", str(n),
                         "--seed", str(args.seed), "--out", path], {}, os.path.join(args.out, problem + "_prepare.log"),
                        args.timeout)
            say("prepared: " + o.strip().split("\n")[-1][:400])
        specs[problem] = read_specimen(path)
        info = dict(specs[problem]["info"])
        if problem == "block":
            info["bonds_in_file"] = len(specs[problem]["bonds"])
        prep_info[problem] = info

    rows_by_problem, skipped_by_problem = {}, {}
    with open(os.path.join(args.out, "runs.jsonl"), "w") as jl:
        for problem in problems:
            runners, skipped, steps = make_runners(args, specs[problem], args.out)
            skipped_by_problem[problem] = skipped
            for code, why in skipped:
                say("%s: %s %s: skipped" % (problem, code, why))
            runs = {label: [] for label, _ in runners}
            for k in range(args.repeat):
                order = runners[k % len(runners):] + runners[:k % len(runners)] if runners else []
                for label, go in order:
                    say("%s: round %d/%d: %s, %d steps ..." % (problem, k + 1, args.repeat, label, steps))
                    try:
                        r = go(k + 1)
                        say("  %.2f s, %.3g M particle-steps/s" % (r["seconds"], r["particle_steps_per_s"] / 1e6))
                    except Exception as e:  # a peer that fails is reported, the others go on
                        r = {"error": str(e)}
                        say("  failed: " + str(e).split("\n")[0])
                    r.update({"label": label, "round": k + 1, "load1": os.getloadavg()[0]})
                    jl.write(json.dumps(r) + "\n")
                    jl.flush()
                    runs[label].append(r)
            rows_by_problem[problem] = [summarise(label, runs[label]) for label, _ in runners]
    load1 = os.getloadavg()[0]
    text = table(rows_by_problem, skipped_by_problem, load0, load1, specs, prep_info)
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write("# demlab vs LIGGGHTS and YADE (bench/vs/run.py, median of %d)\n\n" % args.repeat + text)
    print(text)
    failed = any("error" in r for rows in rows_by_problem.values() for r in rows if r["label"].startswith("demlab"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
