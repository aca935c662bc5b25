"""Tapered-beam fibre stresses (fea.tapered) against the flexure formula and a plane-stress P2 model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linkfinger.fea.continuum import EdgeClamp, EdgeTraction, IsotropicMaterial, mesh_polygon, solve_plane_stress
from linkfinger.fea.tapered import wedge_fibre_stresses

THICKNESS = 16.0


def flexure(y_top, y_bottom, N, M):
    d = y_top - y_bottom
    A, I = d * THICKNESS, THICKNESS * d**3 / 12
    return N / A - M * (d / 2) / I, N / A + M * (d / 2) / I


@pytest.mark.parametrize("spread", [0.0, 1e-7, 3e-5, 1e-3])
def test_parallel_and_nearly_parallel_faces_give_the_flexure_formula(spread):
    N, S, M = -150.0, -20.0, 340.0
    got = wedge_fibre_stresses(10.0, 6.0, spread, -6.0, 0.0, N, S, M, THICKNESS)
    top, bottom = flexure(6.0, -6.0, N, M)
    # the taper term is O(spread * S * d / M) relative
    tol = 2.0 * spread * abs(S) * 12.0 / abs(M) + 1e-9
    assert got.top == pytest.approx(top, rel=tol, abs=1e-12)
    assert got.bottom == pytest.approx(bottom, rel=tol, abs=1e-12)
    assert got.tapered is (spread >= 1e-6)


def test_mirror_image_swaps_the_faces():
    # reflecting y -> -y: top and bottom exchange, N and M keep their roles with M and S reversed
    a = wedge_fibre_stresses(12.0, 7.3, 0.1, -6.0, 0.0, 5.0, -20.0, -350.0, THICKNESS)
    b = wedge_fibre_stresses(12.0, 6.0, 0.0, -7.3, -0.1, 5.0, 20.0, 350.0, THICKNESS)
    assert a.top == pytest.approx(b.bottom, rel=1e-12)
    assert a.bottom == pytest.approx(b.top, rel=1e-12)


def test_apex_on_either_side_gives_the_same_stress():
    # the same physical wedge seen from the other end (x -> -x): N, M keep their sign, S flips
    a = wedge_fibre_stresses(20.0, 8.0, 0.1, -6.0, 0.0, -30.0, -20.0, -250.0, THICKNESS)
    b = wedge_fibre_stresses(-20.0, 8.0, -0.1, -6.0, 0.0, -30.0, 20.0, -250.0, THICKNESS)
    assert a.top == pytest.approx(b.top, rel=1e-12)
    assert a.bottom == pytest.approx(b.bottom, rel=1e-12)


@pytest.mark.parametrize("slope", [0.1, -0.1])
def test_tapered_cantilever_matches_plane_stress_fe(slope):
    """A cantilever 80 mm long with one inclined face, loaded at its end by 20 N: away from the
    clamp and the load the P2 surface stress is the wedge value, not the flexure formula's."""
    L, P = 80.0, 20.0

    def top(x):
        return 6.67 + slope * (x - 6.41)

    mesh = mesh_polygon(np.array([[0, -6], [L, -6], [L, top(L)], [0, top(0)]]), [], h=0.4)
    depth_end = top(L) + 6.0
    result = solve_plane_stress(mesh, IsotropicMaterial(3500.0, 0.36), THICKNESS,
                                [EdgeClamp(lambda x: x[0] < 1e-6)],
                                [EdgeTraction(lambda x: x[0] > L - 1e-6, (0.0, -P / (depth_end * THICKNESS)))])
    worst_flexure = worst_wedge = 0.0
    for x in (30.0, 40.0, 50.0):
        yt = top(x)
        # material at x' < x from x' > x: shear S = -20 N (the load is -y), sagging moment
        M = -P * (L - x)  # about mid-depth: the end load acts along the vertical line x = L
        wedge = wedge_fibre_stresses(x, yt, slope, -6.0, 0.0, 0.0, -P, M, THICKNESS)
        fe = result.stress_at(np.array([[x, x], [yt - 1e-3, -6.0 + 1e-3]]))
        fe_top = float(fe[0, 0] * (1 + slope**2))  # sigma_xx -> stress along the inclined face
        fe_bottom = float(fe[0, 1])
        assert fe_top == pytest.approx(wedge.top, rel=0.01)
        assert fe_bottom == pytest.approx(wedge.bottom, rel=0.01)
        worst_wedge = max(worst_wedge, abs(fe_top / wedge.top - 1), abs(fe_bottom / wedge.bottom - 1))
        f_top, f_bottom = flexure(yt, -6.0, 0.0, M)
        worst_flexure = max(worst_flexure, abs(fe_top / f_top - 1), abs(fe_bottom / f_bottom - 1))
    assert worst_flexure > 3.0 * worst_wedge  # the flexure formula really misses the taper term


def test_bad_arguments_name_the_parameter():
    with pytest.raises(ValueError, match="y_top"):
        wedge_fibre_stresses(0.0, -7.0, 0.0, -6.0, 0.0, 0.0, 0.0, 1.0, THICKNESS)
    with pytest.raises(ValueError, match="thickness"):
        wedge_fibre_stresses(0.0, 6.0, 0.0, -6.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        wedge_fibre_stresses(0.0, 6.0, math.nan, -6.0, 0.0, 0.0, 0.0, 1.0, THICKNESS)
