"""St Venant torsion (fea.torsion) and the out-of-plane solve (fea.out_of_plane): time and accuracy.

Run: python bench/torsion.py [--finger]

Table 1: saint_venant on the test shapes at elements_across = 2 .. 8 (the default is marked), with
the error against the closed form (J and peak shear) and the time of a first (uncached) call.
Table 2 (--finger): J of every distinct section of the default finger's frame model (the sections
cut from the CAD), the time for all of them and the change against elements_across = 8.
Table 3: an out-of-plane cantilever in 10 .. 10^4 elements, tip deflection against P L^3 / 3 E Iy.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

_HERE = Path(__file__).resolve().parent   # bench/cad.py would shadow the cad package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from linkfinger.fea import torsion  # noqa: E402
from linkfinger.fea.model import Frame  # noqa: E402
from linkfinger.fea.out_of_plane import OutOfPlaneLoads, solve_out_of_plane  # noqa: E402

ODD = np.arange(1, 400, 2)


def rectangle(a, b):
    J = a * b**3 / 3 * (1 - 192 * b / (math.pi**5 * a) * np.sum(np.tanh(ODD * math.pi * a / (2 * b)) / ODD**5))
    sech = 2 * np.exp(-ODD * math.pi * a / (2 * b)) / (1 + np.exp(-ODD * math.pi * a / b))
    return [(0, 0), (a, 0), (a, b), (0, b)], (), J, b * (1 - 8 / math.pi**2 * np.sum(sech / ODD**2)) / J


def ellipse(a, b, n=720):
    t = 2 * np.pi * np.arange(n) / n
    return np.column_stack([a * np.cos(t), b * np.sin(t)]), (), math.pi * a**3 * b**3 / (a**2 + b**2), \
        2 / (math.pi * a * b**2)


def box(B, H, t):
    Am = (B - t) * (H - t)
    return ([(0, 0), (B, 0), (B, H), (0, H)], [[(t, t), (B - t, t), (B - t, H - t), (t, H - t)]],
            4 * Am**2 / (2 * (B - t + H - t) / t), math.nan)


SHAPES = {"square 4x4": rectangle(4.0, 4.0), "rectangle 8x4": rectangle(8.0, 4.0),
          "rectangle 40x4": rectangle(40.0, 4.0), "ellipse 6x3 (720-gon)": ellipse(6.0, 3.0),
          "box 20x10 t0.5 vs Bredt": box(20.0, 10.0, 0.5)}


def shape_table():
    print(f"{'shape':26s} {'across':>6s} {'elements':>8s} {'J err':>10s} {'tau err':>10s} {'ms':>7s}")
    for name, (outer, holes, J, spt) in SHAPES.items():
        for across in (2, 3, 4, 5, 6, 8):
            torsion.clear_cache()
            start = time.perf_counter()
            r = torsion.saint_venant(outer, holes, elements_across=across)
            ms = 1e3 * (time.perf_counter() - start)
            mark = "*" if across == torsion.DEFAULT_ELEMENTS_ACROSS else " "
            print(f"{name:26s} {across:5d}{mark} {r.elements:8d} {r.J / J - 1:+10.2e} "
                  f"{r.shear_per_torque / spt - 1:+10.2e} {ms:7.1f}")


def finger_table():
    from linkfinger.pipeline.config.loader import load_config
    from linkfinger.pipeline.finger.sections import finger_sections

    config = load_config()
    meshes = finger_sections(config.design, config.fea.elements_per_bone)
    sections = {id(s): s for m in meshes.members() for s in m.sections}
    torsion.clear_cache()
    start = time.perf_counter()
    default = [torsion.section_torsion(s) for s in sections.values()]
    seconds = time.perf_counter() - start
    fine = [torsion.section_torsion(s, elements_across=8) for s in sections.values()]
    change = max(abs(d.J / f.J - 1) for d, f in zip(default, fine))
    tau = max(abs(d.shear_per_torque / f.shear_per_torque - 1) for d, f in zip(default, fine))
    print(f"\nfinger: {len(sections)} distinct sections, J of all at the default in {seconds:.2f} s "
          f"({1e3 * seconds / max(len(sections), 1):.1f} ms each); largest change against elements_across = 8: "
          f"J {change:.2e}, peak shear {tau:.2e} (re-entrant corners make the latter mesh-dependent)")


def cantilever_table():
    E, L, P = 3500.0, 50.0, 1.0
    sec, mat = SimpleNamespace(A=80.0, I=640.0, Iy=420.0, J=900.0), SimpleNamespace(E=E, G=1300.0)
    print(f"\n{'elements':>8s} {'tip err':>10s} {'ms':>8s}")
    for n in (10, 100, 1000, 10000):
        frame = Frame(theory="euler")
        frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
        frame.add_node("B", L, 0.0)
        frame.add_beam_chain("AB", "A", "B", n, sec, mat)
        loads = OutOfPlaneLoads()
        loads.fix("A")
        loads.add_load("B", fz=P)
        start = time.perf_counter()
        tip = solve_out_of_plane(frame, loads).displacement("B").uz
        ms = 1e3 * (time.perf_counter() - start)
        print(f"{n:8d} {tip / (P * L**3 / (3 * E * sec.Iy)) - 1:+10.2e} {ms:8.1f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--finger", action="store_true", help="also the default finger's sections")
    args = parser.parse_args()
    shape_table()
    if args.finger:
        finger_table()
    cantilever_table()
