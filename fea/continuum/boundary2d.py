"""Boundary integrals on the edges of a P2 triangle mesh (scalar dof numbering).

Edges are integrated with the 1D quadratic shape functions of their two end nodes and
mid-edge node, so a load's nodal forces sum exactly to its resultant.

Bearing pressure of a pin (force F, direction angle theta_d) on a hole of radius r in a
plate of thickness t:  p(theta) = p0 cos(theta - theta_d) on the half facing the load,
acting radially outwards. Its resultant along d is
    int_{-pi/2}^{pi/2} p0 cos^2(phi) r t dphi = p0 r t pi / 2,
so p0 = 2 F / (pi r t) = 4 F / (pi d t); the perpendicular part integrates cos*sin to 0.
The integral is taken over the true arc (angle parametrised linearly along each chord),
split exactly at theta_d +- 90 deg, so the discrete resultant equals F to round-off.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from skfem import CellBasis

from ..errors import InputError

_GAUSS_S, _GAUSS_W = np.polynomial.legendre.leggauss(8)


def _edge_shape(s: np.ndarray) -> np.ndarray:
    """1D P2 shape functions at s in [0, 1]: rows = (start node, end node, mid node)."""
    return np.array([(1 - s) * (1 - 2 * s), s * (2 * s - 1), 4 * s * (1 - s)])


def boundary_edges(basis: CellBasis, where: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
    """Boundary facet indices whose midpoints satisfy `where(x)` (x has shape (2, n))."""
    mesh = basis.mesh
    facets = mesh.boundary_facets()
    if where is not None:
        mid = mesh.p[:, mesh.facets[:, facets]].mean(axis=1)
        facets = facets[np.asarray(where(mid), dtype=bool)]
    return facets


def edge_scalar_dofs(basis: CellBasis, facets: np.ndarray) -> np.ndarray:
    """(3, n) scalar dofs (start, end, mid) of the given facets."""
    mesh = basis.mesh
    nodes = mesh.facets[:, facets]
    return np.vstack([basis.nodal_dofs[0, nodes[0]], basis.nodal_dofs[0, nodes[1]], basis.facet_dofs[0, facets]])


def edge_load(basis: CellBasis, facets: np.ndarray, traction, thickness: float) -> np.ndarray:
    """Nodal forces (vector dofs) of traction (MPa) over edges.

    traction: (tx, ty), a (2, n_facets) array per edge, or f(x) -> (2, m) for x of shape (2, m).
    """
    mesh = basis.mesh
    nodes = mesh.facets[:, facets]
    a, b = mesh.p[:, nodes[0]], mesh.p[:, nodes[1]]  # (2, n)
    length = np.linalg.norm(b - a, axis=0)
    s = 0.5 * (_GAUSS_S + 1.0)
    w = 0.5 * _GAUSS_W
    x = a[:, :, None] + (b - a)[:, :, None] * s  # (2, n, q)
    if callable(traction):
        tq = np.asarray(traction(x.reshape(2, -1)), dtype=float).reshape(2, *x.shape[1:])
    else:
        per_edge = np.asarray(traction, dtype=float)
        per_edge = per_edge.reshape(2, -1) if per_edge.size == 2 * facets.size else per_edge.reshape(2, 1)
        tq = np.broadcast_to(per_edge[:, :, None], x.shape)
    N = _edge_shape(s)  # (3, q)
    local = np.einsum("iq,q,cnq,n->icn", N, w, tq, length * thickness)  # (3, 2, n)
    return _scatter(basis, edge_scalar_dofs(basis, facets), local)


def outward_normals(basis: CellBasis, facets: np.ndarray) -> np.ndarray:
    """Unit outward normals (2, n) of boundary facets."""
    mesh = basis.mesh
    nodes = mesh.facets[:, facets]
    a, b = mesh.p[:, nodes[0]], mesh.p[:, nodes[1]]
    t = (b - a) / np.linalg.norm(b - a, axis=0)
    n = np.array([t[1], -t[0]])
    inside = mesh.p[:, mesh.t[:, mesh.f2t[0, facets]]].mean(axis=1)
    flip = np.einsum("cn,cn->n", n, inside - 0.5 * (a + b)) > 0
    n[:, flip] *= -1
    return n


def _scatter(basis: CellBasis, sdofs: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Add local (3, 2, n) forces into a global vector-dof array."""
    f = np.zeros(2 * basis.N)
    for c in range(2):
        np.add.at(f, 2 * sdofs + c, local[:, c, :])
    return f


def hole_edges(basis: CellBasis, center, radius: float, rel_tol: float = 1e-4) -> np.ndarray:
    """Boundary facets whose both end nodes lie on the circle (center, radius)."""
    mesh = basis.mesh
    facets = mesh.boundary_facets()
    nodes = mesh.facets[:, facets]
    c = np.asarray(center, dtype=float).reshape(2, 1)
    d = np.linalg.norm(mesh.p[:, nodes.ravel()] - c, axis=0).reshape(nodes.shape)
    on = np.all(np.abs(d - radius) <= rel_tol * radius + 1e-9, axis=0)
    if not np.any(on):
        raise InputError(f"hole center={tuple(center)} radius={radius} mm is invalid: "
                         "no boundary edge lies on that circle")
    return facets[on]


def arc_integral(
    basis: CellBasis, facets: np.ndarray, center, radius: float, density: Callable[[np.ndarray], np.ndarray],
    window: tuple[float, float] | None = None, window_center: float = 0.0,
) -> np.ndarray:
    """int N_i density(theta) r dtheta over the arc, per edge node: returns (3, k, n).

    density(theta) -> (k, m) values; theta is the polar angle about `center` (radians).
    Integration is restricted to phi = theta - window_center in `window` (None: whole arc).
    """
    mesh = basis.mesh
    nodes = mesh.facets[:, facets]
    c = np.asarray(center, dtype=float).reshape(2, 1)
    va, vb = mesh.p[:, nodes[0]] - c, mesh.p[:, nodes[1]] - c
    wrap = lambda a: (a + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
    phi_a = wrap(np.arctan2(va[1], va[0]) - window_center)
    dphi = wrap(np.arctan2(vb[1], vb[0]) - np.arctan2(va[1], va[0]))
    phi_b = phi_a + dphi
    lo, hi = np.minimum(phi_a, phi_b), np.maximum(phi_a, phi_b)
    if window is not None:
        lo, hi = np.maximum(lo, window[0]), np.minimum(hi, window[1])
    span = np.maximum(hi - lo, 0.0)
    phi = 0.5 * (lo + hi)[:, None] + 0.5 * span[:, None] * _GAUSS_S  # (n, q)
    s = (phi - phi_a[:, None]) / dphi[:, None]
    N = _edge_shape(s)  # (3, n, q)
    dens = np.asarray(density((phi + window_center).ravel()), dtype=float)
    dens = dens.reshape(dens.shape[0], *phi.shape)  # (k, n, q)
    return np.einsum("inq,knq,q,n->ikn", N, dens, 0.5 * _GAUSS_W, span * radius)


def bearing_peak_pressure(force: float, radius: float, thickness: float) -> float:
    """p0 = 2F / (pi r t) = 4F / (pi d t) of the cosine bearing distribution (MPa)."""
    return 2.0 * force / (math.pi * radius * thickness)


def bearing_load(basis: CellBasis, center, radius: float, force: float, direction_rad: float,
                 thickness: float) -> np.ndarray:
    """Nodal forces of a pin bearing on the half of the hole facing `direction_rad`."""
    facets = hole_edges(basis, center, radius)
    p0 = bearing_peak_pressure(force, radius, thickness)

    def traction_per_length(theta):
        p = p0 * np.cos(theta - direction_rad) * thickness
        return np.array([p * np.cos(theta), p * np.sin(theta)])

    local = arc_integral(basis, facets, center, radius, traction_per_length, (-math.pi / 2, math.pi / 2), direction_rad)
    return _scatter(basis, edge_scalar_dofs(basis, facets), local)


def pin_constraint_rows(basis: CellBasis, center, radius: float, reaction_direction_rad: float | None):
    """Rows of C (2, 2N) making the weighted mean hole-wall displacement zero.

    Weights are int N_i w(theta) ds with w = 1 (whole wall) or w = cos(theta - theta_r) on
    the half facing the expected reaction; the pin reaction is then a smooth distributed
    traction proportional to w, so no point singularity is created.
    """
    import scipy.sparse as sp

    facets = hole_edges(basis, center, radius)
    if reaction_direction_rad is None:
        weights = arc_integral(basis, facets, center, radius, lambda th: np.ones((1, th.size)))
    else:
        weights = arc_integral(
            basis, facets, center, radius, lambda th: np.cos(th - reaction_direction_rad)[None],
            (-math.pi / 2, math.pi / 2), reaction_direction_rad,
        )
    sdofs = edge_scalar_dofs(basis, facets).ravel()
    w = weights[:, 0, :].ravel()
    w = np.bincount(sdofs, weights=w, minlength=basis.N)
    nz = np.flatnonzero(w)
    w_nz = w[nz] / w.sum()
    rows = np.concatenate([np.zeros(nz.size, int), np.ones(nz.size, int)])
    cols = np.concatenate([2 * nz, 2 * nz + 1])
    return sp.csr_matrix((np.concatenate([w_nz, w_nz]), (rows, cols)), shape=(2, 2 * basis.N))


def _edge_points(basis: CellBasis, facets: np.ndarray):
    """(start (2, n), end (2, n), Gauss points (2, n, q), weights ds (n, q)) of the given edges."""
    mesh = basis.mesh
    a, b = mesh.p[:, mesh.facets[0, facets]], mesh.p[:, mesh.facets[1, facets]]
    s, w = 0.5 * (_GAUSS_S + 1.0), 0.5 * _GAUSS_W
    x = a[:, :, None] + (b - a)[:, :, None] * s  # (2, n, q)
    ds = np.linalg.norm(b - a, axis=0)[:, None] * w[None, :]
    return a, b, x, ds


def wall_torque(basis: CellBasis, facets: np.ndarray, center, moment: float, thickness: float):
    """Tangential traction (callable, MPa) on a hole wall whose moment about `center` on the
    given (meshed, straight) wall edges is exactly `moment` (N mm, counter-clockwise).

    A uniform shear tau tangential to the circle about the centre has, on a chord, the lever
    |x - c| at every point (the tangent is perpendicular to x - c), so M = tau t sum int |x - c| ds,
    integrated with the Gauss rule `edge_load` uses."""
    _, _, x, ds = _edge_points(basis, facets)
    c = np.asarray(center, dtype=float).reshape(2, 1, 1)
    unit_moment = float((np.linalg.norm(x - c, axis=0) * ds).sum()) * thickness  # moment of tau = 1 MPa
    if not unit_moment > 0:
        raise InputError(f"hole wall about center={tuple(center)} is invalid for a torque: its edges have no lever arm")
    tau = moment / unit_moment
    cx, cy = center

    def traction(xy):
        dx, dy = xy[0] - cx, xy[1] - cy
        r = np.hypot(dx, dy)
        return tau * np.array([-dy / r, dx / r])

    return traction


def patch_traction(basis: CellBasis, point, force, radius: float, thickness: float):
    """(facets, traction callable (MPa)) putting `force` (N) on the boundary edges whose midpoints
    lie within `radius` of `point`.

    The density is linear in the lever arm about the point, w = a + b m(x) with m = (x - point) x
    force direction, chosen so that the resultant is the force and its moment about the point is
    zero on the meshed edges: the patch of a curved, unsymmetrically meshed pad then carries a
    point load exactly, with no spurious moment for the supports to take."""
    px, py = point
    fvec = np.asarray(force, dtype=float)
    norm = float(np.linalg.norm(fvec))
    unit = fvec / norm if norm > 0 else np.array([1.0, 0.0])
    facets = boundary_edges(basis, lambda x: np.hypot(x[0] - px, x[1] - py) <= radius)
    if facets.size == 0:
        raise InputError(f"patch at point={tuple(point)} radius={radius} mm is invalid: "
                         "no boundary edge lies within it")
    _, _, x, ds = _edge_points(basis, facets)
    lever = (x[0] - px) * unit[1] - (x[1] - py) * unit[0]
    i0, i1, i2 = ds.sum(), (lever * ds).sum(), (lever * lever * ds).sum()
    det = i0 * i2 - i1 * i1
    if not det > 1e-12 * i0 * i2:
        raise InputError(f"patch at point={tuple(point)} radius={radius} mm is invalid: its edges lie on one line "
                         "through the point along the force, so the force's moment cannot be made zero")
    alpha, beta = np.linalg.solve([[i0, i1], [i1, i2]], [1.0, 0.0])

    def traction(xy):
        m = (xy[0] - px) * unit[1] - (xy[1] - py) * unit[0]
        density = (alpha + beta * m) / thickness
        return np.array([fvec[0] * density, fvec[1] * density])

    return facets, traction
