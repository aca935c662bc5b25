"""Frame solver against textbook closed forms (relative tolerance 1e-9 unless said otherwise)."""

from itertools import product

import numpy as np
import pytest
from frame_stand_ins import Material, Section

from linkfinger.fea import Frame, FrameInputError, MechanismError, StringIterationError
from linkfinger.fea.solver import solve

SEC = Section(A=80.0, I=640.0)        # 8 x 10 mm rectangle
MAT = Material(E=3500.0)
EI = MAT.E * SEC.I
KGA = SEC.kappa * MAT.G * SEC.A
P, L = 25.0, 60.0
REL = 1e-9


def close(a, b, rel=REL):
    return a == pytest.approx(b, rel=rel, abs=rel * 1e-6)


def cantilever(theory, n_elements=1):
    frame = Frame(theory=theory)
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", L, 0.0)
    if n_elements == 1:
        frame.add_beam("AB", "A", "B", SEC, MAT)
    else:
        frame.add_beam_chain("AB", "A", "B", n_elements, SEC, MAT)
    frame.add_nodal_load("B", fy=-P)
    return frame


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_cantilever_tip(theory):
    result = solve(cantilever(theory))
    expected = -P * L**3 / (3 * EI) - (P * L / KGA if theory == "timoshenko" else 0.0)
    tip = result.displacement("B")
    assert close(tip.uy, expected)
    assert close(tip.rz, -P * L**2 / (2 * EI))     # shear does not rotate the section
    reaction = result.reaction("A")
    assert close(reaction.fy, P) and close(reaction.mz, P * L) and abs(reaction.fx) < 1e-12
    forces = result.end_forces["AB"]
    assert close(forces.M_start, -P * L) and abs(forces.M_end) < 1e-9 and close(forces.V_start, P)
    assert result.equilibrium.relative < 1e-12
    assert result.conditioning.scaled > 1 and result.conditioning.unscaled > result.conditioning.scaled


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_fixed_fixed_central_load(theory):
    frame = Frame(theory=theory)
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("M", L / 2, 0.0)
    frame.add_node("C", L, 0.0, fix=("x", "y", "rz"))
    frame.add_beam("AM", "A", "M", SEC, MAT)
    frame.add_beam("MC", "M", "C", SEC, MAT)
    frame.add_nodal_load("M", fy=-P)
    result = solve(frame)
    expected = -P * L**3 / (192 * EI) - (P * L / (4 * KGA) if theory == "timoshenko" else 0.0)
    assert close(result.displacement("M").uy, expected)
    assert close(result.reaction("A").mz, P * L / 8) and close(result.reaction("C").mz, -P * L / 8)
    assert close(result.end_forces["AM"].M_start, -P * L / 8)      # hogging at the clamps
    assert close(result.end_forces["AM"].M_end, P * L / 8)         # sagging under the load


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_member_point_load_matches_closed_form_and_jumps(theory):
    """One element, load mid-member: same end moments PL/8, and V jumps by P at the load."""
    frame = Frame(theory=theory)
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("C", L, 0.0, fix=("x", "y", "rz"))
    frame.add_beam("AC", "A", "C", SEC, MAT)
    frame.add_member_load("AC", at=L / 2, fy=-P)
    result = solve(frame)
    assert close(result.reaction("A").mz, P * L / 8) and close(result.reaction("A").fy, P / 2)
    left = result.member_forces("AC", [0.0, L / 4, L / 2], side="left")
    right = result.member_forces("AC", [L / 2, 3 * L / 4, L], side="right")
    assert np.allclose(left.V, P / 2, rtol=REL) and np.allclose(right.V, -P / 2, rtol=REL)
    assert np.allclose(left.M, [-P * L / 8, 0.0, P * L / 8], rtol=REL, atol=1e-9)
    assert np.allclose(right.M, [P * L / 8, 0.0, -P * L / 8], rtol=REL, atol=1e-9)


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_off_centre_member_load_equals_split_member(theory):
    """Second method: a node at the load point with a nodal load gives the same everything."""
    a, angle = 0.3 * L, np.radians(35.0)
    c, s = np.cos(angle), np.sin(angle)
    results = []
    for split in (False, True):
        frame = Frame(theory=theory)
        frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
        frame.add_node("C", L * c, L * s, fix=("y",))
        if split:
            frame.add_node("K", a * c, a * s)
            frame.add_beam("AK", "A", "K", SEC, MAT)
            frame.add_beam("KC", "K", "C", SEC, MAT)
            frame.add_nodal_load("K", fx=3.0, fy=-P, mz=40.0)
        else:
            frame.add_beam("AC", "A", "C", SEC, MAT)
            frame.add_member_load("AC", at=a, fx=3.0, fy=-P, mz=40.0)
        results.append(solve(frame))
    whole, split = results
    for node in "AC":
        assert np.allclose(whole.displacement(node), split.displacement(node), rtol=REL, atol=1e-13)
        assert np.allclose(whole.reaction(node), split.reaction(node), rtol=REL, atol=1e-9)
    stations = np.array([0.0, 0.2 * L, 0.5 * L, L])
    along = whole.member_forces("AC", stations)
    before = split.member_forces("AK", stations[:2])
    after = split.member_forces("KC", stations[2:] - a)
    for q in "NVM":
        expected = np.concatenate([getattr(before, q), getattr(after, q)])
        assert np.allclose(getattr(along, q), expected, rtol=REL, atol=1e-9)


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_propped_cantilever_central_load(theory):
    frame = Frame(theory=theory)
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("C", L, 0.0, fix=("y",))
    frame.add_beam("AC", "A", "C", SEC, MAT)
    frame.add_member_load("AC", at=L / 2, fy=-P)
    result = solve(frame)
    if theory == "euler":
        assert close(result.reaction("C").fy, 5 * P / 16)
        assert close(result.reaction("A").mz, 3 * P * L / 16)
    else:   # compatibility at C with bending and shear flexibility (unit-load method)
        expected = P * (5 * L**3 / (48 * EI) + L / (2 * KGA)) / (L**3 / (3 * EI) + L / KGA)
        assert close(result.reaction("C").fy, expected)


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_release_leaves_three_ei_over_l(theory):
    """Moment at B of a beam released at A (a pin): theta_B = ML/3EI + M/(kGA L)."""
    moment = 700.0
    frame = Frame(theory=theory)
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", L, 0.0, fix=("x", "y"))
    frame.add_beam("AB", "A", "B", SEC, MAT, release="start")
    frame.add_nodal_load("B", mz=moment)
    result = solve(frame)
    expected = moment * L / (3 * EI) + (moment / (KGA * L) if theory == "timoshenko" else 0.0)
    assert close(result.displacement("B").rz, expected)
    assert abs(result.reaction("A").mz) < 1e-9 * moment
    assert abs(result.end_forces["AB"].M_start) < 1e-9 * moment


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_two_element_beam_release_acts_as_hinge(theory):
    """Fixed A, clamped C but BC released at C: a propped cantilever (C is a hinge)."""
    frame = Frame(theory=theory)
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", L / 2, 0.0)
    frame.add_node("C", L, 0.0, fix=("x", "y", "rz"))
    frame.add_beam("AB", "A", "B", SEC, MAT)
    frame.add_beam("BC", "B", "C", SEC, MAT, release="end")
    frame.add_nodal_load("B", fy=-P)
    result = solve(frame)
    expected = P * (5 * L**3 / (48 * EI) + (L / (2 * KGA) if theory == "timoshenko" else 0.0)) / (
        L**3 / (3 * EI) + (L / KGA if theory == "timoshenko" else 0.0))
    assert close(result.reaction("C").fy, expected)
    assert abs(result.reaction("C").mz) < 1e-9 * P * L
    assert close(result.reaction("A").mz, P * L / 2 - expected * L)


def test_release_at_loaded_free_end():
    """Released tip: a force still gives PL^3/3EI, the tip end moment is zero, rz is undefined."""
    frame = cantilever("euler")
    frame.members.clear()
    frame.add_beam("AB", "A", "B", SEC, MAT, release="end")
    result = solve(frame)
    assert close(result.displacement("B").uy, -P * L**3 / (3 * EI))
    assert abs(result.end_forces["AB"].M_end) < 1e-12 and close(result.end_forces["AB"].M_start, -P * L)
    assert result.inactive_rotations == ["B"]
    frame.add_nodal_load("B", mz=10.0)
    with pytest.raises(MechanismError, match=r"node 'B' is free to move in rotation rz"):
        solve(frame)


def test_release_affects_only_its_own_element():
    """AB rigid at B, BC released at B: a moment at B is carried by AB alone (theta = ML/EI)."""
    moment = 300.0
    frame = Frame(theory="euler")
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", L, 0.0)
    frame.add_node("C", 2 * L, 0.0, fix=("y",))
    frame.add_beam("AB", "A", "B", SEC, MAT)
    frame.add_beam("BC", "B", "C", SEC, MAT, release="start")
    frame.add_nodal_load("B", mz=moment)
    result = solve(frame)
    # BC, pinned at B and on a roller at C, is a link that gives B no transverse stiffness:
    # B is the tip of cantilever AB.  (Releasing AB at B as well would make this a mechanism.)
    assert close(result.displacement("B").rz, moment * L / (EI))
    assert close(result.displacement("B").uy, moment * L**2 / (2 * EI))
    assert abs(result.end_forces["BC"].M_start) < 1e-9 * moment


def test_pinned_joint_carries_zero_moment():
    """Two clamped beams meeting at a pin: each is a propped cantilever, delta = PL^3/6EI."""
    frame = Frame(theory="euler")
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", L, 0.0)
    frame.add_node("C", 2 * L, 0.0, fix=("x", "y", "rz"))
    frame.add_beam("AB", "A", "B", SEC, MAT, release="end")
    frame.add_beam("BC", "B", "C", SEC, MAT, release="start")
    frame.add_nodal_load("B", fy=-P)
    result = solve(frame)
    assert close(result.displacement("B").uy, -P * L**3 / (6 * EI))
    assert abs(result.end_forces["AB"].M_end) < 1e-12 and abs(result.end_forces["BC"].M_start) < 1e-12
    assert np.allclose(result.member_forces("AB", [L]).M, 0.0, atol=1e-12)
    assert "B" in result.inactive_rotations


def test_two_bar_truss():
    half, height = 40.0, 30.0
    frame = Frame()
    frame.add_node("A", -half, 0.0, fix=("x", "y"))
    frame.add_node("B", half, 0.0, fix=("x", "y"))
    frame.add_node("C", 0.0, height)
    frame.add_truss("AC", "A", "C", SEC, MAT)
    frame.add_truss("BC", "B", "C", SEC, MAT)
    frame.add_nodal_load("C", fy=-P)
    result = solve(frame)
    bar = np.hypot(half, height)
    sin = height / bar
    force = -P / (2 * sin)
    assert close(result.truss_forces["AC"], force) and close(result.truss_forces["BC"], force)
    assert close(result.displacement("C").uy, -P * bar / (2 * MAT.E * SEC.A * sin**2))
    assert close(result.reaction("A").fy, P / 2) and close(result.reaction("A").fx, P * half / (2 * height))


def string_on_spring(fx, pretension):
    """B between a string to A (left) and a spring to C (right); B slides along x only."""
    frame = Frame()
    frame.add_node("A", 0.0, 0.0, fix=("x", "y"))
    frame.add_node("B", L, 0.0, fix=("y",))
    frame.add_node("C", 2 * L, 0.0, fix=("x", "y"))
    frame.add_string("s", "A", "B", SEC, MAT, pretension=pretension)
    frame.add_spring("k", "B", "C", k=150.0)
    frame.add_nodal_load("B", fx=fx)
    return frame


def test_taut_string_carries_pretension_plus_elongation():
    pretension, fx, k, ks = 40.0, 15.0, 150.0, MAT.E * SEC.A / L
    result = solve(string_on_spring(fx, pretension))
    ux = (fx - pretension) / (ks + k)
    assert close(result.displacement("B").ux, ux)
    assert close(result.string_forces["s"], pretension + ks * ux)
    assert close(result.spring_forces["k"], -k * ux)
    assert result.slack_strings == [] and result.iterations == 1


def test_string_under_compression_goes_slack():
    fx = -2.0e4      # pushes B towards A: the string would be compressed
    result = solve(string_on_spring(fx, pretension=40.0))
    assert result.slack_strings == ["s"] and result.string_forces["s"] == 0.0
    assert close(result.displacement("B").ux, fx / 150.0)
    assert result.iterations == 2
    with pytest.raises(StringIterationError, match="max_string_iterations = 1"):
        solve(string_on_spring(fx, pretension=40.0), max_string_iterations=1)


def test_string_active_set_matches_brute_force():
    """Two nodes tied by a truss, each hung from two pretensioned strings (and weak springs that
    keep them restrained).  Of all 16 taut/slack choices exactly one is consistent (taut strings
    in tension, slack ones would be compressed); the active-set loop must find it, here by
    slackening s2 and s3 and then re-tightening s2."""
    angles = np.radians([38.1, 227.9, 137.0, 261.1])
    pretension = [13.08, 8.62, 17.35, 12.64]
    owner = ["O", "O", "Q", "Q"]

    def build(subset):
        frame = Frame()
        frame.add_node("O", 0.0, 0.0)
        frame.add_node("Q", 5.0, 3.0)
        for i, a in enumerate(angles):
            frame.add_node(f"P{i}", L * np.cos(a), L * np.sin(a), fix=("x", "y"))
            if subset[i]:
                frame.add_string(f"s{i}", owner[i], f"P{i}", SEC, MAT, pretension=pretension[i])
        for i, name in enumerate("abcd"):
            frame.add_spring(name, owner[i], f"P{i}", k=1.0)
        frame.add_truss("OQ", "O", "Q", SEC, MAT)
        frame.add_nodal_load("O", 33.5, 60.9)
        frame.add_nodal_load("Q", 19.1, -43.8)
        return frame

    def trial_forces(result, frame):
        forces = []
        for i, a in enumerate(angles):
            end = np.array([L * np.cos(a), L * np.sin(a)])
            start = np.array([frame.nodes[owner[i]].x, frame.nodes[owner[i]].y])
            e = (end - start) / np.linalg.norm(end - start)
            u = np.array(result.displacement(owner[i])[:2])
            forces.append(pretension[i] + MAT.E * SEC.A / np.linalg.norm(end - start) * -(e @ u))
        return forces

    consistent = []
    for subset in product([True, False], repeat=4):
        frame = build(subset)
        result = solve(frame)
        if all((t >= 0) == on for t, on in zip(trial_forces(result, frame), subset)):
            consistent.append((subset, result.displacement_array[:2]))
    assert len(consistent) == 1
    subset, u = consistent[0]
    result = solve(build((True,) * 4))
    assert [f"s{i}" for i in range(4) if not subset[i]] == result.slack_strings
    assert result.reactivated_strings == ["s2"] and result.iterations == 3
    assert np.allclose(result.displacement_array[:2], u, rtol=REL, atol=1e-12)


def test_spring_with_preload():
    k1, k2, preload = 200.0, 50.0, 12.0
    frame = Frame()
    frame.add_node("A", 0.0, 0.0, fix=("x", "y"))
    frame.add_node("B", 10.0, 0.0, fix=("y",))
    frame.add_node("C", 20.0, 0.0, fix=("x", "y"))
    frame.add_spring("k1", "A", "B", k=k1, preload=preload)
    frame.add_spring("k2", "B", "C", k=k2)
    result = solve(frame)
    assert close(result.displacement("B").ux, -preload / (k1 + k2))
    assert close(result.spring_forces["k1"], preload * k2 / (k1 + k2))
    assert close(result.spring_forces["k2"], preload * k2 / (k1 + k2))   # springs in series
    assert close(result.reaction("A").fx, -preload * k2 / (k1 + k2))    # the tensioned spring pulls A


def test_mechanisms_are_refused_with_the_node_named():
    rollers = Frame()
    rollers.add_node("A", 0.0, 0.0, fix=("y",))
    rollers.add_node("B", L, 0.0, fix=("y",))
    rollers.add_beam("AB", "A", "B", SEC, MAT)
    rollers.add_nodal_load("B", fy=1.0)
    with pytest.raises(MechanismError, match=r"node '[AB]' is free to move in x"):
        solve(rollers)

    four_bar = Frame()
    for name, x, y, fix in (("A", 0, 0, ("x", "y")), ("B", L, 0, ("x", "y")), ("C", L, L, ()), ("D", 0, L, ())):
        four_bar.add_node(name, x, y, fix=fix)
    for a, b in ("AD", "DC", "CB"):
        four_bar.add_truss(a + b, a, b, SEC, MAT)
    four_bar.add_nodal_load("C", fx=1.0)
    with pytest.raises(MechanismError, match=r"mechanism: node '[CD]' is free to move in x"):
        solve(four_bar)

    dangling = Frame()
    dangling.add_node("A", 0.0, 0.0, fix=("x", "y"))
    dangling.add_node("B", L, 0.0)
    dangling.add_node("C", L, L)
    dangling.add_truss("AB", "A", "B", SEC, MAT)
    with pytest.raises(MechanismError, match=r"node 'B' is free to move in y"):
        solve(dangling)
    dangling.fix("B", "y")
    with pytest.raises(MechanismError, match=r"node 'C' is free to move in x \(no element or support"):
        solve(dangling)


@pytest.mark.parametrize("call, message", [
    (lambda f: f.add_node("A", 0, 0), "node name 'A' is already used"),
    (lambda f: f.add_node("Z", float("nan"), 0), "x of node 'Z'"),
    (lambda f: f.add_beam("e", "A", "nope", SEC, MAT), "unknown node 'nope'"),
    (lambda f: f.add_beam("e", "A", "B", SEC, MAT, release="middle"), "release 'middle'"),
    (lambda f: f.add_beam("e", "A", "B", Section(A=-1.0, I=1.0), MAT), "section.A of 'e' = -1 must be > 0"),
    (lambda f: f.add_beam("e", "A", "B", SEC, MAT, theory="bernoulli"), "theory = 'bernoulli'"),
    (lambda f: f.add_spring("k", "A", "B", k=-3.0), "k of spring 'k' = -3 must be >= 0"),
    (lambda f: f.fix("A", "z"), "fixed DOF 'z'"),
    (lambda f: f.add_member_load("AB", at=2 * L, fy=1.0), "at = 120 of load on 'AB' must be in [0, 60]"),
    (lambda f: solve(f, refinement_steps=-1), "refinement_steps = -1 must be an integer in [0, 10]"),
    (lambda f: solve(f, equilibrium_tol=0.0), "equilibrium_tol = 0.0 must be a number > 0"),
    (lambda f: solve(f).member_forces("AB", [L + 1]), "station 61 on 'AB' must be in [0, 60]"),
    (lambda f: solve(f).member_forces("XY", [0.0]), "unknown element 'XY'"),
])
def test_bad_input_is_named(call, message):
    frame = cantilever("euler")
    with pytest.raises(FrameInputError, match=message.replace("(", r"\(").replace("[", r"\[")):
        call(frame)
