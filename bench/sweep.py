"""Finger pose sweep: the pipeline's batched sweep against analysing the same poses one by one.

Run: python bench/sweep.py [poses]   (default 1000). Target (issue): 1000 poses in < 1 s.

Prints the time of ``pipeline.finger_fea.sweep`` (one batched solve + vectorised stress recovery +
the worst pose analysed in full), of ``analyse_pose`` per pose on a subset, their ratio and the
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
from linkfinger.fea.batch import solve_batch, stack_poses  # noqa: E402
from linkfinger.fea.solver import solve  # noqa: E402
from linkfinger.pipeline.config.loader import load_config  # noqa: E402
from linkfinger.pipeline.finger.frame import build_finger_frame  # noqa: E402
from linkfinger.pipeline.finger.load_case import analyse_pose, materials, sweep  # noqa: E402
from linkfinger.pipeline.finger.sections import finger_sections  # noqa: E402


def _timed(function, *args, **kwargs):
    start = time.perf_counter()
    value = function(*args, **kwargs)
    return value, time.perf_counter() - start


def _relative(batch, loop):
    return float(np.abs(batch - loop).max() / max(np.abs(loop).max(), 1e-300))


def main(poses: int = 1000, reference: int = 50) -> None:
    config = load_config()
    sections = finger_sections(config.design, config.fea.elements_per_bone, config.fea.elements_per_arm)
    sweep(config, sections, 10)  # warm caches (section depth samples, imports)
    result, t_sweep = _timed(sweep, config, sections, poses)
    runs = [t_sweep] + [_timed(sweep, config, sections, poses)[1] for _ in range(2)]
    best = min(runs)
    print(f"pipeline sweep, batched ({poses} poses: solve + stresses + the worst pose in full): "
          f"best of 3 {best:.3f} s ({1e3 * best / poses:.2f} ms per pose); target < 1 s: "
          f"{'PASS' if poses == 1000 and best < 1.0 else 'MISS' if poses == 1000 else 'n/a'}")

    # the per-pose reference: analyse_pose one at a time on a subset of the same poses
    path = kinematics.coupled_path(config.design.linkage, poses)
    step = max(1, poses // reference)
    chosen = list(range(0, poses, step))
    singles, t_single = _timed(lambda: [analyse_pose(config, sections, *path[i]) for i in chosen])
    per_pose = t_single / len(chosen)
    print(f"per-pose analyse_pose loop: {1e3 * per_pose:.1f} ms per pose ({len(chosen)} poses timed), "
          f"i.e. {per_pose * poses:.1f} s for {poses}; ratio loop / batched: {per_pose * poses / best:.1f}")
    fos = max(abs(result.poses[i].fos - s.fos) / s.fos for i, s in zip(chosen, singles))
    cd = max(abs(result.poses[i].string_forces["CD"] - s.string_forces["CD"]) / s.string_forces["CD"]
             for i, s in zip(chosen, singles))
    print(f"max relative difference batched vs per pose: FoS {fos:.1e}, string C-D force {cd:.1e}")

    # the solver alone: batched against a loop of solve(frame)
    part_material, string_material = materials(config)
    frames = [build_finger_frame(kinematics.pose(config.design.linkage, cd_, dg_), sections, config.loads,
                                 part_material, string_material, config.fea.theory).frame
              for cd_, dg_ in path[::step]]
    _, t_loop = _timed(lambda: [solve(f) for f in frames])
    xy, forces = stack_poses(frames)
    _, t_batch = _timed(solve_batch, frames[0], xy, forces)
    print(f"solver only, {len(frames)} poses: solve(frame) loop {t_loop:.3f} s, solve_batch {t_batch:.3f} s "
          f"(ratio {t_loop / t_batch:.1f})")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
