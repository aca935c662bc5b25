"""fea.batch.solve_batch against solve(frame) of each pose built on its own, and closed forms."""

import copy
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from linkfinger.fea import EquilibriumError, Frame, FrameInputError, MechanismError, StringIterationError
from linkfinger.fea.batch import pose_inputs, solve_batch, stack_poses
from linkfinger.fea.solver import solve

STEEL = SimpleNamespace(E=200e3, nu=0.3)
NYLON = SimpleNamespace(E=2.5e3, nu=0.4)
BAR = SimpleNamespace(A=30.0, I=250.0)
ROD = SimpleNamespace(A=1.0, I=0.1)
TOL = 1e-10


def _close(batch, single, what):
    scale = max(float(np.abs(single).max()), 1e-300)
    assert float(np.abs(batch - single).max()) <= TOL * scale, what


def _assert_matches(batch, frames):
    for p, frame in enumerate(frames):
        single = solve(frame)
        _close(batch.displacements[p], single.displacement_array, f"displacements, pose {p}")
        _close(batch.reactions[p], single.reaction_array, f"reactions, pose {p}")
        _close(batch.beam_end_local[p], single.beam_end_local, f"beam end forces, pose {p}")
        _close(batch.axial_force[p], single.axial_force, f"axial forces, pose {p}")
        assert np.array_equal(batch.slack[p], single.slack), f"slack flags, pose {p}"
        assert batch.pose(p).string_forces == pytest.approx(single.string_forces, rel=TOL, abs=TOL)


def _pinned_arm(xy, force, preload=-3.0):
    """Clamped beam A-B, pin at B, arm B-D held by a tension-only string D-C and a preloaded
    spring D-E: the string goes slack when the load at D pushes it."""
    f = Frame()
    for name, (x, y) in zip("ABCDE", xy):
        f.add_node(name, x, y, fix={"A": ("x", "y", "rz"), "C": ("x", "y"), "E": ("x", "y")}.get(name, ()))
    f.add_beam("AB", "A", "B", BAR, STEEL, release="end")
    f.add_beam("BD", "B", "D", BAR, STEEL)
    f.add_string("DC", "D", "C", ROD, NYLON, pretension=2.0)
    f.add_spring("DE", "D", "E", k=50.0, preload=preload)
    f.add_nodal_load("D", *force)
    return f


def _two_bar_truss():
    """Bars A-B and C-B, A and C pinned 100 mm apart, apex B (moved by the poses)."""
    f = Frame()
    f.add_node("A", 0, 0, fix=("x", "y"))
    f.add_node("C", 100, 0, fix=("x", "y"))
    f.add_node("B", 50, 20)
    f.add_truss("AB", "A", "B", ROD, STEEL)
    f.add_truss("CB", "C", "B", ROD, STEEL)
    return f


def _pinned_arm_poses(rng, count):
    base = np.array([[0.0, 0.0], [40.0, 0.0], [70.0, 30.0], [70.0, 0.0], [70.0, -40.0]])
    xy = base + rng.uniform(-4.0, 4.0, (count, 5, 2))
    angle = rng.uniform(0, 2 * math.pi, count)
    forces = np.zeros((count, 5, 3))
    forces[:, 3, 0], forces[:, 3, 1] = 30 * np.cos(angle), 30 * np.sin(angle)
    forces[:, 3, 2] = rng.uniform(-50, 50, count)
    return xy, forces


def test_pinned_arm_with_slack_string_matches_single_solves():
    rng = np.random.default_rng(1)
    xy, forces = _pinned_arm_poses(rng, 24)
    frames = [_pinned_arm(xy[p], forces[p, 3]) for p in range(len(xy))]
    batch = solve_batch(frames[0], xy, forces)
    slack = batch.slack[:, 0]
    assert slack.any() and not slack.all(), "the sample must have slack and taut poses"
    _assert_matches(batch, frames)
    assert stack_poses(frames)[0] == pytest.approx(xy)


def _chain_truss(xy, tip_force, segments=6):
    """A cantilever split into a chain of identical elements and a truss brace to a support."""
    f = Frame()
    f.add_node("A", *xy[0], fix=("x", "y", "rz"))
    f.add_node("B", *xy[1])
    f.add_node("S", *xy[2], fix=("x", "y"))
    f.add_beam_chain("AB", "A", "B", segments, BAR, STEEL)
    f.add_truss("SB", "S", "B", ROD, STEEL)
    f.add_nodal_load("B", *tip_force)
    return f


def test_condensed_chains_match_single_solves_straight_and_bent():
    rng = np.random.default_rng(2)
    count, segments = 10, 6
    ends = np.array([[0.0, 0.0], [100.0, 0.0], [0.0, -60.0]]) + rng.uniform(-10, 10, (count, 3, 2))
    force = np.stack([rng.uniform(-20, 20, count), rng.uniform(-20, 20, count), rng.uniform(-100, 100, count)], 1)
    frames = [_chain_truss(ends[p], force[p], segments) for p in range(count)]
    xy, forces = stack_poses(frames)
    batch = solve_batch(frames[0], xy, forces)
    assert batch.condensed_chains == 1 == solve(frames[0]).condensed_chains
    _assert_matches(batch, frames)
    bent = xy.copy()
    bent[3, 3] += (0.0, 1.0)          # one interior node off the line at pose 3
    kinked = solve_batch(frames[0], bent, forces)
    assert kinked.condensed_chains == 1   # a bent chain is condensed too (flexibility form)
    _close(kinked.displacements[[0, 5]], batch.displacements[[0, 5]], "the other poses are unchanged")
    moved = copy.deepcopy(frames[3])
    name = list(moved.nodes)[3]
    moved.nodes[name] = replace(moved.nodes[name], x=bent[3, 3, 0], y=bent[3, 3, 1])
    _assert_matches(solve_batch(frames[0], bent[3:4], forces[3:4]), [moved])
    assert not np.allclose(kinked.displacements[3], batch.displacements[3], rtol=1e-3)


def test_symmetric_two_bar_truss_matches_closed_form():
    """Apex load P down on two bars at angle theta: N = -P / (2 sin theta), apex drop P L / (2 EA sin^2)."""
    theta = np.radians(np.linspace(15, 75, 9))
    half_span, load = 50.0, 100.0
    xy = np.zeros((theta.size, 3, 2))
    xy[:, 1] = (2 * half_span, 0.0)
    xy[:, 2] = np.stack([np.full(theta.size, half_span), half_span * np.tan(theta)], axis=1)
    f = _two_bar_truss()
    forces = np.zeros((theta.size, 3, 3))
    forces[:, 2, 1] = -load
    batch = solve_batch(f, xy, forces)
    expected = -load / (2 * np.sin(theta))
    np.testing.assert_allclose(batch.axial_force, np.stack([expected, expected], 1), rtol=1e-12)
    length = half_span / np.cos(theta)
    drop = load * length / (2 * STEEL.E * ROD.A * np.sin(theta) ** 2)
    np.testing.assert_allclose(batch.displacements[:, 2, 1], -drop, rtol=1e-12)
    np.testing.assert_allclose(batch.reactions[:, 0, 1], load / 2, rtol=1e-12)


def test_member_forces_match_single_results():
    rng = np.random.default_rng(3)
    xy, forces = _pinned_arm_poses(rng, 6)
    frames = [_pinned_arm(xy[p], forces[p, 3]) for p in range(len(xy))]
    batch = solve_batch(frames[0], xy, forces)
    stations = np.linspace(0.0, 1.0, 5)[None] * batch.beam_length[:, [1]]      # per-pose stations
    along = batch.member_forces("BD", stations)
    same = batch.member_forces(1, stations)
    string = batch.member_forces("DC", [0.0])
    for p, frame in enumerate(frames):
        single = solve(frame)
        expected = single.member_forces("BD", stations[p])
        for got, want in ((along.N, expected.N), (along.V, expected.V), (along.M, expected.M), (same.M, expected.M)):
            _close(got[p], want, f"member forces, pose {p}")
        assert string.N[p, 0] == pytest.approx(single.string_forces["DC"], rel=TOL, abs=TOL)
    with pytest.raises(FrameInputError, match="station"):
        batch.member_forces("AB", [1e6])


def test_mechanism_pose_is_reported_by_index():
    """At pose 3 the two bars are collinear (rotated 30 deg, so no stiffness entry is exactly zero)."""
    f = _two_bar_truss()
    rise = np.array([20.0, 10.0, 5.0, 0.0, 8.0])
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    local = np.zeros((rise.size, 3, 2))
    local[:, 1, 0] = 100.0
    local[:, 2] = np.stack([np.full(rise.size, 50.0), rise], 1)
    xy = local @ np.array([[c, s], [-s, c]])
    forces = np.zeros((rise.size, 3, 3))
    forces[:, 2] = (1.0, -10.0, 0.0)
    with pytest.raises(MechanismError, match=r"^pose 3: mechanism: node 'B'"):
        solve_batch(f, xy, forces)
    with pytest.raises(MechanismError, match=r"^pose 3: mechanism: node 'B' is free to move in y"):
        solve_batch(f, local, forces)     # axis-aligned: B has no y stiffness at all


def test_slack_string_mechanism_names_pose_and_string():
    f = Frame()
    f.add_node("A", 0, 0, fix=("x", "y"))
    f.add_node("B", 10, 0, fix="y")
    f.add_string("AB", "A", "B", ROD, NYLON)
    xy = np.broadcast_to(np.array([[0.0, 0.0], [10.0, 0.0]]), (4, 2, 2))
    forces = np.zeros((4, 2, 3))
    forces[:, 1, 0] = (5.0, 2.0, -1.0, 3.0)       # pose 2 pushes: the string goes slack
    with pytest.raises(MechanismError, match=r"^pose 2: .*node 'B'.*slack strings: AB"):
        solve_batch(f, xy, forces)


def test_bad_input_is_named():
    f = _pinned_arm(np.array([[0.0, 0.0], [40, 0], [70, 30], [70, 0], [70, -40]]), (1.0, 0.0, 0.0))
    xy, forces = _pinned_arm_poses(np.random.default_rng(4), 3)
    with pytest.raises(FrameInputError, match=r"xy has shape \(3, 4, 2\)"):
        solve_batch(f, xy[:, :4], forces)
    bad = xy.copy()
    bad[1, 2, 0] = np.nan
    with pytest.raises(FrameInputError, match=r"xy\[1, 2, 0\] = nan must be finite"):
        solve_batch(f, bad, forces)
    with pytest.raises(FrameInputError, match="nodal_forces has 2 poses but xy has 3"):
        solve_batch(f, xy, forces[:2])
    same = xy.copy()
    same[2, 1] = same[2, 0]
    with pytest.raises(FrameInputError, match="element 'AB' has zero length at pose 2"):
        solve_batch(f, same, forces)
    f.add_member_load("BD", 25.0, fy=-1.0)
    short = xy.copy()
    short[1, 3] = short[1, 1] + 0.5 * (short[1, 3] - short[1, 1])     # BD shorter than 25 mm at pose 1
    with pytest.raises(FrameInputError, match=r"^pose 1: at = 25 of load on 'BD' must be in \[0, "):
        solve_batch(f, short, forces)


@pytest.mark.parametrize("axes", ["global", "local"])
def test_member_point_loads_act_at_every_pose(axes):
    """The template's member loads at every pose equal single solves of each pose with those loads
    (a global-axis load keeps its direction, a local one turns with its beam)."""
    rng = np.random.default_rng(5)
    xy, forces = _pinned_arm_poses(rng, 8)
    frames = []
    for p in range(len(xy)):
        frame = _pinned_arm(xy[p], forces[p, 3])
        frame.add_member_load("BD", 12.0, fx=4.0, fy=-9.0, mz=30.0, axes=axes)
        frame.add_member_load("AB", 25.0, fy=6.0, axes=axes)
        frames.append(frame)
    batch = solve_batch(frames[0], *stack_poses(frames))
    _assert_matches(batch, frames)
    stations = np.array([0.0, 11.9, 12.0, 25.0])
    along = batch.member_forces("BD", stations)
    for p, frame in enumerate(frames):
        single = solve(frame).member_forces("BD", stations)
        for got, want in ((along.N, single.N), (along.V, single.V), (along.M, single.M)):
            _close(got[p], want, f"member forces with a member load, pose {p}")
        assert batch.pose(p).member_forces("BD", stations).M == pytest.approx(single.M, rel=1e-10, abs=1e-9)
    frames[2].add_member_load("AB", 5.0, fy=1.0)
    with pytest.raises(FrameInputError, match=r"frames\[2\] has other member point loads"):
        stack_poses(frames)
    frames[2].member_loads.pop()
    frames[1].members["DC"] = replace(frames[1].members["DC"], initial_force=7.0)
    with pytest.raises(FrameInputError, match=r"frames\[1\] has another pretension of 'DC'"):
        stack_poses(frames)


def test_finger_frame_poses_match_single_solves():
    """The pipeline's use: one finger topology at poses along the flexion path."""
    from linkfinger.cad import kinematics
    from linkfinger.pipeline.config.loader import load_config
    from linkfinger.pipeline.finger.frame import build_finger_frame
    from linkfinger.pipeline.finger.load_case import materials
    from linkfinger.pipeline.finger.sections import finger_sections

    config = load_config()
    sections = finger_sections(config.design, config.fea.elements_per_bone, config.fea.elements_per_arm)
    part, string = materials(config)
    frames = [build_finger_frame(kinematics.pose(config.design.linkage, cd, dg), sections, config.loads, part,
                                 string, config.fea.theory, linkage=config.design.linkage).frame
              for cd, dg in kinematics.coupled_path(config.design.linkage, 5)]
    inputs = pose_inputs(frames)
    assert np.ptp(inputs["spring_preloads"], axis=0).min() > 1.0  # the loops stretch along the path
    with pytest.raises(FrameInputError, match=r"frames\[1\] has another preload of spring 'EF'.*pose_inputs"):
        stack_poses(frames)  # which would give every pose the first one's
    batch = solve_batch(frames[0], **inputs)
    assert batch.condensed_chains == solve(frames[0]).condensed_chains > 0
    _assert_matches(batch, frames)


def test_spring_preloads_per_pose_match_single_solves_and_are_checked():
    """A spring the pose stretches (the finger's rubber loops): each pose's own preload, against a
    single solve of that pose with that preload; the strings' slack set follows it."""
    rng = np.random.default_rng(5)
    xy, forces = _pinned_arm_poses(rng, 16)
    preloads = rng.uniform(-40.0, 40.0, (16, 1))
    batch = solve_batch(_pinned_arm(xy[0], forces[0, 3]), xy, forces, spring_preloads=preloads)
    _assert_matches(batch, [_pinned_arm(xy[p], forces[p, 3], preloads[p, 0]) for p in range(16)])
    assert batch.slack[:, 0].any() and not batch.slack[:, 0].all()
    frame = _pinned_arm(xy[0], forces[0, 3])
    with pytest.raises(FrameInputError, match=r"spring_preloads has shape \(16, 2\): expected \(16, 1\)"):
        solve_batch(frame, xy, forces, spring_preloads=np.ones((16, 2)))
    bad = preloads.copy()
    bad[3, 0] = np.nan
    with pytest.raises(FrameInputError, match=r"spring_preloads\[3, 0\] = nan \(spring 'DE'\) must be finite"):
        solve_batch(frame, xy, forces, spring_preloads=bad)


def test_active_set_limit_and_equilibrium_tolerance_name_the_pose():
    rng = np.random.default_rng(1)
    xy, forces = _pinned_arm_poses(rng, 24)
    frame = _pinned_arm(xy[0], forces[0, 3])
    first_slack = int(np.flatnonzero(solve_batch(frame, xy, forces).slack[:, 0])[0])
    with pytest.raises(StringIterationError, match=rf"^pose {first_slack}: .*max_string_iterations = 1\); "
                                                   r"still switching: DC"):
        solve_batch(frame, xy, forces, max_string_iterations=1)
    with pytest.raises(EquilibriumError, match=r"^pose \d+: equilibrium residual"):
        solve_batch(frame, xy, forces, equilibrium_tol=1e-300)


def test_poses_solved_in_chunks_match_single_solves_and_keep_their_index(monkeypatch):
    """Many poses are solved a chunk at a time (bounded memory): the results and the pose named in
    an error are those of the whole batch."""
    import linkfinger.fea.batch as batch_module

    rng = np.random.default_rng(7)
    xy, forces = _pinned_arm_poses(rng, 11)
    whole = solve_batch(_pinned_arm(xy[0], forces[0, 3]), xy, forces)
    monkeypatch.setattr(batch_module, "POSE_CHUNK", 4)
    chunked = solve_batch(_pinned_arm(xy[0], forces[0, 3]), xy, forces)
    assert chunked.poses == 11 and chunked.slack.any() and not chunked.slack.all()  # both string states
    _assert_matches(chunked, [_pinned_arm(xy[p], forces[p, 3]) for p in range(11)])
    np.testing.assert_array_equal(chunked.iterations, whole.iterations)
    # a pose of a later chunk that is a mechanism is named by its index in the batch
    monkeypatch.setattr(batch_module, "POSE_CHUNK", 2)
    f = _two_bar_truss()
    rise = np.array([20.0, 10.0, 5.0, 8.0, 0.0])   # collinear at pose 4, the third chunk
    trusses = np.zeros((rise.size, 3, 2))
    trusses[:, 1, 0] = 100.0
    trusses[:, 2] = np.stack([np.full(rise.size, 50.0), rise], 1)
    loads = np.zeros((rise.size, 3, 3))
    loads[:, 2] = (1.0, -10.0, 0.0)
    with pytest.raises(MechanismError, match=r"^pose 4: mechanism: node 'B' is free to move in y"):
        solve_batch(f, trusses, loads)
