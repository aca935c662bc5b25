"""The load cases in the gate: every case's modes, the dorsal case on the joint stops against a hand
moment balance, the lateral case's joint couples against statics, the fork's torque split against
its closed form, the grasp's ejection and load application, bad input."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from linkfinger.cad import kinematics
from linkfinger.cad.stops import joint_stops
from linkfinger.fea.sections import compound_section, rectangle
from linkfinger.pipeline.cases import grasp_gate as gg
from linkfinger.pipeline.cases.catalog import CASES, in_plane_config, stop_angles
from linkfinger.pipeline.cases.fork_torsion import cheek_stresses, couple_share, fork_section
from linkfinger.pipeline.cases.lateral import _Lateral, faces_first
from linkfinger.pipeline.cli.main import main
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.finger.frame import tip_force_vector
from linkfinger.pipeline.finger.load_case import STOP_SEARCH_DEG, analyse_pose
from linkfinger.pipeline.finger.sweep import model_sections, sweep
from linkfinger.pipeline.verdict import evaluate


@pytest.fixture(scope="module")
def verdict():
    return evaluate(load_config())


def test_the_gate_takes_the_minimum_over_every_case(verdict):
    assert set(verdict.cases) == set(CASES)
    assert {m.load_case for m in verdict.modes} >= {"pinch", "dorsal", "lateral"}
    assert verdict.fos == min(m.fos for m in verdict.modes)
    for case, entry in verdict.cases.items():
        own = [m.fos for m in verdict.modes if m.load_case == case]
        assert entry["fos"] == (min(own) if own else math.inf)
    assert verdict.governing.load_case in verdict.governs


def test_check_json_tags_every_mode_with_its_case(capsys):
    assert main(["check", "--json", "--set", 'check.cases=["pinch", "dorsal"]']) == 0
    data = json.loads(capsys.readouterr().out)
    assert {m["load_case"] for m in data["modes"]} == {"pinch", "dorsal"}
    assert set(data["cases"]) == {"pinch", "dorsal"}
    assert data["fos"] == min(m["fos"] for m in data["modes"] if m["fos"] is not None)  # inf is null


def test_a_zero_load_leaves_its_case_out():
    v = evaluate(load_config(overrides=["loads.lateral_N=0", "loads.dorsal_N=0", 'check.cases=["pinch", "dorsal", '
                                        '"lateral"]']))
    assert set(v.cases) == {"pinch"} and {m.load_case for m in v.modes} == {"pinch"}


@pytest.mark.parametrize("value, words", [('["punch"]', "must be one of"), ("[]", "at least one"),
                                          ('["pinch", "pinch"]', "must not repeat")])
def test_bad_cases_are_refused_naming_the_key(capsys, value, words):
    assert main(["check", "--set", f"check.cases={value}"]) == 2
    err = capsys.readouterr().err.strip()
    assert "check.cases" in err and words in err and len(err.splitlines()) == 1


def test_fea_case_refuses_an_unknown_name(capsys):
    assert main(["fea", "--case", "squeeze"]) == 2
    assert "--case" in capsys.readouterr().err


def _stop(config, joint, direction="flexion"):
    return next(s for s in joint_stops(config.design, search_deg=STOP_SEARCH_DEG)
                if s.joint == joint and s.direction == direction)


def _cross(a, b):
    return float(a[0] * b[1] - a[1] * b[0])


def test_dorsal_load_is_carried_by_the_flexion_stops_as_statics_says():
    """At the stops' angles the strings are slack; the two stop forces follow from the moment balance of
    the distal about H and of intermediate + distal about B (the loops' forces as the frame has them)."""
    config = load_config()
    dorsal = in_plane_config(config, "dorsal")
    L = config.design.linkage
    th1, th2 = stop_angles(config)
    assert math.isclose(180.0 - math.degrees(th1), _stop(config, "PIP").angle_deg, abs_tol=1e-9)
    pose = kinematics.pose_at_angles(L, th1, th2)
    result = analyse_pose(dorsal, model_sections(dorsal), pose.CD, pose.DG, pose)
    assert sorted(result.slack_strings) == ["CD", "DG"]
    p = {k: np.asarray(v, dtype=float) for k, v in pose.points.items()}
    tip = tip_force_vector(pose, dorsal.loads)
    frames = kinematics.frames(L, th1, th2)
    lines = {}
    for joint, fork_frame in (("PIP", 0), ("DIP", 1)):
        stop = _stop(config, joint)
        t = frames[fork_frame]
        lines[joint] = ((t @ np.array([*stop.point, 0.0, 1.0]))[:2], t[:2, :2] @ np.asarray(stop.normal))
    ef, fi = result.spring_forces["EF"], result.spring_forces["FI"]
    on_distal_fi = fi * (p["F"] - p["I"]) / np.linalg.norm(p["F"] - p["I"])
    on_intermediate_ef = ef * (p["E"] - p["F"]) / np.linalg.norm(p["E"] - p["F"])
    point, normal = lines["DIP"]
    c_dip = -(_cross(p["K"] - p["H"], tip) + _cross(p["I"] - p["H"], on_distal_fi)) / _cross(point - p["H"], normal)
    point, normal = lines["PIP"]
    c_pip = -(_cross(p["K"] - p["B"], tip) + _cross(p["F"] - p["B"], on_intermediate_ef)) / _cross(point - p["B"],
                                                                                                   normal)
    assert c_pip > 0 and c_dip > 0
    assert result.stop_forces["stop PIP flexion"] == pytest.approx(c_pip, rel=1e-6)
    assert result.stop_forces["stop DIP flexion"] == pytest.approx(c_dip, rel=1e-6)
    assert result.stop_forces["stop PIP extension"] == 0.0 and result.stop_forces["stop DIP extension"] == 0.0


def test_dorsal_without_stops_fails_the_gate_naming_the_joint():
    v = evaluate(load_config(overrides=["fea.joint_stops=false", 'check.cases=["pinch", "dorsal"]']))
    assert not v.passed and v.governing.mode == "joint stop" and v.governing.fos == 0.0
    assert "fea.joint_stops = false" in v.cases["dorsal"]["note"]


def test_lateral_couples_at_the_mcp_follow_from_statics():
    """Straight finger, no in-plane load at A: the MCP's out-of-plane moment is F |AK|; the pin takes it
    as 2 M / s (cheek spacing s), the proximal's hole (the tongue in the palm's fork) as 3 M / t."""
    config = load_config()
    L, P = config.design.linkage, config.design.parts
    lateral = _Lateral(config, model_sections(config), None)
    th1 = float(kinematics.theta1(L, L.range_of("CD")[1]))
    th2 = float(kinematics.theta2(L, L.range_of("DG")[1]))
    pose = lateral(th1, th2)
    points = kinematics.points_at_angles(L, th1, th2)
    moment = config.loads.resolved_lateral_N * float(np.linalg.norm(points["K"] - points["A"]))
    assert not faces_first(P, P.width)  # the 20 mm proximal tilts onto the pin before its faces close
    assert pose.forces["A"] == pytest.approx(2.0 * moment / (P.width + P.cheek_thickness), rel=1e-6)
    assert pose.forces["A tongue"] == pytest.approx(3.0 * moment / P.width, rel=1e-6)
    assert faces_first(P, P.tongue_width)  # at B and H the tongue's faces close first: the pin sees F only
    assert config.loads.resolved_lateral_N == pytest.approx(0.76 * config.loads.tip_N)


def test_fork_torque_split_matches_its_closed_form():
    """Two 4 x 14 cheeks 12 mm apart over a 13 mm fork: k_c = 2 (3 E I / L^3) 6^2, k_t = G 2 J / L."""
    left = [(-8.0, -7.0), (-4.0, -7.0), (-4.0, 7.0), (-8.0, 7.0)]
    right = [(4.0, -7.0), (8.0, -7.0), (8.0, 7.0), (4.0, 7.0)]
    fork = fork_section(compound_section([(left, []), (right, [])], name="fork"))
    cheek = rectangle(4.0, 14.0)
    assert fork.offsets == pytest.approx((-6.0, 6.0)) and fork.inertias == pytest.approx((cheek.I, cheek.I))
    E, G, L = 3500.0, 1300.0, 13.0
    k_couple = 2 * 3 * E * cheek.I / L**3 * 36.0
    k_twist = G * fork.J / L
    share = couple_share(fork, L, E, G)
    assert share == pytest.approx(k_couple / (k_couple + k_twist), rel=1e-12)
    sigma, tau = cheek_stresses(fork, 1000.0, share, 5.0)
    force = share * 1000.0 / 12.0  # each cheek: the couple's share over the spacing
    assert float(sigma) == pytest.approx(force * 5.0 * 7.0 / cheek.I, rel=1e-12)
    assert float(tau) == pytest.approx(1.5 * force / 56.0, rel=2e-3)  # the rectangle's shear peak
    assert fork_section(cheek) is None


def test_default_grasp_ejects_says_so_and_is_checked_closing_on_nothing(verdict):
    entry = verdict.cases["grasp"]
    assert "ejection" in entry["note"] and "intermediate" in entry["note"] and "full-flexion stops" in entry["note"]
    assert {m.load_case for m in verdict.modes} >= {"grasp"}
    grasp_modes = [m for m in verdict.modes if m.load_case == "grasp"]
    assert entry["fos"] == min(m.fos for m in grasp_modes) < math.inf


def _unit(a, b):
    return (b - a) / np.linalg.norm(b - a)


def test_an_empty_finger_is_held_at_its_flexion_stops_against_the_actuators_pull():
    """Ejected: the actuator closes the finger on to its stops. The strings keep the pull (T_CD = F,
    T_DG = F / 2, constant forces), nothing leaves the finger (the MCP reaction is ~0), and the DIP
    pin's force follows from the distal's statics: the D-G pull, the F-I loop and the DIP stop's force
    (its magnitude from the moment balance about H)."""
    config = load_config()
    sections = model_sections(config)
    pinch = sweep(config, sections, None, None, forces=True, detail=False)
    pull = gg.grasp_actuator_force(config, pinch)
    gate = gg.grasp_gate(config, sections, {}, pinch)
    assert gate.grasp.ejected and gate.missing_stop is None
    low = gate.lowest
    th1, th2 = stop_angles(config)
    assert low.pip_deg == pytest.approx(180.0 - math.degrees(th1)) and low.dip_deg == pytest.approx(
        180.0 - math.degrees(th2))
    assert low.forces["CD"] == pytest.approx(pull, rel=1e-6) and low.forces["DG"] == pytest.approx(pull / 2, rel=1e-6)
    assert low.forces["A"] < 1e-6 * pull
    pose = kinematics.pose_at_angles(config.design.linkage, th1, th2)
    p = {k: np.asarray(v, dtype=float) for k, v in pose.points.items()}
    t = kinematics.frames(config.design.linkage, th1, th2)[1]
    stop = _stop(config, "DIP")
    point, normal = (t @ np.array([*stop.point, 0.0, 1.0]))[:2], t[:2, :2] @ np.asarray(stop.normal)
    on_distal = low.forces["DG"] * _unit(p["G"], p["D"]) + low.forces["FI"] * _unit(p["I"], p["F"])
    moment = _cross(p["G"] - p["H"], low.forces["DG"] * _unit(p["G"], p["D"])) + _cross(
        p["I"] - p["H"], low.forces["FI"] * _unit(p["I"], p["F"]))
    contact = -moment / _cross(point - p["H"], normal)
    assert contact > 0
    assert low.forces["H"] == pytest.approx(float(np.hypot(*(on_distal + contact * normal))), rel=1e-4)


def test_the_pull_that_closes_the_empty_finger_against_its_loops_by_virtual_work():
    """The weakest pull that still closes the empty finger on to its stops (bisected on
    closes_against_loops, the moment balances) does no net work, with the loops, on a virtual flexion
    of one joint: tension x the change of its length, by central differences of the D-H points."""
    config = load_config()
    L = config.design.linkage
    th = np.array(stop_angles(config))
    assert gg.closes_against_loops(config, *th, 231.2) and not gg.closes_against_loops(config, *th, 0.5)
    lo, hi = 0.5, 231.2
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if gg.closes_against_loops(config, *th, mid) else (mid, hi)
    pull = hi
    from test_rubber_loops import hooke_at_angles

    loops = dict(zip(("EF", "FI"), hooke_at_angles(config, *th)))
    tension = {"CD": pull, "DG": pull / 2, **loops}

    def lengths(angles):
        p = kinematics.points_at_angles(L, *angles)
        return {a + b: float(np.hypot(*(p[b] - p[a]))) for a, b in ("CD", "DG", "EF", "FI")}

    work = []
    for joint in (0, 1):
        step = np.zeros(2)
        step[joint] = 1e-6
        plus, minus = lengths(th + step), lengths(th - step)
        done = [-tension[n] * (plus[n] - minus[n]) for n in tension]  # a member's pull does -N dl
        work.append(abs(sum(done)) / max(abs(d) for d in done))
    assert min(work) < 1e-5


def test_a_grasp_ending_at_a_stroke_end_carries_its_stop_moment(monkeypatch):
    """The intermediate on a 30 mm cylinder, the distal closing to D-G's stroke end: the statics puts a
    DIP stop moment (-667 N mm) between intermediate and distal. The frame must carry it, so that its
    strings hold the grasp's tensions (without it, D-G went slack at its 10 N pretension)."""
    from test_grasp import _resting_height

    from linkfinger.pipeline.cases.grasp import power_grasp

    config = load_config()
    sections = model_sections(config)
    pinch = sweep(config, sections, None, None, forces=True, detail=False)
    grasp = power_grasp(config, 30.0, (42.0, _resting_height(30.0, 42.0)), gg.grasp_actuator_force(config, pinch))
    assert grasp.sequence[-1] == "DIP stroke end" and not grasp.ejected and grasp.stop_moments["DIP"] < -100.0
    monkeypatch.setattr(gg, "grasp_result", lambda config, force: (grasp, ""))
    gate = gg.grasp_gate(config, sections, {}, pinch)
    for name in ("CD", "DG"):
        assert gate.lowest.forces[name] == pytest.approx(grasp.string_tensions[name], rel=1e-3), name


def test_a_grasp_without_flexion_stops_fails_naming_the_joint():
    v = evaluate(load_config(overrides=["fea.joint_stops=false", 'check.cases=["pinch", "grasp"]',
                                        "fea.sweep_grid=5"]))
    governing = v.governing
    assert not v.passed and governing.mode == "joint stop" and governing.fos == 0.0 and governing.load_case == "grasp"
    assert "actuator's pull" in v.cases["grasp"]["note"]


def test_grasp_loads_reach_the_mcp(monkeypatch):
    """With the contacts held (ejection overridden), the MCP reaction balances the contact forces: the
    strings and loops are internal to the finger."""
    config = load_config()
    sections = model_sections(config)
    pinch = sweep(config, sections, None, None, forces=True, detail=False)
    grasp, _ = gg.grasp_result(config, 40.0)
    held = replace(grasp, ejected=())
    monkeypatch.setattr(gg, "grasp_result", lambda config, force: (held, ""))
    gate = gg.grasp_gate(config, sections, {}, pinch)
    total = sum(np.asarray(f) for _, f in held.frame_loads().contact_forces.values())
    assert gate.lowest.forces["A"] == pytest.approx(float(np.hypot(*total)), rel=1e-6)
    assert gate.lowest.pip_deg == pytest.approx(grasp.pose.pip_deg)
