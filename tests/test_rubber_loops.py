"""The rubber loops' force grows with their stretch from the straight finger, in every model of the finger.

Independent source: the loop's length from the D-H points (cad.kinematics) and Hooke's law from the
straight pose, where it holds loads.rubber_N (README, "Modelling assumptions")."""

from __future__ import annotations

import numpy as np
import pytest

from linkfinger.cad import kinematics
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.finger.load_case import analyse_pose
from linkfinger.pipeline.finger.sweep import PoseEvaluator, model_sections
from linkfinger.pipeline.verdict import evaluate


def hooke_at_angles(config, th1, th2):
    """(E-F, F-I) force by hand at joint angles (th1, th2): rubber_N + k x (length - length straight),
    the lengths from the D-H points."""
    linkage, loads = config.design.linkage, config.loads
    (_, cd_hi), (_, dg_hi) = linkage.range_of("CD"), linkage.range_of("DG")

    def lengths(a1, a2):
        p = kinematics.points_at_angles(linkage, a1, a2)
        return np.array([np.hypot(*(p["F"] - p["E"])), np.hypot(*(p["I"] - p["F"]))])

    straight = lengths(float(kinematics.theta1(linkage, cd_hi)), float(kinematics.theta2(linkage, dg_hi)))
    return np.maximum(loads.rubber_N + loads.rubber_stiffness * (lengths(th1, th2) - straight), 0.0)


def _hooke(config, cd, dg):
    """hooke_at_angles at the string lengths (cd, dg)."""
    linkage = config.design.linkage
    return hooke_at_angles(config, float(kinematics.theta1(linkage, cd)), float(kinematics.theta2(linkage, dg)))


def test_the_frame_preloads_each_loop_with_its_force_at_the_pose():
    config = load_config(overrides=["loads.rubber_stiffness=5"])
    sections = model_sections(config)
    (cd_lo, cd_hi), (dg_lo, dg_hi) = config.design.linkage.range_of("CD"), config.design.linkage.range_of("DG")
    for cd, dg in ((cd_hi, dg_hi), (cd_lo, dg_lo), (cd_lo, dg_hi), (0.5 * (cd_lo + cd_hi), dg_lo)):
        frame = analyse_pose(config, sections, cd, dg).model.frame
        preload = np.array([frame.members[n].initial_force for n in ("EF", "FI")])
        assert preload == pytest.approx(_hooke(config, cd, dg), rel=1e-12), (cd, dg)
    # fully flexed, the 5 N/mm loops stretch ~7.2 mm each: ~41 N, not the straight finger's 5 N
    assert _hooke(config, cd_lo, dg_lo) == pytest.approx(5.0 + 5.0 * 7.231, rel=1e-3)


def test_the_sweep_batch_gives_each_pose_the_single_solves_loop_forces():
    """The sweep solves all poses from one template: each pose's loop force must be its own (the
    same as the single-pose analysis of that pose), not the template's."""
    config = load_config(overrides=["loads.rubber_stiffness=5", "loads.string_material=\"nylon_monofilament\""])
    sections = model_sections(config)
    evaluate_poses = PoseEvaluator(config, sections)
    (cd_lo, cd_hi), (dg_lo, dg_hi) = config.design.linkage.range_of("CD"), config.design.linkage.range_of("DG")
    cds, dgs = np.array([cd_hi, cd_lo, cd_lo, 36.0]), np.array([dg_hi, dg_lo, dg_hi, 34.0])
    for swept, cd, dg in zip(evaluate_poses(cds, dgs), cds, dgs):
        single = analyse_pose(config, sections, cd, dg)
        for name in ("EF", "FI"):
            assert swept.forces[name] == pytest.approx(abs(single.spring_forces[name]), rel=1e-9), (cd, dg, name)
        assert swept.max_von_mises == pytest.approx(single.max_von_mises, rel=1e-9)


def test_a_stiff_loop_fails_the_gate_at_full_flexion():
    """A hand calculation: 20 N/mm loops pull 5 + 20 x 7.2 = ~150 N fully flexed, thirty times the
    straight finger's 5 N; the gate must see that pull (when every pose took 5 N, the loops' stiffness
    did not move the verdict). The pinch's FoS falls as the loops stiffen."""
    def fos(k):
        return evaluate(load_config(overrides=['check.cases=["pinch"]', "fea.sweep_grid=9",
                                               f"loads.rubber_stiffness={k}"]))

    soft, stiffer, stiff = fos(0.5), fos(5), fos(20)
    assert soft.passed and not stiff.passed
    assert stiff.fos < stiffer.fos < soft.fos
