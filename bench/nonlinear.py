"""Our geometrically nonlinear frame solve (fea.nonlinear.solve_nonlinear) timed against our linear
solve (fea.solve) on the same frames, in the same run.

Run: python bench/nonlinear.py [--json] [--repeats N]

Cases: a cantilever (L = 100 mm, 10 mm square PLA, Euler) of 10, 100 and 1000 elements under a
tip load P L^2 / EI = 2 (tip rotation 0.78 rad; the tip against the elastica of Bisshopp and
Drucker), and the finger frame of the default design at the pose CD = DG = 40 mm (Euler, the
model built from the design as the pipeline builds it: ~100 beams, 2 strings, 2 springs).
The elastica is inextensible: with this section the axial strain P/EA = 1.7e-3 is what is left of
'nl vs elastica' on the fine meshes.  Target: the finger solves nonlinearly in < 50 ms.
Single-threaded BLAS.
"""
from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"   # before numpy is imported

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from types import SimpleNamespace  # noqa: E402

# run as a script, this folder is first on sys.path and bench/cad.py would shadow the cad package
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

import numpy as np  # noqa: E402
from scipy.optimize import brentq  # noqa: E402
from scipy.special import ellipe, ellipeinc, ellipk, ellipkinc  # noqa: E402

from linkfinger.cad import kinematics  # noqa: E402
from linkfinger.fea import Frame  # noqa: E402
from linkfinger.fea import solve as linear_solve  # noqa: E402
from linkfinger.fea.nonlinear import rotation_measure, solve_nonlinear  # noqa: E402
from linkfinger.pipeline.config.loader import load_config  # noqa: E402
from linkfinger.pipeline.finger.frame import build_finger_frame  # noqa: E402
from linkfinger.pipeline.finger.load_case import materials  # noqa: E402
from linkfinger.pipeline.finger.sweep import model_sections  # noqa: E402

CANTILEVER = SimpleNamespace(L=100.0, b=10.0, E=3500.0, load=2.0)   # mm, mm, MPa, P L^2 / EI
ELEMENTS = (10, 100, 1000)
FINGER_POSE = (40.0, 40.0)
TARGET_S = 0.050


def median_time(fn, repeats):
    value = fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def elastica_tip(load):
    """(ux, uy) / L of the cantilever's tip under the dead transverse tip load P L^2 / EI = load."""
    alpha = math.sqrt(load)

    def parts(theta):
        m = (1.0 + math.sin(theta)) / 2.0
        return m, math.asin(1.0 / math.sqrt(2.0 * m))

    theta = brentq(lambda t: ellipk(parts(t)[0]) - ellipkinc(parts(t)[1], parts(t)[0]) - alpha, 1e-12,
                   math.pi / 2 - 1e-12, xtol=1e-15)
    m, psi0 = parts(theta)
    return math.sqrt(2.0 * math.sin(theta) / load) - 1.0, 1.0 - 2.0 * (ellipe(m) - ellipeinc(psi0, m)) / alpha


def cantilever(n):
    c = CANTILEVER
    section = SimpleNamespace(A=c.b * c.b, I=c.b**4 / 12.0)
    frame = Frame(theory="euler")
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", c.L, 0.0)
    frame.add_beam_chain("c", "A", "B", n, section, SimpleNamespace(E=c.E, nu=0.35))
    frame.add_nodal_load("B", fy=c.load * c.E * section.I / c.L**2)
    return frame


def finger_frame():
    config = load_config()
    part, string = materials(config)
    pose = kinematics.pose(config.design.linkage, *FINGER_POSE)
    return build_finger_frame(pose, model_sections(config), config.loads, part, string, "euler",
                              linkage=config.design.linkage).frame


def measure(case, frame, tip, repeats, exact=None):
    t_lin, linear = median_time(lambda: linear_solve(frame), repeats)
    t_nl, nonlinear = median_time(lambda: solve_nonlinear(frame), repeats)
    u_lin, u_nl = np.array(linear.displacement(tip)[:2]), np.array(nonlinear.displacement(tip)[:2])
    beams = sum(m.kind == "beam" for m in frame.members.values())
    return {"case": case, "beams": beams, "other_members": len(frame.members) - beams, "dof": 3 * len(frame.nodes),
            "linear_s": t_lin, "nonlinear_s": t_nl, "ratio": t_nl / t_lin,
            "newton_iterations": nonlinear.iterations, "load_steps": len(nonlinear.load_factors),
            "tip_nonlinear_mm": u_nl.tolist(), "tip_linear_mm": u_lin.tolist(),
            "linear_vs_nonlinear": float(np.linalg.norm(u_lin - u_nl) / np.linalg.norm(u_nl)),
            "nonlinear_vs_elastica": None if exact is None else float(np.linalg.norm(u_nl - exact)
                                                                       / np.linalg.norm(exact)),
            "rotation_linear_rad": rotation_measure(frame, linear), "rotation_nonlinear_rad": nonlinear.max_rotation}


def print_table(report):
    print(f"nonlinear bench: python {sys.version.split()[0]}, numpy {np.__version__}, 1 BLAS thread, "
          f"load average at start {report['load_average']:.1f} (2 shared cores)")
    header = (f"{'case':<28} {'beams':>5} {'DOF':>6} {'linear':>10} {'nonlinear':>10} {'x linear':>8} {'Newton':>6} "
              f"{'lin vs nl tip':>13} {'nl vs elastica':>14} {'rot lin/nl (rad)':>17}")
    print(header)
    print("-" * len(header))
    for r in report["rows"]:
        vs = "-" if r["nonlinear_vs_elastica"] is None else f"{r['nonlinear_vs_elastica']:.1e}"
        print(f"{r['case']:<28} {r['beams']:>5} {r['dof']:>6} {r['linear_s'] * 1e3:>7.2f} ms "
              f"{r['nonlinear_s'] * 1e3:>7.2f} ms {r['ratio']:>8.1f} {r['newton_iterations']:>6} "
              f"{r['linear_vs_nonlinear']:>13.1e} {vs:>14} "
              f"{r['rotation_linear_rad']:>8.3f}/{r['rotation_nonlinear_rad']:.3f}")
    print("\n'x linear' = nonlinear time / linear time (same frame, same run); Newton = iterations over all "
          "load steps;\ntip = |u_a - u_b| / |u_b|; rot = largest member chord rotation (linear) / largest nodal "
          "rotation (nonlinear).")
    verdict = "PASS" if report["finger_s"] < TARGET_S else "FAIL"
    print(f"target: finger frame nonlinear solve < {TARGET_S * 1e3:.0f} ms: [{verdict}] "
          f"{report['finger_s'] * 1e3:.1f} ms")


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the results as JSON instead of a table")
    parser.add_argument("--repeats", type=int, default=7, help="timed repeats per measurement (median), >= 1")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f"--repeats = {args.repeats} must be >= 1")
    load_average = os.getloadavg()[0]
    ux, uy = elastica_tip(CANTILEVER.load)
    exact = np.array([ux, uy]) * CANTILEVER.L
    rows = [measure(f"cantilever, {n} elements", cantilever(n), "B", args.repeats, exact) for n in ELEMENTS]
    rows.append(measure(f"finger at CD = DG = {FINGER_POSE[0]:g}", finger_frame(), "K", args.repeats))
    report = {"rows": rows, "finger_s": rows[-1]["nonlinear_s"], "load_average": load_average}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print_table(report)
    return report


if __name__ == "__main__":
    main()
