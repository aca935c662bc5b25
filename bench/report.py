"""Time `linkfinger report` on the default design, cold and warm, with its peak memory; then where the
time goes, section by section.

Run: python bench/report.py [runs] [--against PYTHON]  (default 2 runs). Targets: cold < 10 s and
< 1 GB peak. ``--against`` names the interpreter of another installation (e.g. a previous version in
its own virtual environment): each run is then made with both, alternating, and the ratios of the
medians are printed (on these noisy machines, the comparison to trust).

1. `linkfinger report --out <tmp>` in a new process each run (interpreter start, imports and every
   computation included: what a user waits for):
   - cold: an empty cache folder (``LINKFINGER_CACHE_DIR``), the first run on a new design;
   - warm: the same design again, the continuum solutions and the frame convergence study read
     from the cache;
   - loads x 0.8: every load of the paper's case 20 % smaller (tip, string, rubber loop; the other
     cases follow the tip). The loops' pull at a pose is rubber_N plus rubber_stiffness x their
     stretch (``pipeline.finger.loops``), a term a smaller rubber_N does not scale: where the models'
     pose stretches a loop their load pattern changes and they are solved again (with
     ``loads.rubber_stiffness = 0`` they reuse their stored solutions, scaled);
   - --no-cache: as cold, bypassing the cache.
   Peak memory is the largest sum over the command and its children (the worker, the slicers) of
   their proportional set size (PSS: private pages plus a share of the shared ones), sampled every
   20 ms from /proc (Linux), or the largest child's ru_maxrss elsewhere. The sum of their resident
   sizes is printed beside it: it counts the libraries both processes map (NumPy, SciPy, MKL) twice.
2. The same work in this process, each section builder called directly in the order
   ``pipeline.report.build_sections`` calls them, with an empty cache; the import row is the cost of
   importing the report's modules.
"""
from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# run as a script, this file's folder is first on sys.path and bench/cad.py would shadow the cad package
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

TARGET_S = 10.0
TARGET_GB = 1.0
# the paper's 20 / 10 / 5 N x 0.8 (x 1.2 would make the default marginal, FoS 2.16 < 1.1 x 2, and the
# report would add the what-to-change search)
SCALED_LOADS = ("loads.tip_N=16", "loads.string_N=8", "loads.rubber_N=4")


def _pss(pid: int) -> int | None:
    """Proportional set size (bytes) of one process: its private pages plus its share of the pages it
    shares (libraries, a forked child's copy of its parent), or None without /proc/PID/smaps_rollup."""
    try:
        with open(f"/proc/{pid}/smaps_rollup") as handle:
            for line in handle:
                if line.startswith("Pss:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def _tree_memory(root: int) -> tuple[int, int]:
    """(PSS, RSS) summed over ``root`` and its descendants, in bytes (Linux /proc). The RSS sum
    counts a shared page once per process that maps it (NumPy, SciPy and MKL in both processes, the
    parent's pages in a just-forked slicer): more than the machine holds. PSS shares each page out,
    so its sum is the tree's memory; without smaps_rollup the RSS is used for it."""
    parents, rss = {}, {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as handle:
                parents[int(entry)] = int(handle.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{entry}/statm") as handle:
                rss[int(entry)] = int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
        except (OSError, IndexError, ValueError):
            continue
    tree, grew = {root}, True
    while grew:
        grew = False
        for pid, parent in parents.items():
            if parent in tree and pid not in tree:
                tree.add(pid)
                grew = True
    pss = [(_pss(pid), rss.get(pid, 0)) for pid in tree]
    return sum(r if p is None else p for p, r in pss), sum(r for _, r in pss)


LAUNCH = "import sys; from linkfinger.pipeline.cli.main import main; sys.exit(main(sys.argv[1:]))"


def _launcher(python: str | None) -> list[str]:
    """The command that starts linkfinger: that of the interpreter ``python``; by default the command
    installed beside the interpreter running this script (its virtual environment's, even when that
    is not on PATH), else the one on PATH, else this interpreter's linkfinger."""
    if python is not None:
        return [python, "-c", LAUNCH]
    beside = Path(sys.executable).with_name("linkfinger")
    if beside.is_file():
        return [str(beside)]
    found = shutil.which("linkfinger")
    return [found] if found else [sys.executable, "-c", LAUNCH]


def run_report(cache_dir: str, extra: tuple[str, ...] = (), python: str | None = None) -> tuple[float, float, float]:
    """(wall s, peak PSS GB, peak RSS-sum GB) of one `linkfinger report` in a new process (the
    installed command, or the linkfinger of the interpreter ``python``: see ``_launcher``)."""
    env = {**os.environ, "LINKFINGER_CACHE_DIR": cache_dir}
    env.pop("LINKFINGER_NO_CACHE", None)
    with tempfile.TemporaryDirectory() as out:
        command = [*_launcher(python), "report", "--out", out, *extra]
        start = time.perf_counter()
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
        peak_pss = peak_rss = 0
        proc = os.path.isdir("/proc")
        while process.poll() is None:
            if proc:
                pss, rss = _tree_memory(process.pid)
                peak_pss, peak_rss = max(peak_pss, pss), max(peak_rss, rss)
            time.sleep(0.02)
        wall = time.perf_counter() - start
        stderr = process.stderr.read()
        if not proc:
            import resource

            peak_pss = peak_rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
        # exit 1 is a FAIL verdict, but also a crash: only a written report counts
        if process.returncode not in (0, 1) or not (Path(out) / "report.html").is_file():
            raise SystemExit(f"{' '.join(command)} failed (exit {process.returncode}): {stderr.strip()}")
    return wall, peak_pss / 1e9, peak_rss / 1e9


def report_round(i: int, python: str | None = None) -> list[tuple[str, float, float, float]]:
    with tempfile.TemporaryDirectory(prefix="linkfinger-bench-cache-") as cache_dir:
        sets = tuple(a for item in SCALED_LOADS for a in ("--set", item))
        return [(f"cold {i} (empty cache)", *run_report(cache_dir, python=python)),
                (f"warm {i} (same design)", *run_report(cache_dir, python=python)),
                (f"loads x 0.8 {i} (after cold {i})", *run_report(cache_dir, sets, python)),
                (f"--no-cache {i}", *run_report(cache_dir, ("--no-cache",), python))]


def _print_runs(title: str, rows) -> None:
    print()
    print(f"{title:<36} {'time s':>8} {'peak GB':>8} {'RSS sum':>8}")
    print("-" * 63)
    for label, wall, peak, rss in rows:
        print(f"{label:<36} {wall:8.2f} {peak:8.2f} {rss:8.2f}")


def _median(rows, kind: str, column: int = 1) -> float:
    return statistics.median(r[column] for r in rows if r[0].startswith(kind))


def section_breakdown() -> list[tuple[str, float]]:
    rows = []
    start = time.perf_counter()
    from linkfinger.pipeline.config.loader import load_config
    from linkfinger.pipeline.continuum.verification import verification
    from linkfinger.pipeline.finger.sweep import run_fea
    from linkfinger.pipeline.parts.readiness import readiness
    from linkfinger.pipeline.report import document as report
    from linkfinger.pipeline.verdict import decide, strength_inputs

    rows.append(("import pipeline.report and its sections", time.perf_counter() - start))
    config = load_config()

    def timed(label, build):
        t0 = time.perf_counter()
        value = build()
        rows.append((label, time.perf_counter() - t0))
        return value

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        detail, sweep = timed("pose sweep (cuts the beam sections)", lambda: run_fea(config))
        pose = (sweep.worst.CD, sweep.worst.DG)
        ready = timed("print readiness (solids, print checks, slicer)", lambda: readiness(config, slice_parts=True))
        strength = timed("Kt models, gate sweep, the other load cases", lambda: strength_inputs(config, sweep))
        verdict = decide(config, sweep, strength, ready)
        plane_only = timed("continuum verification, 2D (worker process)",
                           lambda: verification(config, pose, solid_parts=()))
        # the 2D studies again, read back from the cache, plus the 3D study
        timed("continuum verification, 3D study (worker process)",
              lambda: verification(config, pose, solid_parts=("proximal",)))
        sections = [
            timed("failure modes section", lambda: report.modes_section(config, verdict)),
            timed("kinematics_section (table, Figures 8-9)", lambda: report.kinematics_section(config)),
            timed("parts_section (files, tables)", lambda: report.parts_section(config, out, ready)),
            timed("pictures_section (part renderings)", lambda: report.pictures_section(config)),
            timed("fea_section (tables, figures)",
                  lambda: report.fea_section(config, detail, sweep, strength.hole_kt, verdict)),
            timed("convergence_section (frame mesh study, tables, figures)",
                  lambda: report.convergence_section(config, pose=pose, verified=plane_only, kt=strength.hole_kt)),
        ]
        timed("render report.html", lambda: report.render_html(sections, report.provenance(config), verdict.to_dict()))
    return rows


def main(runs: int = 2, against: str | None = None) -> None:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"linkfinger report on the default design; load average {load:.2f} on {os.cpu_count()} cores")
    rows, peer = [], []
    for i in range(1, runs + 1):
        rows += report_round(i)
        if against:
            peer += report_round(i, against)
    _print_runs("run", rows)
    cold, warm = _median(rows, "cold"), _median(rows, "warm")
    peak = max(p for _, _, p, _ in rows)
    print(f"{'cold median':<36} {cold:8.2f}   target < {TARGET_S:g} s: {'PASS' if cold < TARGET_S else 'MISS'}")
    print(f"{'warm median':<36} {warm:8.2f}   warm / cold {warm / cold:.2f}")
    verdict = "PASS" if peak < TARGET_GB else "MISS"
    print(f"{'largest peak':<36} {'':8} {peak:8.2f}   target < {TARGET_GB:g} GB: {verdict}")
    if against:
        _print_runs(f"run with {against}", peer)
        print()
        print(f"{'this / the other, medians':<36} {'time':>8} {'peak':>8}")
        for kind in ("cold", "warm", "loads", "--no-cache"):
            print(f"{kind:<36} {_median(rows, kind) / _median(peer, kind):8.2f} "
                  f"{_median(rows, kind, 2) / _median(peer, kind, 2):8.2f}")

    with tempfile.TemporaryDirectory(prefix="linkfinger-bench-cache-") as cache_dir:
        os.environ["LINKFINGER_CACHE_DIR"] = cache_dir
        rows = section_breakdown()
    total = sum(t for _, t in rows)
    print()
    print(f"{'in-process, in build_sections order, cold':<52} {'time s':>8} {'share':>6}")
    print("-" * 68)
    for label, t in rows:
        print(f"{label:<52} {t:8.2f} {100 * t / total:5.0f}%")
    print(f"{'sum':<52} {total:8.2f}")


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description="time `linkfinger report`, cold and warm, with its peak memory")
    parser.add_argument("runs", nargs="?", type=int, default=2)
    parser.add_argument("--against", metavar="PYTHON", help="the interpreter of another installation to compare")
    arguments = parser.parse_args()
    main(arguments.runs, arguments.against)
