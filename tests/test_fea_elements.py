"""The deformation (cantilever) form of the frame elements against the classic stiffness form.

fea.elements keeps the textbook local 6x6 Timoshenko stiffness, its static condensation for a
moment release and the consistent point loads from the exact shape functions; the solver works
in the deformation form (k = C^-1 at the end b with a clamped, B = [-G, I]).  Both must give the
same element to round-off, for any orientation, theory, release and load position.
"""

import numpy as np
import pytest
from frame_stand_ins import Material, Section

from linkfinger.fea import Frame
from linkfinger.fea import elements as el
from linkfinger.fea.frame.chains import ChainElements, ChainTopology
from linkfinger.fea.frame.members import FlexuralElements

RNG = np.random.default_rng(11)
N = 40
EA = RNG.uniform(1e4, 1e6, N)
EI = RNG.uniform(1e4, 1e7, N)
KGA = np.where(RNG.random(N) < 0.3, np.inf, RNG.uniform(1e4, 1e6, N))
L = RNG.uniform(2.0, 80.0, N)
ANGLE = RNG.uniform(-np.pi, np.pi, N)
C, S = np.cos(ANGLE), np.sin(ANGLE)


def classic_global(release=None):
    phi = el.shear_parameter(EI, KGA, L)
    k = el.beam_local_stiffness(EA, EI, L, phi)
    if release is not None:
        f = np.zeros((N, 6))
        el.condense_dof(k, f, release[:, 0], el.START_ROTATION)
        el.condense_dof(k, f, release[:, 1], el.END_ROTATION)
    t = el.rotation_blocks(C, S)
    return np.einsum("nji,njk,nkl->nil", t, k, t)


def close(a, b):
    """Equal to 1e-11 of each matrix's largest entry (entries span 10 orders of magnitude)."""
    scale = np.abs(b).max(axis=(-2, -1), keepdims=True)
    error = np.abs(a - b) / scale
    assert error.max() < 1e-11, f"largest relative difference {error.max():.2e} (element {error.argmax() // 36})"


def test_cantilever_stiffness_is_the_exact_timoshenko_element():
    k = el.rotate_sym(el.stiffness_local(EA, EI, KGA, L), C, S)
    close(el.deformation_matrix(k, L * C, L * S), classic_global())
    flexibility = el.rotate_sym(el.cantilever_local(EA, EI, KGA, L), C, S)
    close(flexibility @ k, np.broadcast_to(np.eye(3), (N, 3, 3)))


@pytest.mark.parametrize("pattern", ["start", "end", "both"])
def test_release_projection_is_static_condensation(pattern):
    release = np.zeros((N, 2), dtype=bool)
    release[:, 0] = pattern in ("start", "both")
    release[:, 1] = pattern in ("end", "both")
    k = el.rotate_sym(el.stiffness_local(EA, EI, KGA, L), C, S)
    k_rel, _, _ = el.release_projection(k, L * C, L * S, release)
    close(el.deformation_matrix(k_rel, L * C, L * S), classic_global(release))


@pytest.mark.parametrize("release", [(), ("start",), ("end",)])
def test_member_load_equivalents_match_the_shape_functions(release):
    """A point load (force and couple) anywhere on an inclined beam: the deformation form's nodal
    loads equal the consistent loads of the exact shape functions (condensed at a release)."""
    sec, mat = Section(A=50.0, I=400.0), Material(E=3000.0)
    for theory in ("euler", "timoshenko"):
        frame = Frame(theory=theory)
        frame.add_node("A", 1.0, 2.0)
        frame.add_node("B", 1.0 + 40.0 * np.cos(0.7), 2.0 + 40.0 * np.sin(0.7))
        frame.add_beam("AB", "A", "B", sec, mat, release=release)
        at = 13.0
        frame.add_member_load("AB", at=at, fx=3.0, fy=-7.0, mz=25.0, axes="local")
        cf = frame.compile()
        topo = ChainTopology(2, cf.beam_nodes, cf.axial_nodes, cf.fixed, np.zeros(2, bool), np.ones(1, bool),
                             cf.beam_release, True)
        ours = FlexuralElements(cf, cf.xy[None], topo).equivalent_loads()[0, 0]
        length = 40.0
        phi = el.shear_parameter(cf.beam_EI, cf.beam_kGA, np.array([length]))
        f = el.point_load_equivalent(np.array([at]), np.array([length]), phi, np.array([3.0]), np.array([-7.0]),
                                     np.array([25.0]))
        k = el.beam_local_stiffness(cf.beam_EA, cf.beam_EI, np.array([length]), phi)
        el.condense_dof(k, f, np.array(["start" in release]), el.START_ROTATION)
        el.condense_dof(k, f, np.array(["end" in release]), el.END_ROTATION)
        t = el.rotation_blocks(np.array([np.cos(0.7)]), np.array([np.sin(0.7)]))
        expected = (t[0].T @ f[0])
        np.testing.assert_allclose(ours, expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())


def test_straight_uniform_chain_sums_to_the_one_element_stiffness():
    """Flexibility form: 1000 equal elements on a line are exactly one element of their length."""
    n, length, angle = 1000, 75.0, 0.4
    frame = Frame(theory="timoshenko")
    frame.add_node("a", 0.0, 0.0)
    frame.add_node("b", length * np.cos(angle), length * np.sin(angle))
    frame.add_beam_chain("m", "a", "b", n, Section(A=30.0, I=90.0), Material(E=2500.0))
    cf = frame.compile()
    nodes = len(cf.node_names)
    topo = ChainTopology(nodes, cf.beam_nodes, cf.axial_nodes, cf.fixed, np.zeros(nodes, bool), np.zeros(n, bool),
                         cf.beam_release, True)
    assert topo.count == 1
    d = cf.xy[cf.beam_nodes[:, 1]] - cf.xy[cf.beam_nodes[:, 0]]
    Lb = np.hypot(d[:, 0], d[:, 1])[None]
    chain = ChainElements(topo, cf.xy[None], cf, Lb, (d[:, 0] / Lb[0])[None], (d[:, 1] / Lb[0])[None])
    one = el.rotate_sym(el.stiffness_local(cf.beam_EA[:1], cf.beam_EI[:1], cf.beam_kGA[:1], np.array([length])),
                        np.array([np.cos(angle)]), np.array([np.sin(angle)]))
    np.testing.assert_allclose(chain.k[0], one, rtol=1e-11, atol=1e-11 * np.abs(one).max())
