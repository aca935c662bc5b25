"""Boundary faces and face loads of a P2 tetrahedron mesh (vector dofs interleaved x, y, z).

Faces are selected by predicates on their centroids x of shape (3, n) (mm), by lying on a
cylinder, or as a patch round a point. Loads are integrated with a stock scikit-fem facet basis
(quadrature order 4, exact for a P2 trace times a quadratic traction).

Bearing load on a cylindrical hole (axis through `axis_point` along `axis`, radius r, length L
of the selected wall): p(phi) = p0 cos(phi) on the half facing the load direction,
p0 = 4F / (pi d L) (same derivation as in 2D, see boundary2d). The wall is faceted, so the
assembled resultant along the load differs from F by O(h^2); the load vector is scaled by
F / (assembled resultant) so it carries F exactly, and the factor is reported
(`bearing_scale`, close to 1 on a well-resolved hole).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from skfem import ElementTetP2, ElementVector, FacetBasis, LinearForm, MeshTet, asm

from ..errors import InputError

Predicate = Callable[[np.ndarray], np.ndarray]
FACE_INTORDER = 4


def _centroids(mesh: MeshTet, facets: np.ndarray) -> np.ndarray:
    return mesh.p[:, mesh.facets[:, facets]].mean(axis=1)


def _boundary(mesh: MeshTet, boundary: np.ndarray | None) -> np.ndarray:
    return mesh.boundary_facets() if boundary is None else boundary


def select_faces(mesh: MeshTet, where: Predicate | None, boundary: np.ndarray | None = None) -> np.ndarray:
    """Boundary faces whose centroids satisfy `where` (all of them for None); never empty.

    ``boundary``, here and below: the faces to choose from (default: every boundary face of the mesh;
    a half model leaves out its faces on the mirror plane, which are inside the whole body)."""
    facets = _boundary(mesh, boundary)
    if where is not None:
        facets = facets[np.asarray(where(_centroids(mesh, facets)), dtype=bool)]
    if facets.size == 0:
        raise InputError("face selection `where` is invalid: it matched no boundary face")
    return facets


def patch_faces(mesh: MeshTet, point, radius: float, boundary: np.ndarray | None = None) -> np.ndarray:
    """Boundary faces whose centroids lie within `radius` of `point`, together with every boundary
    face touching the boundary vertex nearest to `point`: never empty, whatever the mesh size
    (a coarse mesh may have no face centroid within a small radius of the point)."""
    p = np.asarray(point, dtype=float).reshape(3, 1)
    facets = _boundary(mesh, boundary)
    near = np.linalg.norm(_centroids(mesh, facets) - p, axis=0) <= radius
    vertices = np.unique(mesh.facets[:, facets])
    nearest = vertices[np.argmin(np.linalg.norm(mesh.p[:, vertices] - p, axis=0))]
    touching = np.any(mesh.facets[:, facets] == nearest, axis=0)
    return facets[near | touching]


def cylinder_faces(mesh: MeshTet, axis_point, axis, radius: float, rel_tol: float,
                   boundary: np.ndarray | None = None) -> np.ndarray:
    """Boundary faces whose three vertices lie within rel_tol * radius of the cylinder."""
    a = np.asarray(axis_point, dtype=float).reshape(3, 1)
    e = _unit(axis).reshape(3, 1)
    facets = _boundary(mesh, boundary)
    v = mesh.p[:, mesh.facets[:, facets].ravel()] - a
    dist = np.linalg.norm(v - e * (e * v).sum(axis=0), axis=0).reshape(3, -1)
    on = np.all(np.abs(dist - radius) <= rel_tol * radius, axis=0)
    if not on.any():
        raise InputError(f"cylinder radius={radius} mm about {tuple(np.ravel(a))} is invalid: "
                         "no boundary face lies on it")
    return facets[on]


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(v))
    if not (math.isfinite(n) and n > 0):
        raise InputError(f"axis={tuple(v)} is invalid: must be a finite, non-zero vector")
    return v / n


def _face_basis(mesh: MeshTet, facets: np.ndarray, vector: bool = True) -> FacetBasis:
    element = ElementVector(ElementTetP2()) if vector else ElementTetP2()
    return FacetBasis(mesh, element, facets=facets, intorder=FACE_INTORDER)


def face_load(mesh: MeshTet, facets: np.ndarray, traction_of_x: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Nodal forces (vector dofs) of a traction f(x) -> (3, ...) (MPa) over the given faces."""

    @LinearForm
    def form(v, w):
        t = traction_of_x(np.asarray(w.x))
        return t[0] * v[0] + t[1] * v[1] + t[2] * v[2]

    return asm(form, _face_basis(mesh, facets))


def uniform(traction) -> Callable[[np.ndarray], np.ndarray]:
    """A constant traction (tx, ty, tz) as f(x) -> (3, ...)."""
    t = np.asarray(traction, dtype=float)
    return lambda x: t.reshape(3, *([1] * (x.ndim - 1))) * np.ones_like(x[:1])


def face_force(mesh: MeshTet, facets: np.ndarray, force) -> np.ndarray:
    """Total force (N) as a uniform traction over the given faces."""
    area = _face_basis(mesh, facets, vector=False).dx.sum()
    return face_load(mesh, facets, uniform(np.asarray(force, dtype=float) / area))


def integral_over_faces(mesh: MeshTet, facets: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, float]:
    """(integral (3,) of the P2 vector field u over the given faces, their area)."""
    fb = _face_basis(mesh, facets)
    uq = np.asarray(fb.interpolate(u))  # (3, nfacets, nq)
    return np.einsum("cfq,fq->c", uq, fb.dx), float(fb.dx.sum())


def mean_over_faces(mesh: MeshTet, facets: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Area-weighted mean (3,) of the P2 vector field u over the given faces."""
    integral, area = integral_over_faces(mesh, facets, u)
    return integral / area


def _radial(x: np.ndarray, a: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Component of x - a (3, ...) across the axis through a along the unit vector e."""
    shape = (3, *([1] * (x.ndim - 1)))
    rel = x - a.reshape(shape)
    return rel - e.reshape(shape) * np.einsum("c...,c->...", rel, e)


def bearing_vector(mesh: MeshTet, axis_point, axis, radius: float, force: float, direction,
                   rel_tol: float, boundary: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """(load vector, scale applied to the analytic p0 so the resultant is `force` exactly)."""
    facets = cylinder_faces(mesh, axis_point, axis, radius, rel_tol, boundary)
    a, e = np.asarray(axis_point, dtype=float), _unit(axis)
    d = np.asarray(direction, dtype=float)
    d = d - e * (d @ e)
    if np.linalg.norm(d) < 1e-9:
        raise InputError(f"direction={tuple(direction)!r} is invalid: it must not be parallel to the hole axis")
    d /= np.linalg.norm(d)
    s = (mesh.p[:, mesh.facets[:, facets].ravel()].T - a) @ e
    length = float(s.max() - s.min())
    p0 = 4.0 * force / (math.pi * 2.0 * radius * length)

    def traction(x):
        radial = _radial(x, a, e)
        er = radial / np.linalg.norm(radial, axis=0)
        cos = np.einsum("c...,c->...", er, d)
        return p0 * np.maximum(cos, 0.0) * er

    f = face_load(mesh, facets, traction)
    along = f.reshape(-1, 3).sum(axis=0) @ d
    scale = force / along if along > 0 else 1.0
    return f * scale, float(scale)


def torque_vector(mesh: MeshTet, facets: np.ndarray, axis_point, axis, moment: float) -> np.ndarray:
    """Load vector of a uniform shear tangential about the axis on the given (wall) faces whose
    moment about the axis is exactly `moment` (N mm, right-handed about `axis`), evaluated with
    the quadrature of the load assembly, so the faceting of the wall does not spoil it."""
    a, e = np.asarray(axis_point, dtype=float), _unit(axis)
    fb = _face_basis(mesh, facets, vector=False)
    lever = np.linalg.norm(_radial(np.asarray(fb.global_coordinates()), a, e), axis=0)
    unit_moment = float((lever * fb.dx).sum())
    if not unit_moment > 0:
        raise InputError("faces are invalid for a torque: they have no lever arm about the axis")
    tau = moment / unit_moment

    def traction(x):
        radial = _radial(x, a, e)
        tangent = np.cross(e, radial, axisa=0, axisb=0, axisc=0)
        return tau * tangent / np.linalg.norm(radial, axis=0)

    return face_load(mesh, facets, traction)
