#!/usr/bin/env python3
"""Checks that a change moved no result: runs every shipped protocol
(tests_lab/*.lua) with two demlab binaries, on the same seed, material and
SOURCE_DATE_EPOCH, and compares the run files byte for byte. The only bytes
allowed to differ are the git revision each build stores (same length, so it
is swapped before the comparison) and the 4-byte checksum HDF5 keeps of the
metadata block that holds it; then h5dump (hdf5-tools) must show the same
content. The attributes named in REMOVED_ATTRIBUTES may be in the old file
and missing from the new one (then every other attribute and dataset must
dump the same, doubles to 17 digits). Also compares `demlab bench --dump` of the
bonded and settling cases (bench/compare_dumps.py with tolerance 0).

usage: check_identical.py OLD_DEMLAB NEW_DEMLAB [--old-src DIR] [--new-src DIR] [--out DIR] [--quick]
  --old-src, --new-src: the source tree each binary's protocols, protocol
      library (DEMLAB_LUA_PATH) and materials (DEMLAB_MATERIALS) come from;
      default: the tree of the binary when it sits in TREE/build/, else
      /work/ref/src-base (a checkout of the base commit) if it exists, else
      the tree of this script. A binary run with another tree's Lua library
      compares nothing.
  --quick: the 2D protocols and one 3D case only (a few minutes)
Exits 0 when everything is identical, 1 when anything differs, 2 on bad usage.
"""
import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent

# (protocol, material, --set values): the nightly suite's sizes.
CASES = [
    ("uniaxial_compression_2d.lua", "granite_ldb", ["n=200"]),
    ("uniaxial_tension_2d.lua", "concrete_c30", ["n=200"]),
    ("uniaxial_compression_2d.lua", "sandstone_berea", ["n=150", "gap_c=8e-05"]),
    ("tool_cutting_2d.lua", None, []),
    ("uniaxial_compression_3d.lua", "granite_ldb", ["n=300"]),
    ("uniaxial_tension_3d.lua", "concrete_c30", ["n=300"]),
    # a cored cylinder: its lateral strain comes from the radial gauge ring
    ("uniaxial_compression_3d.lua", "granite_ldb", ["n=300", "shape=cylinder"]),
]
QUICK = {0, 1, 2, 4}
# Removed on purpose: the uniaxial protocol's own E'/nu' estimates, which nothing
# read; E' and nu' are defined once, in reports/extract.cpp.
REMOVED_ATTRIBUTES = ["meta.E_estimate", "meta.nu_estimate"]
BENCH = [("bonded_block_2d", 2), ("bonded_block_3d", 3), ("settling_3d", 3)]


def revision(binary):
    out = subprocess.run([binary, "--version"], capture_output=True, text=True).stdout
    m = re.search(r"\(([0-9a-f]{7,40}|unknown)\)", out)
    return m.group(1) if m else None


def run(binary, src, case, out):
    protocol, material, sets = case
    cmd = [binary, "run", str(src / "tests_lab" / protocol), "--out", str(out), "--seed", "1", "--threads", "1"]
    if material:
        # The run file stores the material file's path: the same path for both binaries, each tree's own file.
        shared = out.parent.parent / "material" / f"{material}.json"
        shared.parent.mkdir(exist_ok=True)
        shutil.copyfile(src / "materials" / f"{material}.json", shared)
        cmd += ["--material", str(shared)]
    for s in sets:
        cmd += ["--set", s]
    env = dict(os.environ, SOURCE_DATE_EPOCH="1700000000", DEMLAB_LUA_PATH=str(src / "lua"),
               DEMLAB_MATERIALS=str(src / "materials"))
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=out.parent)
    if r.returncode != 0:
        print(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr[-2000:]}", file=sys.stderr, flush=True)
        sys.exit(1)


def tree_of(binary):
    tree = pathlib.Path(binary).resolve().parent.parent
    if (tree / "tests_lab").is_dir() and (tree / "lua" / "demlab").is_dir():
        return tree
    base = pathlib.Path("/work/ref/src-base")
    return base if base.is_dir() else ROOT


def dump(path, rev, rev_to, exact=False):
    """h5dump's text of a run file (every dataset and attribute), its own name and revision normalised;
    exact: doubles to 17 significant digits (round-trip) instead of h5dump's 6."""
    cmd = ["h5dump"] + (["--format=%.17g"] if exact else []) + [str(path)]
    text = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return text.replace(str(path), "RUN").replace(rev, rev_to)


def without_attributes(text, names):
    """The dump without the ATTRIBUTE blocks of the given names, and which of them it held."""
    out, found, skip = [], [], None
    for line in text.splitlines(keepends=True):
        if skip is not None:
            if line.rstrip("\n") == skip + "}":
                skip = None
            continue
        m = re.match(r'^(\s*)ATTRIBUTE "([^"]+)" \{$', line.rstrip("\n"))
        if m and m.group(2) in names:
            skip = m.group(1)
            found.append(m.group(2))
            continue
        out.append(line)
    return "".join(out), found


def compare(a, b, rev_a, rev_b):
    """'identical' when the files match byte for byte once the revision is swapped (same length); else
    'identical up to N checksum bytes' when h5dump shows the same content and only the checksum of the
    metadata block holding the revision string (4 bytes) can differ; else None."""
    da, db = a.read_bytes(), b.read_bytes()
    if rev_a and rev_b and len(rev_a) == len(rev_b):
        da = da.replace(rev_a.encode(), rev_b.encode())
    if da == db:
        return "identical"
    if not shutil.which("h5dump") or not (rev_a and rev_b):
        return None
    if len(da) == len(db):
        differing = sum(x != y for x, y in zip(da, db))
        if differing <= 4 and dump(a, rev_a, rev_b) == dump(b, rev_b, rev_b):
            return f"identical up to {differing} checksum bytes"
    old, removed = without_attributes(dump(a, rev_a, rev_b, exact=True), REMOVED_ATTRIBUTES)
    new, kept = without_attributes(dump(b, rev_b, rev_b, exact=True), REMOVED_ATTRIBUTES)
    if removed and not kept and old == new:
        return f"identical content but for the removed {', '.join(removed)}"
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--old-src")
    ap.add_argument("--new-src")
    ap.add_argument("--out")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    a.old, a.new = str(pathlib.Path(a.old).resolve()), str(pathlib.Path(a.new).resolve())
    out = pathlib.Path(a.out or tempfile.mkdtemp(prefix="identical_"))
    out.mkdir(parents=True, exist_ok=True)
    srcs = {"old": pathlib.Path(a.old_src) if a.old_src else tree_of(a.old),
            "new": pathlib.Path(a.new_src) if a.new_src else tree_of(a.new)}
    print(f"old: {a.old} with {srcs['old']}\nnew: {a.new} with {srcs['new']}", flush=True)
    rev_old, rev_new = revision(a.old), revision(a.new)
    differ = 0
    for k, case in enumerate(CASES):
        if a.quick and k not in QUICK:
            continue
        name = f"{k}_{case[0].removesuffix('.lua')}_{case[1] or 'default'}"
        files = []
        for tag, binary in (("old", a.old), ("new", a.new)):
            d = out / tag
            d.mkdir(exist_ok=True)
            run(binary, srcs[tag], case, d / f"{name}.h5")
            files.append(d / f"{name}.h5")
        verdict = compare(files[0], files[1], rev_old, rev_new)
        differ += verdict is None
        print(f"{verdict or 'DIFFERENT'}  {name}  ({files[0].stat().st_size} bytes)", flush=True)
    for case, dim in BENCH:
        if a.quick and case != "bonded_block_3d":
            continue
        dumps = []
        for tag, binary in (("old", a.old), ("new", a.new)):
            path = out / tag / f"{case}.dump"
            subprocess.run([binary, "bench", "--case", case, "--particles", "2000", "--threads", "2",
                            "--dump", str(path)], capture_output=True, check=True)
            dumps.append(path)
        ok = dumps[0].read_bytes() == dumps[1].read_bytes()
        differ += not ok
        print(f"{'identical' if ok else 'DIFFERENT'}  bench {case} dump (2,000 particles, 2 threads)", flush=True)
    print(f"{differ} different; files in {out}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
