"""Half models of mirror-symmetric solids (fea.continuum.mirror): the half with MirrorPlane answers
for the whole body, checked against the whole body's model and against beam theory."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from manifold3d import Manifold

from linkfinger.fea.continuum import (
    CylinderBearingLoad,
    CylinderTorque,
    FaceClamp,
    FaceForce,
    IsotropicMaterial,
    MirrorPlane,
    PatchClamp,
    solve_solid,
    tetrahedralize_surface,
)
from linkfinger.fea.errors import InputError

PLA = IsotropicMaterial(3500.0, 0.36)
L, B, T = 40.0, 8.0, 6.0  # bar along x, B deep (y), T thick (z), mid-plane z = 0
P = 10.0  # N, tip load along -y: in the mirror plane's directions


def _bar(half: bool, h: float):
    z0 = 0.0 if half else -T / 2
    box = trimesh.creation.box(bounds=((0.0, -B / 2, z0), (L, B / 2, T / 2)))
    return tetrahedralize_surface(box.vertices, box.faces, h)


def _cantilever(half: bool, h: float = 2.0):
    clamp = FaceClamp(lambda x: x[0] < 1e-6)
    tip = FaceForce(lambda x: x[0] > L - 1e-6, (0.0, -P, 0.0))
    return solve_solid(_bar(half, h), PLA, [clamp], [tip], mirror=MirrorPlane(2, 0.0) if half else None)


@pytest.fixture(scope="module")
def bars():
    return _cantilever(True), _cantilever(False)


def test_half_cantilever_matches_the_whole_and_beam_theory(bars):
    half, whole = bars
    assert half.u.size < 0.6 * whole.u.size
    # the whole body's reactions: the clamp carries the tip load, no normal component
    assert half.reactions["clamp"][1] == pytest.approx(P, rel=1e-9)
    assert half.reactions["clamp"][2] == 0.0 and "mirror plane" not in half.reactions
    tip = lambda x: x[0] > L - 1e-6  # noqa: E731
    assert half.mean_displacement(tip)[1] == pytest.approx(whole.mean_displacement(tip)[1], rel=0.01)
    inertia = T * B**3 / 12
    bending = P * L**3 / (3 * PLA.E * inertia)
    assert -half.mean_displacement(tip)[1] == pytest.approx(bending, rel=0.05)  # + shear, - clamp warping
    # bending stress on the top fibre at mid-span, on both sides of the plane
    sigma = P * (L / 2) * (B / 2) / inertia
    for z in (-2.0, 2.0):
        s = half.stress_at(np.array([[L / 2], [-B / 2], [z]]))[0, 0]
        assert s == pytest.approx(-sigma, rel=0.02), z


def test_half_gives_the_mirror_image_below_the_plane(bars):
    half, whole = bars
    points = np.array([[12.0, 30.0], [1.5, -2.5], [2.0, 1.0]])
    below = points * np.array([[1.0], [1.0], [-1.0]])
    u_up, u_down = half.displacement_at(points), half.displacement_at(below)
    np.testing.assert_allclose(u_down[:2], u_up[:2], rtol=1e-12)
    np.testing.assert_allclose(u_down[2], -u_up[2], rtol=1e-12)
    s_up, s_down = half.stress_at(points), half.stress_at(below)
    np.testing.assert_allclose(s_down[[0, 1, 2, 5]], s_up[[0, 1, 2, 5]], rtol=1e-12)
    np.testing.assert_allclose(s_down[[3, 4]], -s_up[[3, 4]], rtol=1e-12)
    # and the whole body's own model agrees there (a different mesh: to the discretisation)
    scale = np.abs(whole.stress_at(below)).max()
    assert np.abs(half.stress_at(below) - whole.stress_at(below)).max() < 0.03 * scale
    np.testing.assert_allclose(half.displacement_at(below)[1], whole.displacement_at(below)[1], rtol=0.01)


def test_half_peak_and_face_means_cover_the_mirrored_half(bars):
    half, whole = bars
    # a sphere wholly below the plane holds no node of the half, but its mirror image does
    peak = half.peak_von_mises((1.0, -B / 2, -2.0), 1.5)
    assert peak.location[2] < 0
    reference = whole.peak_von_mises((1.0, -B / 2, -2.0), 1.5)
    assert peak.value == pytest.approx(reference.value, rel=0.15)  # near the clamp's edge: mesh-dependent
    # the side face z = -T/2 (not in the half) over the stretched fibres near the clamp: Poisson's
    # contraction moves it up, its mirror image z = +T/2 down
    lower = lambda x: (x[2] < -T / 2 + 1e-6) & (x[1] > 0) & (x[0] < L / 2)  # noqa: E731
    upper = lambda x: (x[2] > T / 2 - 1e-6) & (x[1] > 0) & (x[0] < L / 2)  # noqa: E731
    down, up = half.mean_displacement(lower), half.mean_displacement(upper)
    np.testing.assert_allclose(down[:2], up[:2], rtol=1e-12)
    assert down[2] == pytest.approx(-up[2], rel=1e-12)
    # the mean bending strain over the face: moment P (L - x) averaged over x < L/2, at y = B/4
    strain = P * (3 * L / 4) * (B / 4) / (PLA.E * T * B**3 / 12)
    assert down[2] > 0
    assert down[2] == pytest.approx(whole.mean_displacement(lower)[2], rel=0.05)
    assert down[2] == pytest.approx(PLA.nu * strain * T / 2, rel=0.15)  # less: the clamp restrains it
    # the faces on the plane are inside the whole body: no selection reaches them
    with pytest.raises(InputError, match="matched no boundary face"):
        half.mean_displacement(lambda x: np.abs(x[2]) < 1e-9)


def test_half_plate_with_a_pin_hole_carries_bearing_and_torque_like_the_whole():
    """A lug (plate with a hole along z, the mirror plane its mid-plane): pin force and moment on the
    hole, held by a patch at the far end on the plane, as the pipeline holds a phalanx."""
    plate = Manifold.cube((30.0, 12.0, T), True).translate((15.0, 0.0, 0.0))
    whole_solid = plate - Manifold.cylinder(T + 2, 2.0, 2.0, 32, True).translate((22.0, 0.0, 0.0))
    results = []
    for half in (True, False):
        solid = whole_solid.trim_by_plane((0.0, 0.0, 1.0), 0.0) if half else whole_solid
        mesh = solid.to_mesh()
        m = tetrahedralize_surface(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts), 1.5)
        loads = [CylinderBearingLoad((22.0, 0.0, 0.0), (0, 0, 1), 2.0, 40.0, (1.0, 0.0, 0.0), rel_tol=0.03),
                 CylinderTorque((22.0, 0.0, 0.0), (0, 0, 1), 2.0, 30.0, rel_tol=0.03)]
        support = [FaceClamp(lambda x: x[0] < 1e-6)]
        results.append(solve_solid(m, PLA, support, loads, mirror=MirrorPlane() if half else None))
    half, whole = results
    # the whole body's reactions: -F along x, and the moment's couple 30 N mm / lever is balanced
    np.testing.assert_allclose(half.reactions["clamp"][:2], whole.reactions["clamp"][:2], rtol=1e-6, atol=1e-6)
    assert half.reactions["clamp"][0] == pytest.approx(-40.0, rel=1e-6)
    ring = (22.0, 0.0)
    assert half.peak_von_mises(ring, 3.5).value == pytest.approx(whole.peak_von_mises(ring, 3.5).value, rel=0.15)
    probe = np.array([[10.0], [3.0], [-1.0]])
    assert half.stress_at(probe)[0, 0] == pytest.approx(whole.stress_at(probe)[0, 0], rel=0.03)
    assert half.to_dict()["mirror"] == {"axis": 2, "offset": 0.0, "model": "half"}


def test_mirror_plane_refuses_a_mesh_that_is_not_a_half():
    support = [PatchClamp((0.0, 0.0, 0.0), 1.0)]
    with pytest.raises(InputError, match="below the plane"):
        solve_solid(_bar(False, 4.0), PLA, support, [], mirror=MirrorPlane(2, 0.0))
    with pytest.raises(InputError, match="no boundary face lies on the plane"):
        solve_solid(_bar(True, 4.0), PLA, support, [], mirror=MirrorPlane(2, -1.0))
    with pytest.raises(InputError, match="support name='mirror plane' is invalid"):
        solve_solid(_bar(True, 4.0), PLA, [PatchClamp((0.0, 0.0, 0.0), 1.0, name="mirror plane")], [],
                    mirror=MirrorPlane())
    for axis in (3, -1, True, 1.5):
        with pytest.raises(InputError, match="MirrorPlane axis"):
            MirrorPlane(axis)
    with pytest.raises(InputError, match="MirrorPlane offset"):
        MirrorPlane(2, float("nan"))


def test_vtu_of_a_half_model_is_the_whole_body(bars, tmp_path):
    import meshio

    from linkfinger.fea.continuum.vtu import vtu_bytes

    half, _ = bars
    path = tmp_path / "whole.vtu"
    path.write_bytes(vtu_bytes(half))
    mesh = meshio.read(path)
    tets = mesh.cells_dict["tetra"]
    assert len(tets) == 2 * half.mesh.t.shape[1]
    p = mesh.points
    a, b, c, d = (p[tets[:, k]] for k in range(4))
    volumes = np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a)) / 6.0
    assert volumes.sum() == pytest.approx(L * B * T, rel=1e-9)  # the whole bar
    assert np.all(np.sign(volumes) == np.sign(volumes[0]))  # every tetrahedron oriented alike
    assert p[:, 2].min() == pytest.approx(-T / 2) and len(p) < 2 * half.mesh.p.shape[1]  # plane shared
    # the image's displacement is the mirror image's: u_z changes sign below the plane
    u = mesh.point_data["displacement"]
    corner = np.argmin(np.linalg.norm(p - [L, B / 2, -T / 2], axis=1))
    np.testing.assert_allclose(u[corner], half.displacement_at(p[corner][:, None])[:, 0], rtol=1e-9, atol=1e-12)
