"""Large frames solve exactly however they are meshed, and a real mechanism is still named.

Closed forms: Castigliano on a quarter-circle cantilever (bending, axial and shear energy) and
P L^3 / 3EI + P L / kGA on a straight one.  The arc's 33,334 straight elements are a polygon,
O(dtheta^2) ~ 5e-10 off the true arc (measured: the error drops 100-fold per 10-fold refinement),
so 1e-8 checks the solver, not the discretisation.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
from frame_stand_ins import Material, Section

from linkfinger.fea import Frame, MechanismError
from linkfinger.fea.batch import solve_batch
from linkfinger.fea.solver import solve

SEC = Section(A=100.0, I=1e4 / 12)          # 10 x 10 mm
MAT = Material(E=3500.0, nu=0.35)
EA, EI, KGA = MAT.E * SEC.A, MAT.E * SEC.I, SEC.kappa * MAT.G * SEC.A
R, P = 100.0, 10.0
ARC_ELEMENTS = 33_334                        # 33,335 nodes: 100,005 DOF


def quarter_circle(elements, theory="timoshenko", sections=None):
    """Clamped at (R, 0), tip at (0, R), tip load P downwards (-y); centre at the origin."""
    frame = Frame(theory=theory)
    angle = np.linspace(0.0, math.pi / 2, elements + 1)
    names = ["root"] + [f"n{i}" for i in range(1, elements)] + ["tip"]
    frame.add_nodes(names, R * np.cos(angle), R * np.sin(angle))
    frame.fix("root")
    frame.add_beams([f"e{i}" for i in range(elements)], names[:-1], names[1:], sections or SEC, MAT)
    frame.add_nodal_load("tip", fy=-P)
    return frame


def arc_closed_form(timoshenko=True):
    """Tip (ux, uy, rz) of the quarter circle from Castigliano: M = P R cos(phi), N = -P cos(phi),
    V = -P sin(phi) at the section at angle phi from the clamp."""
    shear = 1.0 / KGA if timoshenko else 0.0
    ux = P * R / 2 * (-R**2 / EI + 1 / EA - shear)
    uy = -P * R * math.pi / 4 * (R**2 / EI + 1 / EA + shear)
    return np.array([ux, uy, P * R**2 / EI])


@pytest.fixture(scope="module")
def arc():
    return quarter_circle(ARC_ELEMENTS)


def test_hundred_thousand_dof_arc_matches_castigliano(arc):
    result = solve(arc)
    assert result.condensed_chains == 1
    tip = np.array(result.displacement("tip"))
    exact = arc_closed_form()
    np.testing.assert_allclose(tip, exact, rtol=1e-8)
    # the interior is recovered exactly too: statics of the tip load at the cut 30 deg from the
    # clamp (M = P x_lever, N and V the load's components along and across the element's chord)
    i = ARC_ELEMENTS // 3
    forces = result.end_forces[f"e{i}"]
    phi, mid = math.pi / 2 * i / ARC_ELEMENTS, math.pi / 2 * (i + 0.5) / ARC_ELEMENTS
    assert forces.M_start == pytest.approx(P * R * math.cos(phi), rel=1e-9)
    assert forces.N_start == pytest.approx(-P * math.cos(mid), rel=1e-9)
    assert forces.V_start == pytest.approx(-P * math.sin(mid), rel=1e-9)
    # ux there by the unit-load method: a unit x load at the node bends the arc between it and
    # the clamp with m = -R (sin phi - sin psi), n = -sin psi, v = cos psi
    ux = P * R * math.sin(phi) ** 2 / 2 * (-R**2 / EI + 1 / EA - 1 / KGA)
    assert result.displacement(f"n{i}").ux == pytest.approx(ux, rel=1e-8)
    assert result.equilibrium.relative < 1e-12


def test_hundred_thousand_dof_arc_without_condensation(arc):
    """Every element in the solved system: the iteration on the element equations gives the
    same tip (a check of the condensation) and the closed form."""
    result = solve(arc, condense_chains=False, estimate_condition=False)
    assert result.condensed_chains == 0
    tip = np.array(result.displacement("tip"))
    np.testing.assert_allclose(tip, arc_closed_form(), rtol=1e-8)
    condensed = solve(arc)
    np.testing.assert_allclose(result.displacement_array, condensed.displacement_array, rtol=1e-9,
                               atol=1e-9 * np.abs(condensed.displacement_array).max())
    np.testing.assert_allclose(result.beam_end_local, condensed.beam_end_local, rtol=1e-8, atol=1e-8 * P * R)


def test_polygon_error_falls_with_the_square_of_the_element_angle():
    """The 1e-8 above is not luck: the polygon's own error is measured at two meshes."""
    coarse = abs(solve(quarter_circle(1000)).displacement("tip").uy / arc_closed_form()[1] - 1)
    fine = abs(solve(quarter_circle(10_000)).displacement("tip").uy / arc_closed_form()[1] - 1)
    assert 3e-7 < coarse < 1e-6
    assert coarse / fine == pytest.approx(100.0, rel=0.01)


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_straight_cantilever_of_33334_elements_without_condensation(theory):
    """Today's false refusal (cond ~ N^4 on the assembled matrix): now solved to round-off."""
    L, n = 100.0, 33_334
    frame = Frame(theory=theory)
    frame.add_node("root", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("tip", L, 0.0)
    frame.add_beam_chain("beam", "root", "tip", n, SEC, MAT)
    frame.add_nodal_load("tip", fy=-P)
    result = solve(frame, condense_chains=False, estimate_condition=False)
    exact = -P * L**3 / (3 * EI) - (P * L / KGA if theory == "timoshenko" else 0.0)
    assert result.displacement("tip").uy == pytest.approx(exact, rel=1e-8)
    x = L * (n // 2) / n
    mid = -P * x**2 * (3 * L - x) / (6 * EI) - (P * x / KGA if theory == "timoshenko" else 0.0)
    assert result.displacement(f"beam#{n // 2}").uy == pytest.approx(mid, rel=1e-8)
    # the reaction is the first element's force at the converged iterate (measured: 2e-10 off)
    assert result.reaction("root").mz == pytest.approx(P * L, rel=1e-8)
    assert result.reaction("root").fy == pytest.approx(P, rel=1e-8)


def test_fine_mesh_mechanism_is_named_whatever_the_conditioning():
    """A 10^5-DOF beam on two rollers can slide in x: named, not mistaken for ill-conditioning
    (and a clamped one of the same mesh is not refused, above)."""
    frame = Frame(theory="euler")
    frame.add_node("A", 0.0, 0.0, fix=("y",))
    frame.add_node("B", 100.0, 0.0, fix=("y",))
    frame.add_beam_chain("beam", "A", "B", 33_334, SEC, MAT)
    frame.add_nodal_load("beam#100", fy=-1.0)
    for condense in (True, False):
        with pytest.raises(MechanismError, match=r"mechanism: node '[AB]' is free to move in x"):
            solve(frame, condense_chains=condense)


def test_fine_mesh_pin_mechanism_names_the_free_end():
    """A fine beam hinged at one end only turns about the pin: its far end moves in y."""
    frame = Frame(theory="euler")
    frame.add_node("A", 0.0, 0.0, fix=("x", "y"))
    frame.add_node("B", 100.0, 0.0)
    frame.add_beam_chain("beam", "A", "B", 20_000, SEC, MAT)
    frame.add_nodal_load("B", fy=-1.0)
    with pytest.raises(MechanismError, match=r"mechanism: node 'B' is free to move in y"):
        solve(frame, condense_chains=False)


def _stepped_curved_frame(condense_is_possible=True):
    """A portal: two curved, stepped Timoshenko legs (sections vary element by element) clamped
    at the ground, joined by a girder pinned at one end; loads only at the joints."""
    frame = Frame(theory="timoshenko")
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("D", 120.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", 10.0, 80.0)
    frame.add_node("C", 110.0, 80.0)
    for leg, (start, end, bulge) in {"L": ("A", "B", -15.0), "Rt": ("D", "C", 15.0)}.items():
        n = 40
        t = np.linspace(0.0, 1.0, n + 1)[1:-1]
        a = np.array([frame.nodes[start].x, frame.nodes[start].y])
        b = np.array([frame.nodes[end].x, frame.nodes[end].y])
        pts = a + np.outer(t, b - a) + np.outer(np.sin(math.pi * t), [bulge, 0.0])
        names = [start] + [f"{leg}#{i}" for i in range(1, n)] + [end]
        frame.add_nodes(names[1:-1], pts[:, 0], pts[:, 1])
        sections = [Section(A=60.0 + 30.0 * s, I=500.0 + 700.0 * s) for s in np.linspace(1.0, 0.0, n)]
        frame.add_beams([f"{leg}.{i}" for i in range(n)], names[:-1], names[1:], sections, MAT)
    frame.add_beam_chain("G", "B", "C", 25, SEC, MAT)
    name = "G.24"
    frame.members[name] = replace(frame.members[name], release=("end",))
    frame.add_nodal_load("B", fx=40.0, fy=-15.0, mz=200.0)
    frame.add_nodal_load("C", fy=-30.0)
    return frame


def test_curved_stepped_chains_condense_to_the_uncondensed_answer():
    frame = _stepped_curved_frame()
    condensed, plain = solve(frame), solve(frame, condense_chains=False)
    assert condensed.condensed_chains == 3 and plain.condensed_chains == 0
    scale = np.abs(plain.displacement_array[:, :2]).max()
    np.testing.assert_allclose(condensed.displacement_array, plain.displacement_array, rtol=1e-10, atol=1e-12 * scale)
    np.testing.assert_allclose(condensed.reaction_array, plain.reaction_array, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(condensed.beam_end_local, plain.beam_end_local, rtol=1e-9, atol=1e-8)
    assert abs(condensed.end_forces["G.24"].M_end) < 1e-9


def test_batch_of_curved_poses_matches_single_solves():
    """Poses that bend the legs differently: each pose's condensed chains equal its own solve."""
    frame = _stepped_curved_frame()
    xy0 = np.array([[n.x, n.y] for n in frame.nodes.values()])
    rng = np.random.default_rng(7)
    poses = xy0[None] + rng.uniform(-1.0, 1.0, (4,) + xy0.shape) * np.array([1.0, 0.5])
    poses[:, :2] = xy0[:2]
    batch = solve_batch(frame, poses)
    for p in range(len(poses)):
        single = Frame(theory="timoshenko")
        single.nodes.update({name: replace(node, x=poses[p, i, 0], y=poses[p, i, 1])
                             for i, (name, node) in enumerate(frame.nodes.items())})
        single.members.update(frame.members)
        single.nodal_loads.extend(frame.nodal_loads)
        one = solve(single)
        np.testing.assert_allclose(batch.displacements[p], one.displacement_array, rtol=1e-10,
                                   atol=1e-12 * np.abs(one.displacement_array).max())
        np.testing.assert_allclose(batch.beam_end_local[p], one.beam_end_local, rtol=1e-9, atol=1e-8)


def test_arch_against_pynite():
    """A second code on a curved member: a two-hinged semicircular arch of 60 Euler elements."""
    Pynite = pytest.importorskip("Pynite")
    n = 60
    angle = np.linspace(math.pi, 0.0, n + 1)
    frame = Frame(theory="euler")
    names = [f"a{i}" for i in range(n + 1)]
    frame.add_nodes(names, 50.0 * np.cos(angle), 50.0 * np.sin(angle))
    frame.fix("a0", "x", "y")
    frame.fix(f"a{n}", "x", "y")
    frame.add_beams([f"e{i}" for i in range(n)], names[:-1], names[1:], SEC, MAT)
    frame.add_nodal_load(f"a{n // 3}", fx=5.0, fy=-20.0)
    ours = solve(frame)
    assert ours.condensed_chains == 2
    peer = Pynite.FEModel3D()
    peer.add_material("m", MAT.E, MAT.G, 0.3, 0.0)
    peer.add_section("s", SEC.A, SEC.I, SEC.I, 1e3)
    for name, node in frame.nodes.items():
        peer.add_node(name, node.x, node.y, 0.0)
        peer.def_support(name, "x" in node.fixed, "y" in node.fixed, True, True, True, False)
    for name, m in frame.members.items():
        peer.add_member(name, m.start, m.end, "m", "s")
    peer.add_node_load(f"a{n // 3}", "FX", 5.0)
    peer.add_node_load(f"a{n // 3}", "FY", -20.0)
    peer.analyze_linear(check_stability=False)
    theirs = np.array([[peer.nodes[k].DX["Combo 1"], peer.nodes[k].DY["Combo 1"], peer.nodes[k].RZ["Combo 1"]]
                       for k in names])
    np.testing.assert_allclose(ours.displacement_array, theirs, rtol=1e-6, atol=1e-6 * np.abs(theirs).max())


def test_ring_hanging_from_one_node_condenses():
    """A closed loop of beams whose only junction is one node is a chain from that node to
    itself: it moves rigidly with the node and carries nothing (no loads on it)."""
    frame = Frame(theory="euler")
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", 50.0, 0.0)
    frame.add_beam_chain("AB", "A", "B", 5, SEC, MAT)
    angle = np.linspace(0.0, 2 * math.pi, 13)[1:-1]
    ring = [f"r{i}" for i in range(angle.size)]
    frame.add_nodes(ring, 50.0 + 10.0 * np.sin(angle), 10.0 - 10.0 * np.cos(angle))
    frame.add_beams([f"ring{i}" for i in range(angle.size + 1)], ["B", *ring], [*ring, "B"], SEC, MAT)
    frame.add_nodal_load("B", fy=-P, mz=30.0)
    condensed, plain = solve(frame), solve(frame, condense_chains=False)
    assert condensed.condensed_chains == 2
    np.testing.assert_allclose(condensed.displacement_array, plain.displacement_array, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(condensed.beam_end_local, plain.beam_end_local, rtol=1e-9, atol=1e-9)
    assert np.abs(condensed.beam_end_local[5:]).max() < 1e-9           # the ring carries nothing
    tip = -P * 50.0**3 / (3 * EI) + 30.0 * 50.0**2 / (2 * EI)
    assert condensed.displacement("B").uy == pytest.approx(tip, rel=1e-10)


def _pratt(bays, drop_diagonal=None):
    """A pin-jointed Pratt truss of ``bays`` 10 mm bays, pinned at the left, on a roller at the
    right, loaded at midspan: 2 (bays + 1) nodes, so the kinematic test takes its sparse path."""
    frame = Frame()
    names = [f"{row}{i}" for i in range(bays + 1) for row in "bt"]
    frame.add_nodes(names, [10.0 * i for i in range(bays + 1) for _ in "bt"],
                    [0.0 if row == "b" else 10.0 for i in range(bays + 1) for row in "bt"])
    frame.fix("b0", "x", "y")
    frame.fix(f"b{bays}", "y")
    for i in range(bays + 1):
        frame.add_truss(f"v{i}", f"b{i}", f"t{i}", SEC, MAT)
    for i in range(bays):
        frame.add_truss(f"bot{i}", f"b{i}", f"b{i + 1}", SEC, MAT)
        frame.add_truss(f"top{i}", f"t{i}", f"t{i + 1}", SEC, MAT)
        if i != drop_diagonal:
            a, b = (f"b{i}", f"t{i + 1}") if i < bays // 2 else (f"t{i}", f"b{i + 1}")
            frame.add_truss(f"d{i}", a, b, SEC, MAT)
    frame.add_nodal_load(f"b{bays // 2}", fy=-P)
    return frame


def test_large_truss_is_solved_and_its_mechanism_named():
    """400 bays (1,604 DOF, no beams, so nothing condenses): the midspan force in a bottom chord
    bar is the statically determinate M / h; without one diagonal the bay shears (a mechanism)."""
    bays = 400
    result = solve(_pratt(bays), estimate_condition=False)
    moment = P / 2 * (10.0 * bays / 2)
    assert result.truss_forces[f"bot{bays // 2}"] == pytest.approx(moment / 10.0, rel=1e-9)
    with pytest.raises(MechanismError, match=r"mechanism: node '[bt]\d+' is free to move in [xy]"):
        solve(_pratt(bays, drop_diagonal=100))
