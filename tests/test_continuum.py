"""Continuum FEA (fea.continuum) against closed-form solutions and scikit-fem's stock forms."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh
from scipy.integrate import quad
from skfem import Basis, ElementTetP2, ElementTriP2, ElementVector, MeshTet, asm
from skfem.models.elasticity import lame_parameters, linear_elasticity, plane_stress

from linkfinger.fea.continuum import (
    BearingLoad,
    Circle,
    CylinderBearingLoad,
    EdgeClamp,
    EdgeTraction,
    FaceClamp,
    FaceForce,
    IsotropicMaterial,
    PinnedHole,
    PointSupport,
    Refinement,
    boundary2d,
    load_surface,
    mesh_polygon,
    solve_plane_stress,
    solve_solid,
    tetrahedralize_surface,
)
from linkfinger.fea.continuum.assembly import assemble_stiffness
from linkfinger.fea.continuum.base import p2_basis

p2_basis_2d = p2_basis_3d = p2_basis  # one P2 basis for triangles and tetrahedra

PLA = IsotropicMaterial(E=3500.0, nu=0.36)


def convergence_ratio(f: np.ndarray) -> float:
    """R = (f3 - f2) / (f2 - f1) for the three finest levels: 0 < R < 1 converges, R > 1 diverges."""
    return float((f[-1] - f[-2]) / (f[-2] - f[-3]))


# --- assembly and material -------------------------------------------------------------


def test_einsum_stiffness_matches_stock_scikit_fem_2d_and_3d():
    tri = mesh_polygon([(0, 0), (6, 0), (6, 2), (0, 2)], [Circle((3, 1), 0.5)], h=0.7)
    K = assemble_stiffness(p2_basis_2d(tri), PLA.plane_stress_matrix())
    stock = asm(linear_elasticity(*plane_stress(PLA.E, PLA.nu)),
                Basis(tri, ElementVector(ElementTriP2()), intorder=2))
    assert abs(K - stock).max() <= 1e-10 * abs(stock).max()

    tet = MeshTet.init_tensor(np.linspace(0, 4, 4), np.linspace(0, 1, 3), np.linspace(0, 1, 3))
    K3 = assemble_stiffness(p2_basis_3d(tet), PLA.solid_matrix())
    stock3 = asm(linear_elasticity(*lame_parameters(PLA.E, PLA.nu)),
                 Basis(tet, ElementVector(ElementTetP2()), intorder=2))
    assert abs(K3 - stock3).max() <= 1e-10 * abs(stock3).max()


def test_element_stresses_from_the_displacement_gradient_equal_the_strain_displacement_route():
    """The recovery forms the strains from the displacement gradient (never B, 120 MB at the 3D
    study's finest level): the same stresses as B u_e, then D, for a random field on P2 triangles
    and tetrahedra, at the dofs and at the quadrature points."""
    from skfem import CellBasis, MeshTri

    from linkfinger.fea.continuum.assembly import shape_gradients, strain_displacement, vector_element_dofs
    from linkfinger.fea.continuum.recovery import element_nodal_stress, quadrature_stress

    rng = np.random.default_rng(7)
    for mesh, D in ((MeshTri.init_tensor(np.linspace(0, 3, 5), np.linspace(0, 1, 3)), PLA.plane_stress_matrix()),
                    (MeshTet.init_tensor(np.linspace(0, 2, 3), np.linspace(0, 1, 3), np.linspace(0, 1, 2)),
                     PLA.solid_matrix())):
        basis = p2_basis(mesh)
        u = rng.standard_normal(mesh.dim() * basis.N)
        ref = basis.elem.doflocs.T
        at_dofs = CellBasis(mesh, basis.elem, quadrature=(ref, np.ones(ref.shape[1])))
        dphi = np.array([at_dofs.basis[a][0].grad for a in range(at_dofs.Nbfun)])
        by_b = np.einsum("st,tjeq,je->sqe", D, strain_displacement(dphi), u[vector_element_dofs(at_dofs)])
        nodal = element_nodal_stress(basis, u, D)
        assert nodal.shape == by_b.shape and np.allclose(nodal, by_b, rtol=0, atol=1e-12 * abs(by_b).max())
        by_b_q = np.einsum("st,tjeq,je->seq", D, strain_displacement(shape_gradients(basis)),
                           u[vector_element_dofs(basis)])
        _, quad_stress = quadrature_stress(basis, u, D)
        assert np.allclose(quad_stress, by_b_q, rtol=0, atol=1e-12 * abs(by_b_q).max())


@pytest.mark.parametrize(
    "call, fragment",
    [
        (lambda: IsotropicMaterial(3500, 0.5), "nu=0.5"),
        (lambda: IsotropicMaterial(-1, 0.3), "E=-1"),
        (lambda: mesh_polygon([(0, 0), (1, 0), (1, 1)], h=0.0), "h=0.0"),
        (lambda: mesh_polygon([(0, 0), (1, 1), (1, 0), (0, 1)], h=0.2), "valid polygon"),
        (lambda: Circle((0, 0), -1.0), "radius=-1.0"),
        (lambda: BearingLoad((0, 0), 1.0, float("nan"), 0.0), "force=nan"),
    ],
)
def test_bad_input_raises_clear_error(call, fragment):
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(")):
        call()


def test_model_errors_name_the_problem():
    m = mesh_polygon([(0, 0), (10, 0), (10, 2), (0, 2)], h=1.0)
    clamp = EdgeClamp(lambda x: x[0] < 1e-9)
    load = EdgeTraction(lambda x: x[0] > 10 - 1e-9, (0, -1.0))
    with pytest.raises(ValueError, match="matched no boundary edge"):
        solve_plane_stress(m, PLA, 1.0, [clamp], [EdgeTraction(lambda x: x[0] > 99, (0, 1))])
    with pytest.raises(ValueError, match="thickness=0"):
        solve_plane_stress(m, PLA, 0.0, [clamp], [load])
    with pytest.raises(RuntimeError, match="mechanism"):
        solve_plane_stress(m, PLA, 1.0, [EdgeClamp(lambda x: x[0] < 1e-9, (0,))], [load])
    r = solve_plane_stress(m, PLA, 1.0, [clamp], [load])
    with pytest.raises(ValueError, match="outside the mesh"):
        r.stress_at(np.array([[20.0], [1.0]]))


# --- meshing --------------------------------------------------------------------------


def test_mesh_polygon_area_and_sizes():
    r, h, h_local = 2.0, 2.0, 0.25
    m = mesh_polygon([(0, 0), (20, 0), (20, 10), (0, 10)], [Circle((10, 5), r)], h=h,
                     refinements=[Refinement((10, 5), r + 0.5, h_local)])
    e1, e2 = m.p[:, m.t[1]] - m.p[:, m.t[0]], m.p[:, m.t[2]] - m.p[:, m.t[0]]
    area = 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0]).sum()
    n_wall = np.sum(np.abs(np.hypot(m.p[0] - 10, m.p[1] - 5) - r) < 1e-9)
    polygon_hole = 0.5 * n_wall * r * r * math.sin(2 * math.pi / n_wall)  # inscribed n-gon
    assert area == pytest.approx(200 - polygon_hole, rel=1e-9)
    assert n_wall >= 2 * math.pi * r / h_local
    edges = np.linalg.norm(m.p[:, m.facets[0]] - m.p[:, m.facets[1]], axis=0)
    mid = m.p[:, m.facets].mean(axis=1)
    near = np.hypot(mid[0] - 10, mid[1] - 5) < r + 0.5
    assert edges.max() < 1.5 * h and edges[near].max() < 1.5 * h_local


def test_tetrahedralize_rejects_open_surface():
    box = trimesh.creation.box(extents=(4, 2, 2))
    with pytest.raises(ValueError, match="watertight"):
        tetrahedralize_surface(box.vertices, box.faces[:-1], 1.0)


def test_uniform_tension_patch_is_exact_at_quadrature_points():
    m = mesh_polygon([(0, 0), (7, 0), (7, 3), (0, 3)], h=0.9)
    s0 = 5.0
    r = solve_plane_stress(
        m, PLA, 2.0, [EdgeClamp(lambda x: x[0] < 1e-9, (0,)), PointSupport((0, 0), (1,))],
        [EdgeTraction(lambda x: x[0] > 7 - 1e-9, (s0, 0))],
    )
    _, vm = r.quadrature_von_mises()
    assert np.allclose(vm, s0, rtol=1e-8)
    assert r.displacement[:, 0].max() == pytest.approx(s0 * 7 / PLA.E, rel=1e-8)
    assert r.displacement[:, 1].min() == pytest.approx(-PLA.nu * s0 * 3 / PLA.E, rel=1e-8)


# --- bearing pressure -----------------------------------------------------------------


def test_bearing_p0_formula_integrates_to_force():
    F, d, t = 137.0, 3.2, 2.5
    p0 = boundary2d.bearing_peak_pressure(F, d / 2, t)
    assert p0 == pytest.approx(4 * F / (math.pi * d * t), rel=1e-14)
    along = quad(lambda phi: p0 * math.cos(phi) * math.cos(phi) * (d / 2) * t, -math.pi / 2, math.pi / 2)[0]
    across = quad(lambda phi: p0 * math.cos(phi) * math.sin(phi) * (d / 2) * t, -math.pi / 2, math.pi / 2)[0]
    assert along == pytest.approx(F, rel=1e-9)
    assert abs(across) < 1e-9 * F


@pytest.mark.parametrize("direction_deg", [0.0, 37.0, 90.0, 200.0])
def test_bearing_load_vector_resultant_equals_force(direction_deg):
    F, r, t = 50.0, 2.0, 3.0
    m = mesh_polygon([(-8, -8), (8, -8), (8, 8), (-8, 8)], [Circle((0.0, 0.0), r)], h=1.5)
    f = boundary2d.bearing_load(p2_basis_2d(m), (0.0, 0.0), r, F, math.radians(direction_deg), t)
    d = np.array([math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg))])
    resultant = np.array([f[0::2].sum(), f[1::2].sum()])
    assert resultant @ d == pytest.approx(F, rel=1e-6)
    assert abs(resultant @ np.array([-d[1], d[0]])) < 1e-6 * F
    # only the wall half facing the load is pushed (nodes of edges straddling the
    # contact limit may lie up to one edge length beyond it)
    basis = p2_basis_2d(m)
    edges = boundary2d.hole_edges(basis, (0, 0), r)
    edge_length = np.linalg.norm(np.diff(m.p[:, m.facets[:, edges]], axis=1), axis=0).max()
    wall = boundary2d.edge_scalar_dofs(basis, edges).ravel()
    xy = basis.doflocs[:, wall]
    fw = np.column_stack([f[2 * wall], f[2 * wall + 1]])
    loaded = np.abs(fw).sum(axis=1) > 1e-12
    assert np.all(xy[:, loaded].T @ d > -edge_length)
    assert np.any(xy[:, ~loaded].T @ d < -edge_length)


# --- plane stress ---------------------------------------------------------------------


def _lug_outline(R=10.0, x_hole=20.0):
    th = np.linspace(-np.pi / 2, np.pi / 2, 61)
    return np.vstack([[(0, -R)], np.column_stack([x_hole + R * np.cos(th), R * np.sin(th)]), [(0, R)]])


def test_plate_with_hole_kt_matches_kirsch_and_heywood():
    W, L, d, s0 = 100.0, 200.0, 10.0, 10.0
    m = mesh_polygon(
        [(-L / 2, -W / 2), (L / 2, -W / 2), (L / 2, W / 2), (-L / 2, W / 2)],
        [Circle((0, 0), d / 2)],
        h=10.0,
        refinements=[Refinement((0, 0), d / 2 + 1, 0.3, 0.25)],
    )
    r = solve_plane_stress(
        m, IsotropicMaterial(70000, 0.3), 1.0,
        [EdgeClamp(lambda x: x[0] < -L / 2 + 1e-9, (0,)), PointSupport((-L / 2, 0), (1,))],
        [EdgeTraction(lambda x: x[0] > L / 2 - 1e-9, (s0, 0))],
    )
    kt = r.stress_at(np.array([[0.0], [d / 2]]))[0, 0] / s0
    ratio = d / W
    heywood = (2 + (1 - ratio) ** 3) / (1 - ratio)  # finite width, referred to the gross stress
    assert abs(kt - 3.0) / 3.0 < 0.03
    assert abs(kt - heywood) / heywood < 0.01
    peak = r.peak_von_mises((0, 0), d / 2 + 0.5)
    assert abs(abs(peak.location[0]) - 0.0) < 0.5 and abs(abs(peak.location[1]) - d / 2) < 0.05
    assert r.reactions["clamp"][0] == pytest.approx(-s0 * W, rel=1e-9)
    json.dumps(r.to_dict())


def test_clamp_corner_peak_diverges_while_midspan_converges():
    L, H, P = 40.0, 10.0, 20.0
    inertia = H**3 / 12
    peaks, midspan = [], []
    for h in (2.0, 1.0, 0.5, 0.25):
        m = mesh_polygon([(0, 0), (L, 0), (L, H), (0, H)], h=h)
        r = solve_plane_stress(
            m, PLA, 1.0, [EdgeClamp(lambda x: x[0] < 1e-9)], [EdgeTraction(lambda x: x[0] > L - 1e-9, (0, -P / H))]
        )
        peaks.append(r.peak_von_mises((0.0, H), 1.0).value)
        midspan.append(r.stress_at(np.array([[L / 2], [H]]))[0, 0])
    peaks, midspan = np.array(peaks), np.array(midspan)
    assert np.all(np.diff(peaks) > 0)  # grows at every refinement
    assert convergence_ratio(peaks) > 1.0
    slopes = np.log(peaks[1:] / peaks[:-1]) / np.log(2.0)  # peak ~ h^-slope
    assert np.all((slopes > 0.1) & (slopes < 0.5))
    beam = P * (L / 2) * (H / 2) / inertia  # M c / I at mid-span top fibre
    assert np.all(np.abs(midspan - beam) / beam < 0.005)
    assert abs(midspan[-1] - midspan[-2]) / beam < 1e-3


def test_lug_bearing_peak_is_finite_and_on_loaded_side():
    R, d, F, t = 10.0, 8.0, 100.0, 3.0
    peaks = []
    for h_hole in (0.4, 0.2, 0.1):
        m = mesh_polygon(_lug_outline(R), [Circle((20, 0), d / 2)], h=2.0,
                         refinements=[Refinement((20, 0), d / 2 + 1, h_hole)])
        r = solve_plane_stress(m, PLA, t, [EdgeClamp(lambda x: x[0] < 1e-9)], [BearingLoad((20, 0), d / 2, F, 0.0)])
        peak = r.peak_von_mises((20, 0), d / 2 + 2)
        peaks.append(peak.value)
        assert r.reactions["clamp"][0] == pytest.approx(-F, rel=1e-8)
        assert abs(r.reactions["clamp"][1]) < 1e-8 * F
    peaks = np.array(peaks)
    assert 0 < convergence_ratio(peaks) < 1 and abs(peaks[-1] - peaks[-2]) / peaks[-1] < 0.01
    nominal = F / ((2 * R - d) * t)  # net-section stress
    assert 2.0 < peaks[-1] / nominal < 5.0
    dx, dy = peak.location[0] - 20, peak.location[1]
    assert math.hypot(dx, dy) == pytest.approx(d / 2, abs=1e-6)  # on the hole wall
    assert dx > 0  # on the half facing the pin load (+x)


def test_pinned_hole_support_balances_load_without_singularity():
    R, d, F, t = 10.0, 8.0, 100.0, 3.0
    peaks = []
    for h_hole in (0.4, 0.2, 0.1):
        m = mesh_polygon(_lug_outline(R), [Circle((20, 0), d / 2)], h=1.0,
                         refinements=[Refinement((20, 0), d / 2 + 1, h_hole)])
        r = solve_plane_stress(
            m, PLA, t,
            [PinnedHole((20, 0), d / 2, reaction_direction_deg=0.0), PointSupport((0, 0), (1,))],
            [EdgeTraction(lambda x: x[0] < 1e-9, (-F / (2 * R * t), 0))],
        )
        peaks.append(r.peak_von_mises((20, 0), d / 2 + 2).value)
    assert r.reactions["pin"][0] == pytest.approx(F, rel=1e-8)
    assert abs(r.reactions["point"][1]) < 1e-8 * F
    assert 0 < convergence_ratio(np.array(peaks)) < 1
    # section equilibrium at x = 8 (tension): int sigma_xx t dy = F
    y = np.linspace(-R + 1e-6, R - 1e-6, 401)
    sxx = r.stress_at(np.vstack([np.full_like(y, 8.0), y]))[0]
    assert np.trapezoid(sxx, y) * t == pytest.approx(F, rel=5e-3)


# --- 3D solids ------------------------------------------------------------------------


def test_cantilever_3d_p2_converges_to_timoshenko(tmp_path):
    L, B, H, P = 40.0, 10.0, 10.0, 20.0
    box = trimesh.creation.box(extents=(L, B, H))
    box.apply_translation((L / 2, B / 2, H / 2))
    stl = tmp_path / "bar.stl"
    box.export(stl)
    vertices, faces = load_surface(str(stl))
    inertia, area, G = B * H**3 / 12, B * H, PLA.shear_modulus
    bending = P * L**3 / (3 * PLA.E * inertia)
    cowper = 10 * (1 + PLA.nu) / (12 + 11 * PLA.nu)  # rectangular section, Cowper (1966)
    timoshenko = {k: bending + P * L / (k * G * area) for k in (5 / 6, cowper)}
    tips = []
    for h in (3.0, 2.0):
        m = tetrahedralize_surface(vertices, faces, h)
        assert p2_basis_3d(m).dx.sum() == pytest.approx(L * B * H, rel=1e-9)
        r = solve_solid(m, PLA, [FaceClamp(lambda x: x[0] < 1e-6)], [FaceForce(lambda x: x[0] > L - 1e-6, (0, 0, -P))])
        tips.append(-r.mean_displacement(lambda x: x[0] > L - 1e-6)[2])
        assert r.reactions["clamp"][2] == pytest.approx(P, rel=1e-8)
    assert tips[1] > tips[0] and (tips[1] - tips[0]) / tips[1] < 0.01  # converging from below
    # The fully clamped end face also suppresses shear warping and Poisson contraction,
    # so the converged P2 value (~0.1500 mm) sits ~2.4 % below both Timoshenko values.
    for reference in timoshenko.values():
        assert abs(tips[-1] - reference) / reference < 0.03
    sigma = r.stress_at(np.array([[L / 2], [B / 2], [H]]))[0, 0]
    beam = P * (L / 2) * (H / 2) / inertia
    assert abs(sigma - beam) / beam < 0.01
    assert r.von_mises_elements().shape == (m.t.shape[1],)
    json.dumps(r.to_dict())


def test_bearing_load_on_3d_cylindrical_hole():
    box = trimesh.creation.box(extents=(30, 20, 5))
    box.apply_translation((15, 0, 2.5))
    pin = trimesh.creation.cylinder(radius=4, height=8, sections=48)
    pin.apply_translation((20, 0, 2.5))
    part = box.difference(pin, engine="manifold")
    m = tetrahedralize_surface(part.vertices, part.faces, 2.5)
    F = 100.0
    r = solve_solid(m, PLA, [FaceClamp(lambda x: x[0] < 1e-6)],
                    [CylinderBearingLoad((20, 0, 0), (0, 0, 1), 4.0, F, (1, 0, 0))])
    assert abs(r.solver_info["bearing_scale"] - 1.0) < 0.005  # p0 = 4F/(pi d L) nearly exact on a 48-gon
    assert r.reactions["clamp"][0] == pytest.approx(-F, rel=1e-8)
    peak = r.peak_von_mises((20, 0, 2.5), 6.0)
    dx, dy = peak.location[0] - 20, peak.location[1]
    assert math.hypot(dx, dy) == pytest.approx(4.0, rel=0.02) and dx > 0


# --- loads and supports built from the mesh (moved here from the finger pipeline) --------


def _moment_and_resultant_2d(basis, f, center):
    """(sum fx, sum fy, moment about center) of an interleaved 2D nodal force vector."""
    fx, fy = f[0::2], f[1::2]
    x, y = basis.doflocs[0] - center[0], basis.doflocs[1] - center[1]
    return fx.sum(), fy.sum(), float((x * fy - y * fx).sum())


def test_hole_torque_carries_its_moment_and_gives_the_annulus_shear():
    """Uniform shear on the inner wall of an annulus held at its outer edge: the nodal forces carry
    the moment exactly (P2 reproduces x, y on straight edges), and the stress is the closed-form
    pure shear tau_r_theta = M / (2 pi t r^2) everywhere (sigma_r = sigma_theta = 0)."""
    from linkfinger.fea.continuum import HoleTorque
    from linkfinger.fea.continuum.plane_stress import _load_vector

    ri, ro, t, M = 2.0, 8.0, 3.0, 150.0
    m = mesh_polygon(Circle((0.0, 0.0), ro), [Circle((0.0, 0.0), ri)], h=0.5)
    f = _load_vector(p2_basis(m), HoleTorque((0.0, 0.0), ri, M), t)
    fx, fy, mz = _moment_and_resultant_2d(p2_basis(m), f, (0.0, 0.0))
    assert abs(fx) < 1e-12 * M and abs(fy) < 1e-12 * M
    assert mz == pytest.approx(M, rel=1e-12)
    r = solve_plane_stress(m, PLA, t, [EdgeClamp(lambda x: np.hypot(x[0], x[1]) > ro - 0.1)],
                           [HoleTorque((0.0, 0.0), ri, M)])
    for radius in (3.5, 5.0):
        phi = np.linspace(0, 2 * np.pi, 7)[:-1]
        pts = np.vstack([radius * np.cos(phi), radius * np.sin(phi)])
        tau = M / (2 * np.pi * t * radius**2)
        np.testing.assert_allclose(r.von_mises_at(pts), math.sqrt(3.0) * tau, rtol=0.01)


def test_patch_force_has_the_force_and_no_moment_about_its_point():
    """On a curved, unevenly meshed edge the patch density w = a + b m makes the resultant the
    force and its moment about the point zero, to round-off; the clamp then reacts -F."""
    from linkfinger.fea.continuum import PatchForce
    from linkfinger.fea.continuum.plane_stress import _load_vector

    outline = _lug_outline(R=5.0, x_hole=10.0)
    m = mesh_polygon(outline, h=0.7, refinements=[Refinement((14.0, 3.0), 0.5, 0.15)])
    point, force = (10.0 + 5.0 * math.cos(0.6), 5.0 * math.sin(0.6)), (-30.0, -12.0)
    f = _load_vector(p2_basis(m), PatchForce(point, force, 2.0), 2.0)
    fx, fy, mz = _moment_and_resultant_2d(p2_basis(m), f, point)
    assert fx == pytest.approx(force[0], rel=1e-12) and fy == pytest.approx(force[1], rel=1e-12)
    assert abs(mz) < 1e-12 * math.hypot(*force) * 5.0
    r = solve_plane_stress(m, PLA, 2.0, [EdgeClamp(lambda x: x[0] < 1e-9)], [PatchForce(point, force, 2.0)])
    np.testing.assert_allclose(r.reactions["clamp"], [-force[0], -force[1]], rtol=1e-9)
    with pytest.raises(ValueError, match="no boundary edge lies within it"):
        _load_vector(p2_basis(m), PatchForce((5.0, 0.0), force, 1.0), 2.0)


def test_cylinder_torque_carries_its_moment_and_gives_the_ring_shear():
    """3D: the same annulus (48-gon walls, 3 mm thick) with the torque on its inner wall and the
    outer wall clamped; tau_r_theta = M / (2 pi L r^2) at mid-radius within the faceting error."""
    from linkfinger.fea.continuum import CylinderTorque
    from linkfinger.fea.continuum.solid3d import _load_vector

    ri, ro, L, M = 2.0, 6.0, 3.0, 120.0
    ring = trimesh.creation.annulus(r_min=ri, r_max=ro, height=L, sections=48)
    m = tetrahedralize_surface(ring.vertices, ring.faces, 1.0)
    torque = CylinderTorque((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), ri, M)
    f = _load_vector(m, torque, {}).reshape(-1, 3)
    xyz = p2_basis(m).doflocs
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * M
    assert float((xyz[0] * f[:, 1] - xyz[1] * f[:, 0]).sum()) == pytest.approx(M, rel=1e-12)
    r = solve_solid(m, PLA, [FaceClamp(lambda x: np.hypot(x[0], x[1]) > ro - 0.2)], [torque])
    radius = 4.0
    phi = np.linspace(0, 2 * np.pi, 9)[:-1]
    pts = np.vstack([radius * np.cos(phi), radius * np.sin(phi), np.zeros_like(phi)])
    tau = M / (2 * np.pi * L * radius**2)
    np.testing.assert_allclose(r.von_mises_at(pts), math.sqrt(3.0) * tau, rtol=0.03)


def test_patch_clamp_holds_a_coarse_mesh_with_no_centroid_in_its_radius():
    """A bar pulled by equal and opposite end forces, held only by a PatchClamp of radius 0 on its
    side (the faces round the nearest surface vertex): the support carries nothing and, away from
    the patch (which does not stretch), the bar has sigma_xx = F / A and strain F / (E A)."""
    from linkfinger.fea.continuum import PatchClamp
    from linkfinger.fea.continuum.boundary3d import patch_faces

    L, B, H, F = 60.0, 6.0, 4.0, 48.0
    box = trimesh.creation.box(extents=(L, B, H))
    box.apply_translation((L / 2, 0.0, 0.0))
    m = tetrahedralize_surface(box.vertices, box.faces, 4.0)
    point = (L / 2, B / 2, 0.0)
    faces = patch_faces(m, point, 0.0)
    assert faces.size >= 1
    centroids = m.p[:, m.facets[:, m.boundary_facets()]].mean(axis=1)
    assert np.linalg.norm(centroids - np.reshape(point, (3, 1)), axis=0).min() > 0.0  # none at the point
    r = solve_solid(m, PLA, [PatchClamp(point, 0.0)],
                    [FaceForce(lambda x: x[0] > L - 1e-6, (F, 0, 0)), FaceForce(lambda x: x[0] < 1e-6, (-F, 0, 0))])
    assert np.linalg.norm(r.reactions["patch"]) < 1e-9 * F
    sigma = r.stress_at(np.array([[L / 6, 5 * L / 6], [0.0, 1.0], [0.0, -1.0]]))
    np.testing.assert_allclose(sigma[0], F / (B * H), rtol=1e-3)
    u = r.displacement_at(np.array([[0.7 * L, 0.9 * L], [0.0, 0.0], [0.0, 0.0]]))[0]
    assert u[1] - u[0] == pytest.approx(F * 0.2 * L / (PLA.E * B * H), rel=1e-3)


def test_hole_far_below_the_mesh_size_keeps_a_valid_mesh():
    """A 0.1 mm hole in a plate meshed at 0.5 mm near it: only the hole's boundary vertices are
    snapped onto its arc (a tolerance from the mesh size grew past the hole and folded interior
    triangles onto it: a singular model). The plate in tension then shows the Kirsch Kt = 3."""
    W, r, s0 = 20.0, 0.05, 4.0
    m = mesh_polygon([(0, 0), (W, 0), (W, W), (0, W)], [Circle((W / 2, W / 2), r)], h=2.0,
                     refinements=[Refinement((W / 2, W / 2), r + 1.0, 0.5)])
    e1, e2 = m.p[:, m.t[1]] - m.p[:, m.t[0]], m.p[:, m.t[2]] - m.p[:, m.t[0]]
    area = 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0])
    d = np.hypot(m.p[0] - W / 2, m.p[1] - W / 2)
    n_wall = int(np.sum(np.abs(d - r) < 1e-12))
    assert n_wall >= 12 and d.min() == pytest.approx(r, rel=1e-12)
    # folded triangles would overlap: their areas would add up to more than the plate's
    assert area.min() > 0 and area.sum() == pytest.approx(W * W - 0.5 * n_wall * r * r * math.sin(2 * math.pi / n_wall),
                                                          rel=1e-12)
    res = solve_plane_stress(m, PLA, 1.0, [EdgeClamp(lambda x: x[0] < 1e-9, (0,)), PointSupport((0, 0), (1,))],
                             [EdgeTraction(lambda x: x[0] > W - 1e-9, (s0, 0))])
    kt = res.stress_at(np.array([[W / 2], [W / 2 + r]]), recovery="element")[0, 0] / s0
    assert kt == pytest.approx(3.0, rel=0.05)
