"""Kinematics against the paper (section 4, Table 2) and against independent closed forms."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linkfinger.cad import kinematics as kin
from linkfinger.cad.design import Linkage
from linkfinger.cad.mobility import Joint, Mechanism, full_finger, simplified_finger
from linkfinger.cad.params import ParameterError

L = Linkage()


def test_full_flexion_angles_match_paper():
    p = kin.pose(L, 33.0, 33.0)
    assert p.pip_deg == pytest.approx(134.5, abs=0.05)
    assert p.dip_deg == pytest.approx(134.5, abs=0.05)


def test_full_extension_is_straight():
    p = kin.pose(L, 40.0, 40.0)
    assert p.pip_deg == pytest.approx(180.0, abs=1e-9)
    assert p.dip_deg == pytest.approx(180.0, abs=1e-9)
    np.testing.assert_allclose(p.points["K"], [110.0, 9.0], atol=1e-9)


def test_rubber_loop_lengths_match_table2():
    assert kin.pose(L, 40, 40).EF == pytest.approx(40.0, abs=1e-9)
    flexed = kin.pose(L, 33, 33)
    assert flexed.EF == pytest.approx(47.2, abs=0.05)
    assert flexed.FI == pytest.approx(47.2, abs=0.05)


def _closed_forms(th1, th2):
    """Eq. 43, 47 and 51 of the paper, written out independently of the D-H code."""
    d = (-L.BD * math.sin(th1) + L.AB, L.BD * math.cos(th1))
    g = (
        -L.GH * math.sin(th1 + th2) + L.BH * math.cos(th1) + L.AB,
        L.GH * math.cos(th1 + th2) + L.BH * math.sin(th1),
    )
    k = (
        L.HJ * math.cos(th1 + th2) - L.JK * math.sin(th1 + th2) + L.BH * math.cos(th1) + L.AB,
        L.HJ * math.sin(th1 + th2) + L.JK * math.cos(th1 + th2) + L.BH * math.sin(th1),
    )
    return {"D": d, "G": g, "K": k}


@pytest.mark.parametrize("cd", np.linspace(33, 40, 8))
@pytest.mark.parametrize("dg", np.linspace(33, 40, 8))
def test_dh_product_equals_closed_forms(cd, dg):
    p = kin.pose(L, cd, dg)
    for name, expected in _closed_forms(p.theta1, p.theta2).items():
        np.testing.assert_allclose(p.points[name], expected, atol=1e-9)


def test_configuration_space_grid_equals_dh_points():
    space = kin.configuration_space(L, 5, 7)
    for i in range(5):
        for j in range(7):
            p = kin.pose(L, space["CD"][i, j], space["DG"][i, j])
            np.testing.assert_allclose(space["K"][i, j], p.points["K"], atol=1e-9)


@pytest.mark.parametrize("cd", np.linspace(33, 40, 15))
def test_loop_closure(cd):
    for dg in (33.0, 36.2, 40.0):
        p = kin.pose(L, cd, dg)
        pts = p.points
        assert np.linalg.norm(pts["D"] - pts["C"]) == pytest.approx(cd, abs=1e-9)
        assert np.linalg.norm(pts["G"] - pts["D"]) == pytest.approx(dg, abs=1e-9)
        assert np.linalg.norm(pts["F"] - pts["E"]) == pytest.approx(p.EF, abs=1e-9)
        assert np.linalg.norm(pts["I"] - pts["F"]) == pytest.approx(p.FI, abs=1e-9)
        # the rigid arms keep their lengths: eq. 2 and Table 2
        assert np.linalg.norm(pts["D"] - pts["B"]) == pytest.approx(L.BD, abs=1e-12)
        assert np.linalg.norm(pts["H"] - pts["B"]) == pytest.approx(L.BH, abs=1e-12)


def test_alpha_beta_match_their_geometric_definitions():
    p = kin.pose(L, 35.0, 37.0)
    pts = p.points
    cd_vec = pts["D"] - pts["C"]
    # eq. 4 and 6: CD cos(a1) = AB - BD sin(t1), CD sin(a1) = AC - BD cos(t1): CD points down-right
    assert math.atan2(-cd_vec[1], cd_vec[0]) == pytest.approx(p.alpha1, abs=1e-12)
    ef_vec = pts["F"] - pts["E"]
    assert math.atan2(ef_vec[1], ef_vec[0]) == pytest.approx(p.beta1, abs=1e-12)
    # eq. 8 holds for equal arms
    assert p.CD * math.sin(p.alpha1) == pytest.approx(p.EF * math.sin(p.beta1), abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.floats(33.0, 40.0), st.floats(33.0, 40.0))
def test_length_angle_length_round_trip(cd, dg):
    p = kin.pose(L, cd, dg)
    back = kin.pose_from_joint_angles(L, p.pip_deg, p.dip_deg)
    assert back.CD == pytest.approx(cd, abs=1e-9)
    assert back.DG == pytest.approx(dg, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.floats(134.5, 180.0), st.floats(134.5, 180.0))
def test_angle_length_angle_round_trip(pip, dip):
    p = kin.pose_from_joint_angles(L, pip, dip)
    again = kin.pose(L, p.CD, p.DG)
    assert again.pip_deg == pytest.approx(pip, abs=1e-9)
    assert again.dip_deg == pytest.approx(dip, abs=1e-9)


def test_flexion_is_monotone_in_string_length():
    cd = np.linspace(33, 40, 50)
    th = kin.theta1(L, cd)
    assert np.all(np.diff(th) < 0)


def test_assemblable_range_is_where_the_loop_closes():
    lo, hi = kin.assemblable_range(L)["CD"]
    c1 = math.hypot(L.AB, L.AC)
    assert lo == pytest.approx(c1 - L.BD)
    assert hi == pytest.approx(c1 + L.BD)
    # at the ends the joint angle reaches the branch limits theta1 + delta1 = +-90 deg
    wide = Linkage(CD_min=lo, CD_max=hi).validate()
    delta1 = math.atan2(L.AC, L.AB)
    assert kin.theta1(wide, lo) + delta1 == pytest.approx(math.pi / 2, abs=1e-7)
    assert kin.theta1(wide, hi) + delta1 == pytest.approx(-math.pi / 2, abs=1e-7)


@pytest.mark.parametrize("bad", [32.9, 40.1, float("nan"), float("inf"), -5.0])
def test_length_outside_stroke_is_a_clear_error(bad):
    with pytest.raises(ParameterError, match=r"CD = .*\[33, 40\] mm"):
        kin.pose(L, bad, 36.0)


def test_stroke_outside_assemblable_range_is_rejected():
    with pytest.raises(ParameterError, match="linkage.CD_max .*assemblable range"):
        Linkage(CD_max=60.0).validate()
    with pytest.raises(ParameterError, match="linkage.DG_min"):
        Linkage(DG_min=38.0, DG_max=37.0).validate()


def test_trajectory_endpoints_are_the_extreme_poses():
    traj = kin.trajectories(L, 11)
    np.testing.assert_allclose(traj["K"][0], [110, 9], atol=1e-9)
    np.testing.assert_allclose(traj["K"][-1], kin.pose(L, 33, 33).points["K"], atol=1e-9)
    # D stays on a circle of radius BD about B
    r = np.linalg.norm(traj["D"] - [L.AB, 0.0], axis=1)
    np.testing.assert_allclose(r, L.BD, atol=1e-12)


def test_grubler_simplified_structure_has_two_dof():
    result = simplified_finger().mobility()
    assert (result["n"], result["j"], result["sum_f"], result["F"]) == (3, 2, 2, 2)


def test_grubler_full_structure_with_multiple_joints():
    # 11 links (Section 3); D and F each join three links, so they count twice
    result = full_finger().mobility()
    assert result["n"] == 11 and result["j"] == 14 and result["F"] == 2


def test_grubler_four_bar_and_errors():
    four_bar = Mechanism(
        "four-bar",
        ("ground", "crank", "coupler", "rocker"),
        (
            Joint("O2", "revolute", ("ground", "crank")),
            Joint("A", "revolute", ("crank", "coupler")),
            Joint("B", "revolute", ("coupler", "rocker")),
            Joint("O4", "revolute", ("rocker", "ground")),
        ),
    )
    assert four_bar.mobility()["F"] == 1
    with pytest.raises(ParameterError, match="joint X.links"):
        Mechanism("bad", ("a",), (Joint("X", "revolute", ("a", "b")),)).mobility()


def test_batched_points_equal_the_per_pose_dh_product():
    cd = np.linspace(33, 40, 7)
    dg = np.linspace(40, 33, 7)
    th1, th2 = kin.theta1(L, cd), kin.theta2(L, dg)
    batched = kin.points_many(L, th1, th2)
    for p in range(7):
        single = kin.points_at_angles(L, th1[p], th2[p])
        for k, name in enumerate(kin.POINT_NAMES):
            np.testing.assert_allclose(batched[p, k], single[name], atol=1e-12)
