"""Our frame solver (fea) timed against PyNite, anaStruct and OpenSeesPy on identical linear models.

Run: python bench/frame.py [--json] [--repeats N] [--sweep-poses N] [--peer-limit S]

Cases: (1) one finger analysis (default design, mid pose and full flexion): ours is the Euler
frame built from the design (build_finger_frame) and solved, every call; (2) a cantilever refined
to ~1e2..1e5 DOF, tip deflection against P L^3 / 3 E I; (3) a quarter-circle cantilever of 10^5
DOF against Castigliano; (4) a pose sweep of the finger (ours: pipeline.finger_fea.sweep at 1000
poses; peers: 20 poses timed and extrapolated).  Peers are bench-only and optional: a missing one
shows "not installed".  Single-threaded BLAS.
"""
from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"   # before numpy is imported: every solver gets one core

import argparse  # noqa: E402
import importlib.metadata  # noqa: E402
import importlib.util  # noqa: E402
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


def _load_peers():
    spec = importlib.util.spec_from_file_location("frame_peers", _HERE / "frame_peers.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["frame_peers"] = module
    spec.loader.exec_module(module)
    return module


peers = _load_peers()

import numpy as np  # noqa: E402

from linkfinger.cad import kinematics  # noqa: E402
from linkfinger.fea import Frame  # noqa: E402
from linkfinger.fea import solve as fea_solve  # noqa: E402
from linkfinger.pipeline.config.loader import load_config  # noqa: E402
from linkfinger.pipeline.finger import load_case as finger_fea  # noqa: E402
from linkfinger.pipeline.finger.frame import build_finger_frame  # noqa: E402
from linkfinger.pipeline.finger.sections import finger_sections  # noqa: E402

TIP = "K"
OURS = "ours (fea, Euler)"
ANALYSE_POSE = "ours analyse_pose (Timoshenko + stresses)"
PEER_NAMES = list(peers.PEERS)
DISTRIBUTIONS = {"PyNite": "PyNiteFEA", "anaStruct": "anastruct", "OpenSeesPy": "openseespy"}
# least growth of run time with model size assumed when deciding to skip a size: anaStruct
# solves densely (np.linalg.solve) and checks stability with the eigenvalues of the full matrix
MIN_EXPONENT = {"anaStruct": 3.0}
CANTILEVER = SimpleNamespace(L=100.0, P=10.0, b=10.0, E=3500.0)  # mm, N, mm (square), MPa
DOF_TARGETS = (100, 1_000, 10_000, 100_000)
PEER_SWEEP_POSES = 20


def median_time(fn, repeats: int):
    """(median seconds, last value) of ``repeats`` calls after one untimed warm-up call."""
    value = fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def relative(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def row(case, solver, seconds=None, reference=None, tip=None, tip_ours=None, exact=None, note=""):
    out = {"case": case, "solver": solver, "time_s": seconds, "ratio_to_ours": None,
           "tip_mm": None if tip is None else [float(t) for t in tip], "tip_rel_diff_vs_ours": None,
           "tip_rel_error_vs_closed_form": None, "note": note}
    if seconds is not None and reference:
        out["ratio_to_ours"] = seconds / reference
    if tip is not None and tip_ours is not None:
        out["tip_rel_diff_vs_ours"] = relative(tip, tip_ours)
    if tip is not None and exact is not None:
        out["tip_rel_error_vs_closed_form"] = relative(tip, exact)
    return out


def peer_note(name, tip) -> str:
    if tip is not None and np.linalg.norm(tip) > 1e6:
        return "silent mechanism (|u| > 1e6 mm)" + (
            ": its hinge releases every element at the pin (pitfalls)" if name == "anaStruct" else "")
    return ""


def run_peer(name, status, fn):
    """(seconds, tip, error note) of a peer; a missing or failing peer gives a note instead."""
    if status[name] is not None:
        return None, None, status[name]
    try:
        seconds, tip = fn()
    except Exception as exc:   # the table reports a peer's failure instead of aborting
        return None, None, f"error: {type(exc).__name__}: {str(exc).splitlines()[0][:70]}"
    return seconds, tip, peer_note(name, tip)


# ---------------------------------------------------------------------------------------------
# (1) one finger analysis
# ---------------------------------------------------------------------------------------------
def finger_case(config, sections, status, repeats):
    rows = []
    path = kinematics.coupled_path(config.design.linkage, 3)
    part_material, string_material = finger_fea.materials(config)
    for label, (cd, dg) in (("mid pose", path[1]), ("full flexion", path[2])):
        timo_time, full = median_time(lambda: finger_fea.analyse_pose(config, sections, cd, dg), repeats)
        case = f"finger {label} (PIP {full.pip_deg:.0f}, DIP {full.dip_deg:.0f} deg)"
        pose = kinematics.pose(config.design.linkage, cd, dg)

        def euler_frame():
            """The model from the design, as the pipeline builds it, with Euler beams (the peers')."""
            return build_finger_frame(pose, sections, config.loads, part_material, string_material, "euler",
                                      linkage=config.design.linkage).frame

        ours_time, result = median_time(lambda: fea_solve(euler_frame()), repeats)
        frame = euler_frame()
        tip = np.array([result.displacement(TIP).ux, result.displacement(TIP).uy])
        model = peers.linear_model(frame, result.slack_strings)
        check = relative(peers.solve_ours_linear(model, [TIP])[TIP], tip)
        note = (f"build_finger_frame (Euler) + solve, every call; linear-model translation check {check:.1e}; "
                f"slack strings: {', '.join(result.slack_strings) or 'none'}")
        rows.append(row(case, OURS, ours_time, ours_time, tip, tip, note=note))
        lean_time, _ = median_time(lambda: fea_solve(euler_frame(), estimate_condition=False), repeats)
        rows.append(row(case, "ours, estimate_condition=False", lean_time, ours_time,
                        note="the same without the 1-norm condition estimate"))
        rows.append(row(case, ANALYSE_POSE, timo_time, ours_time,
                        full.tip_displacement, tip, note="the pipeline call: build, solve, von Mises at every station"))
        for name in PEER_NAMES:
            solve = peers.PEERS[name][1]
            seconds, peer_tip, note = run_peer(
                name, status, lambda: median_time(lambda: solve(model, [TIP])[TIP], repeats))
            rows.append(row(case, name, seconds, ours_time, peer_tip, tip, note=note))
    return rows


# ---------------------------------------------------------------------------------------------
# (2) refined cantilever
# ---------------------------------------------------------------------------------------------
def cantilever(elements: int) -> Frame:
    c = CANTILEVER
    section = SimpleNamespace(A=c.b * c.b, I=c.b**4 / 12.0)
    frame = Frame(theory="euler")
    frame.add_node("root", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("tip", c.L, 0.0)
    frame.add_beam_chain("beam", "root", "tip", elements, section, SimpleNamespace(E=c.E, G=c.E / 2.6))
    frame.add_nodal_load("tip", fy=-c.P)
    return frame


def refinement_case(status, repeats, peer_limit, max_dof, history):
    c = CANTILEVER
    exact = (0.0, -c.P * c.L**3 / (3.0 * c.E * c.b**4 / 12.0))
    rows = []

    def ours(elements, **options):
        result = fea_solve(cantilever(elements), **options)
        return np.array([result.displacement("tip").ux, result.displacement("tip").uy])

    for target in (d for d in DOF_TARGETS if d <= max_dof):
        elements = math.ceil(target / 3)
        dof = 3 * elements
        case = f"cantilever {elements} el, {dof} DOF"
        ours_time, tip = median_time(lambda: ours(elements), repeats)
        rows.append(row(case, OURS, ours_time, ours_time, tip, tip, exact,
                        note="build + solve (the chain condensed to one exact element)"))
        try:
            raw_time, raw_tip = median_time(lambda: ours(elements, condense_chains=False), max(1, repeats // 2))
            rows.append(row(case, "ours, condense_chains=False", raw_time, ours_time, raw_tip, tip, exact,
                            note="every element in the system, iterated on the element equations"))
        except Exception as exc:   # reported: the cantilever is clamped, so any mechanism is false
            rows.append(row(case, "ours, condense_chains=False",
                            note=f"raised {type(exc).__name__} (false: the beam is clamped): {str(exc)[:60]}"))
        model = peers.linear_model(cantilever(elements))
        for name in PEER_NAMES:
            predicted = _predict(history[name], dof, MIN_EXPONENT.get(name, 1.0))
            if status[name] is None and predicted > peer_limit:
                rows.append(row(case, name, note=f"skipped: predicted {predicted:.0f} s > {peer_limit:g} s"))
                continue
            solve = peers.PEERS[name][1]
            peer_repeats = repeats if predicted < 1.0 else 1
            fn = (lambda: median_time(lambda: solve(model, ["tip"])["tip"], peer_repeats)) if predicted < 5.0 else (
                lambda: _once(lambda: solve(model, ["tip"])["tip"]))
            seconds, peer_tip, note = run_peer(name, status, fn)
            if seconds is not None:
                history[name].append((dof, seconds))
            rows.append(row(case, name, seconds, ours_time, peer_tip, tip, exact, note=note))
    return rows


def quarter_circle(elements: int) -> Frame:
    """The cantilever's section bent into a quarter circle of radius L: clamped at (L, 0), tip at
    (0, L), P downwards at the tip; Euler beams (what the peers implement)."""
    c = CANTILEVER
    section = SimpleNamespace(A=c.b * c.b, I=c.b**4 / 12.0)
    frame = Frame(theory="euler")
    angle = np.linspace(0.0, math.pi / 2, elements + 1)
    names = ["root"] + [f"arc#{i}" for i in range(1, elements)] + ["tip"]
    frame.add_nodes(names, c.L * np.cos(angle), c.L * np.sin(angle))
    frame.fix("root")
    frame.add_beams([f"arc.{i}" for i in range(elements)], names[:-1], names[1:], section,
                    SimpleNamespace(E=c.E, G=c.E / 2.6))
    frame.add_nodal_load("tip", fy=-c.P)
    return frame


def arc_case(status, repeats, peer_limit, max_dof, history):
    """A curved member of 10^5 DOF: nothing straight to condense in the old sense; Castigliano
    with bending and axial energy gives the tip (the polygon of chords is ~5e-10 off the arc)."""
    c = CANTILEVER
    elements = math.ceil(min(max_dof, DOF_TARGETS[-1]) / 3)
    EI, EA = c.E * c.b**4 / 12.0, c.E * c.b * c.b
    exact = (c.P * c.L / 2 * (-c.L**2 / EI + 1 / EA), -c.P * c.L * math.pi / 4 * (c.L**2 / EI + 1 / EA))
    case = f"quarter circle {elements} el, {3 * elements} DOF"

    def ours(**options):
        result = fea_solve(quarter_circle(elements), **options)
        return np.array([result.displacement("tip").ux, result.displacement("tip").uy])

    ours_time, tip = median_time(ours, repeats)
    rows = [row(case, OURS, ours_time, ours_time, tip, tip, exact,
                note="build + solve (the curved chain condensed in flexibility form)")]
    raw_time, raw_tip = median_time(lambda: ours(condense_chains=False), max(1, repeats // 2))
    rows.append(row(case, "ours, condense_chains=False", raw_time, ours_time, raw_tip, tip, exact,
                    note="every element in the system, iterated on the element equations"))
    model = peers.linear_model(quarter_circle(elements))
    for name in PEER_NAMES:
        predicted = _predict(history[name], 3 * elements, MIN_EXPONENT.get(name, 1.0))
        if status[name] is None and predicted > peer_limit:
            rows.append(row(case, name, note=f"skipped: predicted {predicted:.0f} s > {peer_limit:g} s "
                                             "(from its cantilever times)"))
            continue
        solve = peers.PEERS[name][1]
        seconds, peer_tip, note = run_peer(name, status, lambda: _once(lambda: solve(model, ["tip"])["tip"]))
        rows.append(row(case, name, seconds, ours_time, peer_tip, tip, exact, note=note))
    return rows


def _once(fn):
    start = time.perf_counter()
    value = fn()
    return time.perf_counter() - start, value


def _predict(history, dof, min_exponent) -> float:
    """Run time at ``dof`` extrapolated from the last measured sizes (0 when nothing is known)."""
    if not history:
        return 0.0
    (d1, t1) = history[-1]
    exponent = min_exponent
    if len(history) >= 2:
        d0, t0 = history[-2]
        exponent = max(min_exponent, math.log(t1 / t0) / math.log(d1 / d0))
    return t1 * (dof / d1) ** exponent


# ---------------------------------------------------------------------------------------------
# (3) pose sweep
# ---------------------------------------------------------------------------------------------
def sweep_case(config, sections, status, poses):
    rows = []
    case = f"sweep {poses} poses"
    start = time.perf_counter()
    finger_fea.sweep(config, sections, poses)
    ours_time = time.perf_counter() - start
    rows.append(row(case, f"ours finger_fea.sweep ({config.fea.theory} + stresses)", ours_time, ours_time,
                    note="1 run, measured in full"))

    linkage = config.design.linkage
    path = kinematics.coupled_path(linkage, poses)
    chosen = [path[i] for i in np.linspace(0, poses - 1, min(PEER_SWEEP_POSES, poses)).round().astype(int)]
    part_material, string_material = finger_fea.materials(config)
    scale = poses / len(chosen)

    def frame_at(cd, dg):
        pose = kinematics.pose(linkage, cd, dg)
        return build_finger_frame(pose, sections, config.loads, part_material, string_material, "euler",
                                  linkage=linkage).frame

    reference, slack = [], []
    for cd, dg in chosen:   # which strings are taut, and our tips: untimed preparation
        result = fea_solve(frame_at(cd, dg))
        reference.append((result.displacement(TIP).ux, result.displacement(TIP).uy))
        slack.append(result.slack_strings)

    def loop(solve_one):
        start = time.perf_counter()
        tips = [solve_one(frame_at(cd, dg), s) for (cd, dg), s in zip(chosen, slack)]
        return (time.perf_counter() - start) * scale, tips

    def ours_one(frame, _):
        d = fea_solve(frame).displacement(TIP)
        return d.ux, d.uy

    frame_time, _ = loop(ours_one)
    rows.append(row(case, f"{OURS} frame-only loop", frame_time, ours_time,
                    note=f"{len(chosen)} poses x {scale:g} (extrapolated): pose + build + solve, no stresses"))
    for name in PEER_NAMES:
        solve = peers.PEERS[name][1]

        def timed():
            solve(peers.linear_model(frame_at(*chosen[0]), slack[0]), [TIP])   # warm-up (imports)
            return loop(lambda frame, s: solve(peers.linear_model(frame, s), [TIP])[TIP])

        seconds, tips, note = run_peer(name, status, timed)
        worst = None
        if tips is not None:
            worst = max(relative(t, r) for t, r in zip(tips, reference))
            huge = next((t for t in tips if np.linalg.norm(t) > 1e6), None)
            note = peer_note(name, huge) or note
        if seconds is not None:
            extra = f"; {note}" if note else ""
            note = f"{len(chosen)} poses x {scale:g} (extrapolated): pose + build + solve{extra}"
        out = row(case, name, seconds, ours_time, note=note)
        out["tip_rel_diff_vs_ours"] = worst   # worst of the sampled poses
        rows.append(out)
    return rows


# ---------------------------------------------------------------------------------------------
# targets, table, main
# ---------------------------------------------------------------------------------------------
def targets(rows):
    def pick(case_start, solver):
        return [r for r in rows if r["case"].startswith(case_start) and r["solver"] == solver]

    out = []
    finger_ours = pick("finger", OURS)

    def versus(name, factor, text):
        peer_rows = pick("finger", name)
        if not peer_rows or any(r["time_s"] is None for r in peer_rows):
            out.append({"target": text, "verdict": "n/a", "measured": peer_rows[0]["note"] if peer_rows else "no run"})
            return
        ratios = [p["time_s"] / o["time_s"] for p, o in zip(peer_rows, finger_ours)]
        full = [p["time_s"] / o["time_s"] for p, o in zip(peer_rows, pick("finger", ANALYSE_POSE))]
        worst = min(ratios)
        out.append({"target": text, "verdict": "PASS" if worst >= factor else "MISS",
                    "measured": f"peer time / ours = {worst:.2f} (worst of {len(ratios)} poses: "
                                + ", ".join(f"{r:.2f}" for r in ratios) + "; against analyse_pose with stresses: "
                                + ", ".join(f"{r:.2f}" for r in full) + ")"})

    versus("OpenSeesPy", 1.0, "one finger analysis no slower than OpenSeesPy")
    versus("anaStruct", 30.0, "one finger analysis >= 30x faster than anaStruct")
    versus("PyNite", 100.0, "one finger analysis >= 100x faster than PyNite")
    sweep = [r for r in rows if r["case"].startswith("sweep") and r["solver"].startswith("ours finger_fea")]
    if sweep:
        poses = sweep[0]["case"].split()[1]
        t = sweep[0]["time_s"]
        verdict = ("PASS" if t < 1.0 else "MISS") if poses == "1000" else "n/a"
        out.append({"target": "1000-pose sweep < 1 s", "verdict": verdict,
                    "measured": f"finger_fea.sweep of {poses} poses: {t:.2f} s"})
    for solver in (OURS, "ours, condense_chains=False"):
        for r in [r for r in rows if r["case"].startswith(("cantilever", "quarter circle")) and r["solver"] == solver
                  and int(r["case"].split(", ")[1].split()[0]) >= DOF_TARGETS[-1]]:
            error = r["tip_rel_error_vs_closed_form"]
            measured = (f"{r['case']}, {solver}: tip error {error:.1e} ({r['time_s']:.2f} s)" if error is not None
                        else f"{r['case']}, {solver}: {r['note']}")
            out.append({"target": "10^5 DOF exact however meshed (tip vs closed form within 1e-8)",
                        "verdict": "PASS" if error is not None and error < 1e-8 else "MISS", "measured": measured})
    big = [r for r in rows if r["case"].startswith("cantilever") and r["solver"] == OURS][-1:]
    for r in big:
        error = r["tip_rel_error_vs_closed_form"]
        ok = r["time_s"] < 1.0 and error < 1e-9
        ran = int(r["case"].split(", ")[1].split()[0]) >= DOF_TARGETS[-1]
        out.append({"target": "10^5 DOF in < 1 s with the right answer (tip vs P L^3/3EI within 1e-9)",
                    "verdict": ("PASS" if ok else "MISS") if ran else "n/a",
                    "measured": f"{r['case']}: {r['time_s']:.3f} s, tip error {error:.1e}"})
    return out


def _fmt(value, spec):
    return "-" if value is None else format(value, spec)


def print_table(report):
    env = report["environment"]
    print(f"frame bench: python {env['python']}, numpy {env['numpy']}, threads {env['threads']}, "
          f"load average at start {env['load_average']:.1f} (2 shared cores); "
          + ", ".join(f"{k} {v}" for k, v in env["peers"].items()))
    header = f"{'case':<40} {'solver':<44} {'time':>10} {'x ours':>8} {'tip vs ours':>11} {'vs exact':>9}  note"
    print(header)
    print("-" * len(header))
    last = None
    for r in report["rows"]:
        case = r["case"] if r["case"] != last else ""
        last = r["case"]
        t = r["time_s"]
        time_text = "-" if t is None else (f"{t * 1e3:.2f} ms" if t < 1 else f"{t:.2f} s")
        print(f"{case:<40} {r['solver']:<44} {time_text:>10} {_fmt(r['ratio_to_ours'], '.2f'):>8} "
              f"{_fmt(r['tip_rel_diff_vs_ours'], '.1e'):>11} "
              f"{_fmt(r['tip_rel_error_vs_closed_form'], '.1e'):>9}  {r['note']}")
    print("\n'x ours' = solver time / our time (above 1: ours is faster); tip = |u_tip - u_ref| / |u_ref|.")
    print("targets:")
    for t in report["targets"]:
        print(f"  [{t['verdict']:>4}] {t['target']}: {t['measured']}")
    print(f"total bench time {report['total_s']:.1f} s")


def environment(status):
    versions = {}
    for name, reason in status.items():
        if reason is None:
            try:
                versions[name] = importlib.metadata.version(DISTRIBUTIONS[name])
            except importlib.metadata.PackageNotFoundError:
                versions[name] = "?"
        else:
            versions[name] = reason
    return {"python": sys.version.split()[0], "numpy": np.__version__,
            "threads": os.environ["OPENBLAS_NUM_THREADS"], "load_average": os.getloadavg()[0], "peers": versions}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the results as JSON instead of a table")
    parser.add_argument("--repeats", type=int, default=7, help="timed repeats per measurement (median), >= 1")
    parser.add_argument("--sweep-poses", type=int, default=1000, help="poses of our sweep, >= 2")
    parser.add_argument("--max-dof", type=int, default=DOF_TARGETS[-1], help="largest cantilever size (DOF)")
    parser.add_argument("--peer-limit", type=float, default=60.0, help="skip a peer size predicted slower (s)")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f"--repeats = {args.repeats} must be >= 1")
    if args.sweep_poses < 2:
        parser.error(f"--sweep-poses = {args.sweep_poses} must be >= 2")
    start = time.perf_counter()
    status = peers.availability()
    env = environment(status)
    config = load_config()
    fea = config.fea
    arm = getattr(fea, "elements_per_arm", None)
    sections = (finger_sections(config.design, fea.elements_per_bone, arm) if arm is not None
                else finger_sections(config.design, fea.elements_per_bone))
    rows = finger_case(config, sections, status, args.repeats)
    history = {name: [] for name in PEER_NAMES}     # peer -> [(dof, seconds)] on the cantilevers
    rows += refinement_case(status, args.repeats, args.peer_limit, args.max_dof, history)
    rows += arc_case(status, args.repeats, args.peer_limit, args.max_dof, history)
    rows += sweep_case(config, sections, status, args.sweep_poses)
    report = {"environment": env, "rows": rows, "targets": targets(rows),
              "total_s": time.perf_counter() - start}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print_table(report)
    return report


if __name__ == "__main__":
    main()
