"""Cross-check against PyNite (independent 3D Euler-Bernoulli code) on 2D frames with releases.

PyNite is 3D: every node is restrained out of plane (DZ, RX, RY); Iy = Iz so the in-plane
bending inertia does not depend on PyNite's local-axis convention.  PyNite reports tension as
negative axial force.
"""

import numpy as np
import pytest
from frame_stand_ins import Material, Section

from linkfinger.fea import Frame
from linkfinger.fea.solver import solve

Pynite = pytest.importorskip("Pynite")

REL = 1e-6




MAT = Material(E=3200.0, nu=3200.0 / (2 * 1200.0) - 1)  # G = 1200 MPa
COLUMN = Section(A=64.0, I=341.3, depth=8.0)
GIRDER = Section(A=48.0, I=144.0, depth=8.0)


def build_both(nodes, members, nodal_loads, member_loads):
    """nodes: (name, x, y, fixed dofs); members: (name, a, b, section, kind, releases)."""
    ours = Frame(theory="euler")
    for name, x, y, fix in nodes:
        ours.add_node(name, x, y, fix=fix)
    for name, a, b, section, kind, release in members:
        if kind == "truss":
            ours.add_truss(name, a, b, section, MAT)
        else:
            ours.add_beam(name, a, b, section, MAT, release=release)
    for node, fx, fy, mz in nodal_loads:
        ours.add_nodal_load(node, fx=fx, fy=fy, mz=mz)
    for member, at, fx, fy in member_loads:
        ours.add_member_load(member, at=at, fx=fx, fy=fy)
    result = solve(ours)

    peer = Pynite.FEModel3D()
    peer.add_material("mat", MAT.E, MAT.G, 0.3, 0.0)
    for name, x, y, fix in nodes:
        peer.add_node(name, x, y, 0.0)
        # a joint that no member holds in rotation would make PyNite's matrix singular
        held_rz = "rz" in fix or name in result.inactive_rotations
        peer.def_support(name, "x" in fix, "y" in fix, True, True, True, held_rz)
    for name, a, b, section, kind, release in members:
        peer.add_section(name, section.A, section.I, section.I, 1.0e3)
        peer.add_member(name, a, b, "mat", name)
        truss = kind == "truss"
        peer.def_releases(name, Rzi=truss or "start" in release, Rzj=truss or "end" in release)
    for node, fx, fy, mz in nodal_loads:
        for direction, value in (("FX", fx), ("FY", fy), ("MZ", mz)):
            if value:
                peer.add_node_load(node, direction, value)
    for member, at, fx, fy in member_loads:
        for direction, value in (("FX", fx), ("FY", fy)):
            if value:
                peer.add_member_pt_load(member, direction, value, at)
    peer.analyze_linear(check_stability=False)
    return result, peer


def compare(result, peer, members):
    combo = "Combo 1"
    names = result.node_names
    ours_u = result.displacement_array
    theirs_u = np.array([[peer.nodes[n].DX[combo], peer.nodes[n].DY[combo], peer.nodes[n].RZ[combo]] for n in names])
    pinned = [names.index(n) for n in result.inactive_rotations]
    theirs_u[pinned, 2] = ours_u[pinned, 2] = 0.0     # the rotation of a pure pin is undefined
    for j in range(3):   # relative to the largest value of that kind (ux, uy, rz)
        scale = np.abs(theirs_u[:, j]).max()
        assert np.allclose(ours_u[:, j], theirs_u[:, j], rtol=REL, atol=REL * scale), f"dof {j}"
    supported = [n for n in names if n in result.reactions]
    ours_r = np.array([result.reactions[n] for n in supported])
    theirs_r = np.array([[peer.nodes[n].RxnFX[combo], peer.nodes[n].RxnFY[combo], peer.nodes[n].RxnMZ[combo]]
                         for n in supported])
    force_scale = np.abs(theirs_r[:, :2]).max()
    assert np.allclose(ours_r[:, :2], theirs_r[:, :2], rtol=REL, atol=REL * force_scale)
    assert np.allclose(ours_r[:, 2], theirs_r[:, 2], rtol=REL, atol=REL * max(np.abs(theirs_r[:, 2]).max(), 1.0))
    for name in members:     # PyNite: tension negative; compare at the member's start
        theirs = -peer.members[name].axial(0.0, combo)
        ours = result.end_forces[name].N_start
        assert ours == pytest.approx(theirs, rel=REL, abs=REL * force_scale)


def test_portal_with_pinned_girder():
    nodes = [("A", 0, 0, ("x", "y", "rz")), ("B", 0, 60, ()), ("C", 80, 60, ()), ("D", 80, 0, ("x", "y", "rz"))]
    members = [("AB", "A", "B", COLUMN, "beam", ()), ("BC", "B", "C", GIRDER, "beam", ("start", "end")),
               ("CD", "C", "D", COLUMN, "beam", ())]
    result, peer = build_both(nodes, members, [("B", 15.0, 0.0, 0.0), ("C", 0.0, -5.0, 120.0)],
                              [("BC", 30.0, 0.0, -40.0)])
    compare(result, peer, ["AB", "BC", "CD"])
    assert abs(result.end_forces["BC"].M_start) < 1e-9 and abs(result.end_forces["BC"].M_end) < 1e-9


def test_continuous_beam_with_internal_hinge():
    nodes = [("A", 0, 0, ("x", "y")), ("B", 50, 0, ("y",)), ("H", 75, 0, ()), ("C", 110, 0, ("y",)),
             ("D", 150, 0, ("y", "rz"))]
    members = [("AB", "A", "B", GIRDER, "beam", ()), ("BH", "B", "H", GIRDER, "beam", ("end",)),
               ("HC", "H", "C", GIRDER, "beam", ()), ("CD", "C", "D", GIRDER, "beam", ())]
    result, peer = build_both(nodes, members, [("H", 0.0, -10.0, 0.0), ("B", 0.0, 0.0, 60.0)],
                              [("AB", 20.0, 0.0, -30.0), ("HC", 10.0, 2.0, -12.0), ("CD", 33.0, 0.0, 8.0)])
    compare(result, peer, ["AB", "BH", "HC", "CD"])


def test_braced_frame_with_inclined_members_and_truss():
    nodes = [("A", 0, 0, ("x", "y")), ("B", 70, -10, ("y",)), ("C", 35, 40, ()), ("E", 95, 45, ()),
             ("F", 0, 40, ("x", "y", "rz"))]
    members = [("AC", "A", "C", COLUMN, "beam", ("start",)), ("BC", "B", "C", COLUMN, "beam", ()),
               ("CE", "C", "E", GIRDER, "beam", ()), ("FC", "F", "C", GIRDER, "beam", ("end",)),
               ("AB", "A", "B", GIRDER, "truss", ())]
    result, peer = build_both(nodes, members, [("E", 4.0, -9.0, -50.0), ("C", -6.0, 0.0, 0.0)],
                              [("BC", 20.0, 3.0, -7.0), ("AC", 41.0, 5.0, 0.0)])
    compare(result, peer, ["AC", "BC", "CE", "FC", "AB"])
