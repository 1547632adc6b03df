#!/usr/bin/python3
"""Reads a demlab run file with h5py (Debian: python3-h5py) and prints its
stress-strain curve with units; writes it as curve.csv for a plot.

usage: read_run.py RUN.h5 [OUT.csv]
"""
import sys

import h5py

path = sys.argv[1]
out = sys.argv[2] if len(sys.argv) > 2 else "curve.csv"
with h5py.File(path, "r") as f:
    attrs, units = f.attrs, f["units"].attrs if "units" in f else {}

    def text(name):
        v = attrs.get(name, "")
        return v.decode() if isinstance(v, bytes) else str(v)

    def series(name):
        d = f["series"][name]
        u = d.attrs.get("units", "")
        return d[()], u.decode() if isinstance(u, bytes) else str(u)

    if text("status") != "complete":
        sys.exit(f"{path}: status {text('status')!r}: {text('error')}")
    print(f"{path}: {text('test')} test, {int(attrs['dim'])}D, material {text('material')}, law {text('law')}")
    for key in ("param.knc", "meta.mean_radius", "meta.dt"):
        if key in attrs:
            u = units.get(key, "")
            print(f"  {key} = {attrs[key]:.6g} {u.decode() if isinstance(u, bytes) else u}")
    order = [n for n in text("series_order").split("\n") if n]
    print(f"  {len(order)} series of {len(f['series'][order[0]])} rows: {', '.join(order)}")
    strain, strain_unit = series("strain_axial")
    stress, stress_unit = series("stress_axial")

peak = max(range(len(stress)), key=lambda i: abs(stress[i]))
print(f"  peak |stress_axial| = {abs(stress[peak]):.4g} {stress_unit} at strain_axial = {strain[peak]:.4g} ({strain_unit})")
with open(out, "w") as csv:
    csv.write(f"strain_axial [{strain_unit}],stress_axial [{stress_unit}]\n")
    for e, s in zip(strain, stress):
        csv.write(f"{e!r},{s!r}\n")
print(f"  {len(strain)} rows written to {out}")
