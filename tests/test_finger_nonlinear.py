"""The finger in large rotations: the nonlinear frame against an independent rigid-link equilibrium,
linear theory flagged outside its validity, the gate taking the lower of the two answers."""

import math

import pytest
from finger_rigid_links import rigid_link_equilibrium

from linkfinger.cad import kinematics
from linkfinger.fea.nonlinear import solve_nonlinear
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.finger.load_case import analyse_pose, finger_model
from linkfinger.pipeline.finger.sweep import model_sections
from linkfinger.pipeline.verdict import evaluate

NYLON = 'loads.string_material="nylon_monofilament"'


@pytest.mark.parametrize("cd, dg", [(40.0, 40.0), (36.0, 38.5), (33.5, 34.0)])
def test_nonlinear_tip_displacement_matches_rigid_links(cd, dg):
    """Nylon strings stretch ~10 %: the joints turn by tens of degrees. With near-rigid parts
    (E = 10^6 MPa) the frame in large rotations must give the rigid-link equilibrium's tip motion."""
    config = load_config(overrides=[NYLON, "material.E=1e6"])
    loads = config.loads
    pose = kinematics.pose(config.design.linkage, cd, dg)
    result = solve_nonlinear(finger_model(config, model_sections(config), pose).frame)
    area = math.pi * loads.string_diameter**2 / 4.0
    _, tip, tensions = rigid_link_equilibrium(
        config.design.linkage, cd, dg, tip_N=loads.tip_N, tip_angle_deg=loads.tip_angle,
        string_EA=loads.resolved_string_modulus * area, string_N=loads.string_N, rubber_N=loads.rubber_N,
        rubber_stiffness=loads.rubber_stiffness)
    frame_tip = result.displacement("K")
    assert math.hypot(*tip) > 10.0  # far outside small rotations
    assert math.hypot(frame_tip.ux - tip[0], frame_tip.uy - tip[1]) < 0.01 * math.hypot(*tip)
    for name, tension in tensions.items():
        assert result.string_forces[name] == pytest.approx(tension, rel=0.01, abs=0.5)


def test_linear_answer_is_flagged_outside_its_validity():
    nylon = load_config(overrides=[NYLON])
    at = analyse_pose(nylon, model_sections(nylon), 33.0, 40.0)
    assert not at.geometry["linear"]["within"] and at.geometry["linear"]["max_rotation_rad"] > 0.1
    large = at.geometry["large_rotations"]
    assert math.hypot(*large["tip_displacement_mm"]) < math.hypot(*at.tip_displacement)  # the stretch saturates
    steel = load_config()
    assert analyse_pose(steel, model_sections(steel), 33.0, 40.0).geometry["linear"]["within"]


def test_gate_takes_the_lower_of_linear_and_large_rotations():
    cases = 'check.cases=["pinch"]'
    both = evaluate(load_config(overrides=[NYLON, cases]))
    linear = evaluate(load_config(overrides=[NYLON, cases, 'fea.geometry="linear"']))
    assert both.fos <= linear.fos
    by_mode = {(m.mode, m.location): m.fos for m in linear.modes}
    # every linear row is kept, at the lower FoS where large rotations have the same row (a mode's
    # governing station may differ between the two: then both rows are kept)
    assert set(by_mode) <= {(m.mode, m.location) for m in both.modes}
    for m in both.modes:
        if (m.mode, m.location) in by_mode:
            assert m.fos <= by_mode[(m.mode, m.location)] * (1 + 1e-12)
        assert "large rotations" in m.basis
