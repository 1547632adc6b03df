#!/usr/bin/env python3
"""The plain CIMNE law and its strength extensions side by side on one
packing (issue 18, item 6): every variant runs the same compression and
tension protocols on the same seed and macro targets (so the same compacted,
bonded specimen: a packing depends on the seed and the targets only), and the
table gives E, nu, sigma_c, sigma_t, sigma_c/sigma_t, the strain at peak,
bonds per particle and the run time of each.

usage: side_by_side.py DEMLAB [--dim 2|3] [--out DIR] [--set name=value ...]
Prints a Markdown table; the run files and reports stay in DIR
(default side_by_side_<dim>d). Exits 1 when a run fails.
"""
import argparse
import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

# name, material file, parameter overrides (applied to params or params_3d).
VARIANTS = [
    ("plain law (granite_ldb)", "granite_ldb.json", {}),
    ("interaction range 1.3", "granite_ldb.json", {"range": 1.3}),
    ("moment bonds kr 1, mr 10", "granite_ldb.json", {"kr": 1.0, "mr": 10.0}),
    ("moment bonds kr 1, mr 10, R_T/R_n 10", "granite_ldb.json", {"kr": 1.0, "mr": 10.0, "rt_rn": 10.0}),
    ("granite_ldb_moment (calibrated, {dim}D)", "granite_ldb_moment.json", {}),
]


def material(out, name, base, overrides, dim):
    m = json.loads((ROOT / "materials" / base).read_text())
    key = "params_3d" if dim == 3 else "params"
    if key not in m:
        return None
    p = dict(m[key])
    for k, v in overrides.items():
        if k == "rt_rn":
            p["rt"] = v * p["rn"]
        else:
            p[k] = v
    m[key] = p
    m["name"] = name
    path = out / (name + ".json")
    path.write_text(json.dumps(m, indent=1))
    return path


def run(demlab, protocol, mat, out_h5, sets):
    cmd = [demlab, "run", str(protocol), "--material", str(mat), "--seed", "1", "--threads", "1", "--out", str(out_h5)]
    for s in sets:
        cmd += ["--set", s]
    log = out_h5.with_suffix(".log")
    with open(log, "w") as f:
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        sys.exit(f"side_by_side: {' '.join(cmd)} exited {rc}; see {log}")


def properties(demlab, h5, out):
    subprocess.run([demlab, "report", str(h5), "--kind", "run", "--out", str(out)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return json.loads((out / "summary.json").read_text())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("demlab")
    ap.add_argument("--dim", type=int, default=2, choices=(2, 3))
    ap.add_argument("--out")
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    out = pathlib.Path(a.out or f"side_by_side_{a.dim}d")
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for k, (name, base, overrides) in enumerate(VARIANTS):
        mat = material(out, f"v{k}", base, overrides, a.dim)
        if mat is None:
            continue
        r = {}
        for test in ("compression", "tension"):
            h5 = out / f"v{k}_{test}.h5"
            if not h5.exists():
                run(a.demlab, ROOT / "tests_lab" / f"uniaxial_{test}_{a.dim}d.lua", mat, h5, a.set)
            r[test] = properties(a.demlab, h5, out / f"v{k}_{test}_report")
        c, t = r["compression"], r["tension"]
        bpp = 2 * c["bonds_initial"] / c["meta"]["particles"]
        wall = c["meta"].get("wall_time", float("nan")) + t["meta"].get("wall_time", float("nan"))
        rows.append((name.format(dim=a.dim), c["E"], c["nu"], c["sigma_c"], t["sigma_t"], c["strain_at_peak"], bpp, wall))
    print(f"| model ({a.dim}D, seed 1) | E [GPa] | ν | σc [MPa] | σt [MPa] | σc/σt | strain at peak | bonds per particle | wall c + t [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, E, nu, sc, st, eps, bpp, wall in rows:
        print(f"| {name} | {E / 1e9:.1f} | {nu:.3f} | {sc / 1e6:.1f} | {st / 1e6:.2f} | {sc / st:.1f} | "
              f"{100 * abs(eps):.3f} % | {bpp:.2f} | {wall:.0f} |")


if __name__ == "__main__":
    main()
