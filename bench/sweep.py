"""Finger pose sweep over the (CD, DG) stroke box: the batched sweep against analysing poses one by one.

Run: python bench/sweep.py [n]   (default 100: a 100 x 100 grid, 10^4 poses). Target (issue 11):
10^4 poses with stresses at every station in < 2 s.

Prints the time of ``pipeline.finger.sweep.sweep`` (the n x n grid in batches, the refinement at
its minima, the worst pose in full), of ``analyse_pose`` per pose on a subset, their ratio and the
largest difference between the two, and the solver alone (``solve_batch`` against a loop of
``solve(frame)``).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

# run as a script, this file's folder is first on sys.path and bench/cad.py shadows the cad package
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

import numpy as np  # noqa: E402

from linkfinger.cad import kinematics  # noqa: E402
from linkfinger.fea.batch import pose_inputs, solve_batch  # noqa: E402
from linkfinger.fea.solver import solve  # noqa: E402
from linkfinger.pipeline.config.loader import load_config  # noqa: E402
from linkfinger.pipeline.finger.frame import build_finger_frame  # noqa: E402
from linkfinger.pipeline.finger.load_case import analyse_pose, materials  # noqa: E402
from linkfinger.pipeline.finger.sweep import model_sections, sweep  # noqa: E402


def _timed(function, *args, **kwargs):
    start = time.perf_counter()
    value = function(*args, **kwargs)
    return value, time.perf_counter() - start


def _relative(batch, loop):
    return float(np.abs(batch - loop).max() / max(np.abs(loop).max(), 1e-300))


def main(n: int = 100, reference: int = 50) -> None:
    config = load_config()
    sections = model_sections(config)
    sweep(config, sections, 3)  # warm caches (section depth samples, imports)
    runs = [_timed(sweep, config, sections, n) for _ in range(3)]
    result, best = runs[0][0], min(t for _, t in runs)
    poses = len(result.poses)
    target = "PASS" if n == 100 and best < 2.0 else "MISS" if n == 100 else "n/a"
    print(f"pipeline sweep, batched ({n} x {n} grid + {len(result.refined)} refinement poses = {poses} poses: "
          f"solve + stresses at every station + the worst pose in full): best of 3 {best:.3f} s "
          f"({1e3 * best / poses:.3f} ms per pose); target 10^4 poses < 2 s: {target}")

    # the per-pose reference: analyse_pose one at a time on a subset of the same grid poses
    step = max(1, len(result.grid) // reference)
    chosen = list(range(0, len(result.grid), step))
    grid = [(result.grid[i].CD, result.grid[i].DG) for i in chosen]
    singles, t_single = _timed(lambda: [analyse_pose(config, sections, *pose) for pose in grid])
    per_pose = t_single / len(chosen)
    print(f"per-pose analyse_pose loop: {1e3 * per_pose:.1f} ms per pose ({len(chosen)} poses timed), "
          f"i.e. {per_pose * poses:.1f} s for {poses}; ratio loop / batched: {per_pose * poses / best:.1f}")
    fos = max(abs(result.grid[i].fos - s.fos) / s.fos for i, s in zip(chosen, singles))
    cd = max(abs(result.grid[i].string_forces["CD"] - s.string_forces["CD"]) / s.string_forces["CD"]
             for i, s in zip(chosen, singles))
    print(f"max relative difference batched vs per pose: FoS {fos:.1e}, string C-D force {cd:.1e}")

    # the solver alone: batched against a loop of solve(frame)
    part_material, string_material = materials(config)
    frames = [build_finger_frame(kinematics.pose(config.design.linkage, *pose), sections, config.loads,
                                 part_material, string_material, config.fea.theory,
                                 linkage=config.design.linkage).frame for pose in grid]
    _, t_loop = _timed(lambda: [solve(f) for f in frames])
    inputs = pose_inputs(frames)
    _, t_batch = _timed(lambda: solve_batch(frames[0], **inputs))
    print(f"solver only, {len(frames)} poses: solve(frame) loop {t_loop:.3f} s, solve_batch {t_batch:.3f} s "
          f"(ratio {t_loop / t_batch:.1f})")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100)
