"""3D linear elasticity with quadratic (P2, 10-node) tetrahedra.

Linear tetrahedra lock in bending; P2 converges (see pitfalls). Faces are selected by
predicates on boundary-face centroids x of shape (3, n) (mm).

Bearing load on a cylindrical hole (axis through `axis_point` along `axis`, radius r,
length L of the selected wall): p(phi) = p0 cos(phi) on the half facing the load
direction, p0 = 4F / (pi d L) (same derivation as in 2D, see boundary2d). The wall is
faceted, so the assembled resultant along the load differs from F by O(h^2); the load
vector is scaled by F / (assembled resultant) so it carries F exactly, and the factor
is reported (`bearing_scale`, close to 1 on a well-resolved hole).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from skfem import (
    CellBasis,
    ElementTetP2,
    ElementVector,
    FacetBasis,
    LinearForm,
    MeshTet,
    asm,
)

from ..errors import InputError
from .assembly import assemble_stiffness
from .materials import IsotropicMaterial, von_mises_3d
from .recovery import (
    averaged_nodal_stress,
    element_dof_coordinates,
    element_nodal_stress,
    interpolate_nodal,
    stress_at_points,
)
from .results import PeakStress, peak_in_disc, validate_components
from .solve import solve_constrained

Predicate = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class FaceClamp:
    """Fix `components` on boundary faces whose centroids satisfy `where`."""

    where: Predicate
    components: tuple[int, ...] = (0, 1, 2)
    name: str = "clamp"


@dataclass(frozen=True)
class FaceTraction:
    """Traction (MPa) on boundary faces selected by `where`: (tx, ty, tz) or f(x) -> (3, ...)."""

    where: Predicate
    traction: tuple[float, float, float] | Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class FaceForce:
    """Total force (N) spread as a uniform traction over the selected faces."""

    where: Predicate
    force: tuple[float, float, float]


@dataclass(frozen=True)
class CylinderBearingLoad:
    """Pin force (N) along `direction` on the cylindrical hole wall (axis_point, axis, radius)."""

    axis_point: tuple[float, float, float]
    axis: tuple[float, float, float]
    radius: float
    force: float
    direction: tuple[float, float, float]
    rel_tol: float = 0.02  # wall nodes may sit this fraction of r off the nominal radius

    def __post_init__(self) -> None:
        if not (math.isfinite(self.force) and self.force >= 0):
            raise InputError(f"CylinderBearingLoad force={self.force!r} N is invalid: must be finite and >= 0")
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise InputError(f"CylinderBearingLoad radius={self.radius!r} mm is invalid: must be finite and > 0")


@dataclass
class SolidResult:
    basis: CellBasis
    material: IsotropicMaterial
    u: np.ndarray  # interleaved (x, y, z) over P2 scalar dofs
    reactions: dict[str, tuple[float, float, float]]
    solver_info: dict = field(default_factory=dict)

    @property
    def mesh(self) -> MeshTet:
        return self.basis.mesh

    @property
    def displacement(self) -> np.ndarray:
        """(n_vertices, 3) displacement at mesh vertices (mm)."""
        return self.u.reshape(-1, 3)[self.basis.nodal_dofs[0]]

    def displacement_at(self, points) -> np.ndarray:
        """(3, n) displacement at points (3, n) (mm)."""
        return interpolate_nodal(self.basis, self.u.reshape(-1, 3).T, points)

    def mean_displacement(self, where: Predicate) -> np.ndarray:
        """Area-weighted mean displacement (3,) over the boundary faces selected by `where`."""
        fb = FacetBasis(self.mesh, ElementVector(ElementTetP2()), facets=select_faces(self.mesh, where), intorder=4)
        uq = np.asarray(fb.interpolate(self.u))  # (3, nfacets, nq)
        return np.einsum("cfq,fq->c", uq, fb.dx) / fb.dx.sum()

    def _element_stress(self) -> np.ndarray:
        if not hasattr(self, "_cache_elem"):
            self._cache_elem = element_nodal_stress(self.basis, self.u, self.material.solid_matrix())
        return self._cache_elem

    def element_stress(self) -> np.ndarray:
        """(6, Nbfun, nel) raw stress of each element at its own P2 nodes (MPa), computed once."""
        return self._element_stress()

    def nodal_stress(self) -> np.ndarray:
        """(6, N) averaged stress (xx, yy, zz, yz, xz, xy) at every P2 node (MPa), computed once."""
        if not hasattr(self, "_cache_nodal"):
            self._cache_nodal = averaged_nodal_stress(self.basis, self._element_stress())
        return self._cache_nodal

    def stress_at(self, points, recovery: str = "averaged") -> np.ndarray:
        pts = np.asarray(points, dtype=float)
        if recovery == "element":
            return stress_at_points(self.basis, self.u, self.material.solid_matrix(), pts)
        if recovery == "averaged":
            return interpolate_nodal(self.basis, self.nodal_stress(), pts)
        raise InputError(f"recovery={recovery!r} is invalid: must be 'averaged' or 'element'")

    def von_mises_at(self, points, recovery: str = "averaged") -> np.ndarray:
        return von_mises_3d(self.stress_at(points, recovery))

    def von_mises_elements(self) -> np.ndarray:
        """(nel,) von Mises at each element centroid (mean of its linear stress field)."""
        return von_mises_3d(self._element_stress()[:, :4].mean(axis=1))

    def peak_von_mises(self, center=None, radius: float | None = None, averaged: bool = False) -> PeakStress:
        if averaged:
            vm, xyz = von_mises_3d(self.nodal_stress()), self.basis.doflocs
        else:
            vm = von_mises_3d(self._element_stress()).ravel()
            xyz = element_dof_coordinates(self.basis).reshape(3, -1)
        return peak_in_disc(vm, xyz, center, radius)

    def to_dict(self) -> dict:
        return {
            "kind": "solid_p2_tet",
            "n_vertices": int(self.mesh.p.shape[1]),
            "n_elements": int(self.mesh.t.shape[1]),
            "n_dofs": int(self.u.size),
            "material": self.material.to_dict(),
            "max_displacement_mm": float(np.linalg.norm(self.displacement, axis=1).max()),
            "peak_von_mises": self.peak_von_mises().to_dict(),
            "reactions_N": {k: list(v) for k, v in self.reactions.items()},
            "solver": dict(self.solver_info),
        }


def select_faces(mesh: MeshTet, where: Predicate | None) -> np.ndarray:
    facets = mesh.boundary_facets()
    if where is not None:
        centroids = mesh.p[:, mesh.facets[:, facets]].mean(axis=1)
        facets = facets[np.asarray(where(centroids), dtype=bool)]
    if facets.size == 0:
        raise InputError("face selection `where` is invalid: it matched no boundary face")
    return facets


def cylinder_faces(mesh: MeshTet, axis_point, axis, radius: float, rel_tol: float) -> np.ndarray:
    """Boundary faces whose three vertices lie within rel_tol * radius of the cylinder."""
    a = np.asarray(axis_point, dtype=float).reshape(3, 1)
    e = np.asarray(axis, dtype=float)
    e = (e / np.linalg.norm(e)).reshape(3, 1)
    facets = mesh.boundary_facets()
    v = mesh.p[:, mesh.facets[:, facets].ravel()] - a
    dist = np.linalg.norm(v - e * (e * v).sum(axis=0), axis=0).reshape(3, -1)
    on = np.all(np.abs(dist - radius) <= rel_tol * radius, axis=0)
    if not on.any():
        raise InputError(f"cylinder radius={radius} mm about {tuple(np.ravel(a))} is invalid: no boundary face lies on it")
    return facets[on]


def _facet_load(mesh: MeshTet, facets: np.ndarray, traction_of_x: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    fb = FacetBasis(mesh, ElementVector(ElementTetP2()), facets=facets, intorder=4)

    @LinearForm
    def form(v, w):
        t = traction_of_x(np.asarray(w.x))
        return t[0] * v[0] + t[1] * v[1] + t[2] * v[2]

    return asm(form, fb)


def bearing_vector(mesh: MeshTet, load: CylinderBearingLoad) -> tuple[np.ndarray, float]:
    """(load vector, scale applied to the analytic p0 so the resultant is F exactly)."""
    facets = cylinder_faces(mesh, load.axis_point, load.axis, load.radius, load.rel_tol)
    a = np.asarray(load.axis_point, dtype=float)
    e = np.asarray(load.axis, dtype=float) / np.linalg.norm(load.axis)
    d = np.asarray(load.direction, dtype=float)
    d = d - e * (d @ e)
    if np.linalg.norm(d) < 1e-9:
        raise InputError(f"direction={load.direction!r} is invalid: it must not be parallel to the hole axis")
    d /= np.linalg.norm(d)
    s = (mesh.p[:, mesh.facets[:, facets].ravel()].T - a) @ e
    length = float(s.max() - s.min())
    p0 = 4.0 * load.force / (math.pi * 2.0 * load.radius * length)

    def traction(x):
        rel = x - a.reshape(3, *([1] * (x.ndim - 1)))
        radial = rel - e.reshape(3, *([1] * (x.ndim - 1))) * np.einsum("c...,c->...", rel, e)
        er = radial / np.linalg.norm(radial, axis=0)
        cos = np.einsum("c...,c->...", er, d)
        return p0 * np.maximum(cos, 0.0) * er

    f = _facet_load(mesh, facets, traction)
    along = f.reshape(-1, 3).sum(axis=0) @ d
    scale = load.force / along if along > 0 else 1.0
    return f * scale, float(scale)


def p2_basis(mesh: MeshTet) -> CellBasis:
    return CellBasis(mesh, ElementTetP2(), intorder=2)


def solve_solid(
    mesh: MeshTet,
    material: IsotropicMaterial,
    supports: Sequence[FaceClamp],
    loads: Sequence[FaceTraction | FaceForce | CylinderBearingLoad],
    solver: str = "auto",
) -> SolidResult:
    """Assemble (einsum, P2), constrain and solve a 3D elastic model; MPa and mm."""
    if not supports:
        raise InputError("supports=[] is invalid: at least one FaceClamp is needed to remove rigid-body motion")
    basis = p2_basis(mesh)
    K = assemble_stiffness(basis, material.solid_matrix())
    f = np.zeros(K.shape[0])
    info: dict = {}
    for load in loads:
        if isinstance(load, CylinderBearingLoad):
            fl, info["bearing_scale"] = bearing_vector(mesh, load)
        elif isinstance(load, FaceForce):
            facets = select_faces(mesh, load.where)
            area = FacetBasis(mesh, ElementTetP2(), facets=facets, intorder=1).dx.sum()
            t = np.asarray(load.force, dtype=float) / area
            fl = _facet_load(mesh, facets, lambda x, t=t: t.reshape(3, *([1] * (x.ndim - 1))) * np.ones_like(x[:1]))
        else:
            facets = select_faces(mesh, load.where)
            tr = load.traction
            fun = tr if callable(tr) else (lambda x, t=np.asarray(tr, float): t.reshape(3, *([1] * (x.ndim - 1))) * np.ones_like(x[:1]))
            fl = _facet_load(mesh, facets, fun)
        f += fl
    fixed, labels = [], []
    for s in supports:
        comps = validate_components(s.components, 3, type(s).__name__)
        sd = basis.get_dofs(select_faces(mesh, s.where)).all()
        dofs = (3 * sd[:, None] + np.array(comps)[None, :]).ravel()
        fixed.append(dofs)
        labels.append((s.name, dofs))
    u, solve_info = solve_constrained(K, f, np.concatenate(fixed), solver=solver, dof_coordinates=basis.doflocs)
    info.update(solve_info)
    info["n_dofs"] = int(K.shape[0])
    residual = K @ u - f
    reactions: dict[str, tuple[float, float, float]] = {}
    for name, dofs in labels:
        r = np.zeros_like(u)
        r[dofs] = residual[dofs]
        reactions[name] = tuple(float(v) for v in r.reshape(-1, 3).sum(axis=0))
    return SolidResult(basis, material, u, reactions, info)
