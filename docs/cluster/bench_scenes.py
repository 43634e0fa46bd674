#!/usr/bin/env python3
"""Scenes for the MPI benchmarks of BENCHMARKS.md ("External mode on MPI").

bench_scenes.py OUTDIR writes
  dry-bed.json      15,625 spheres of 1 mm (25^3 lattice, 1.1 mm apart) dropped in a box, no fluid
  wet-bed-N.json    N^3 spheres in the same lattice, in water, cells of 2 mm (N = 10, 17, 25)
"""
import json
import sys


def lattice(n, d=0.001, gap=0.0001):
    s = d + gap
    out = []
    for k in range(n):
        for j in range(n):
            for i in range(n):
                out.append({"id": len(out) + 1,
                            "position": [s * (i + 0.5) + 0.0005, s * (j + 0.5) + 0.0005,
                                         s * (k + 0.5) + 0.0005],
                            "diameter": d, "material": "sand"})
    return out, n * s + 0.001


def scene(name, n, wet):
    particles, side = lattice(n)
    mat = {"density": 2650, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
           "restitution": 0.5, "friction": 0.5}
    height = 1.5 * side
    s = {
        "name": name,
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [side, side, height]},
        "time": {"dt": 1e-5, "end": 0.01, "output_interval": 0.0025},
        "materials": {"sand": mat},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": particles,
        "trace": [1],
        "output": {"vtk": False},
    }
    if wet:
        c = [max(1, round(side / 0.002)), max(1, round(side / 0.002)), max(1, round(height / 0.002))]
        s["fluid"] = {"cells": c, "phases": {"water": {"density": 998.2, "viscosity": 0.0009982}},
                      "boundaries": {"zmax": "open"}}
        s["coupling"] = {"interval": 50, "void_fraction": "divided", "drag": "di_felice",
                         "buoyancy": True}
    return s


out = sys.argv[1]
with open(f"{out}/dry-bed.json", "w") as f:
    json.dump(scene("dry-bed", 25, False), f)
for n in (10, 17, 25):
    with open(f"{out}/wet-bed-{n}.json", "w") as f:
        json.dump(scene(f"wet-bed-{n}", n, True), f)
