"""2D plane-stress linear elasticity with quadratic (P2) triangles.

Supports and loads are plain data (dataclasses below); `where` predicates take an
array x of shape (2, n) (mm) and return a boolean array, like scikit-fem's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from skfem import CellBasis, ElementTriP2, MeshTri

from ..errors import InputError
from . import boundary2d as bd
from .assembly import assemble_stiffness
from .materials import IsotropicMaterial, von_mises_plane_stress
from .recovery import (
    averaged_nodal_stress,
    element_dof_coordinates,
    element_nodal_stress,
    interpolate_nodal,
    quadrature_stress,
    stress_at_points,
)
from .results import PeakStress, peak_in_disc, validate_components
from .solve import solve_constrained

Predicate = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class EdgeClamp:
    """Fix `components` (0 = x, 1 = y) on the boundary edges whose midpoints satisfy `where`."""

    where: Predicate
    components: tuple[int, ...] = (0, 1)
    name: str = "clamp"


@dataclass(frozen=True)
class RegionClamp:
    """Fix `components` of every node (vertex or mid-edge) inside the region `where`."""

    where: Predicate
    components: tuple[int, ...] = (0, 1)
    name: str = "region"


@dataclass(frozen=True)
class PointSupport:
    """Fix `components` of the mesh vertex nearest to `point` (rigid-body removal)."""

    point: tuple[float, float]
    components: tuple[int, ...] = (0, 1)
    name: str = "point"


@dataclass(frozen=True)
class PinnedHole:
    """Pin in a hole: the weighted mean displacement of the hole wall is zero.

    A distributing (RBE3-like) constraint, not a rigid wall: two Lagrange multipliers
    tie the weighted mean (u_x, u_y) of the wall to zero, so the reaction enters as a
    smooth traction whose magnitude follows the weights (uniform, or cos(theta - theta_r)
    on the half facing `reaction_direction_deg`) and whose direction is the reaction's
    (not radial, unlike `BearingLoad`). No node is fixed, so no artificial singularity
    appears; the wall may ovalise. Rotation about the pin stays free: another support
    must remove it.
    """

    center: tuple[float, float]
    radius: float
    reaction_direction_deg: float | None = None
    name: str = "pin"


@dataclass(frozen=True)
class EdgeTraction:
    """Traction vector (MPa) on boundary edges selected by `where`; (tx, ty) or f(x) -> (2, n)."""

    where: Predicate
    traction: tuple[float, float] | Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class EdgePressure:
    """Normal pressure (MPa, positive pushes into the material) on the selected edges."""

    where: Predicate
    pressure: float


@dataclass(frozen=True)
class BearingLoad:
    """Pin load: force (N) in direction `direction_deg` on the hole (center, radius), cosine pressure."""

    center: tuple[float, float]
    radius: float
    force: float
    direction_deg: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.force) and self.force >= 0):
            raise InputError(f"BearingLoad force={self.force!r} N is invalid: must be finite and >= 0 (use direction_deg to reverse)")


Support = EdgeClamp | RegionClamp | PointSupport | PinnedHole
Load = EdgeTraction | EdgePressure | BearingLoad


@dataclass
class PlaneStressResult:
    basis: CellBasis
    material: IsotropicMaterial
    thickness: float
    u: np.ndarray  # interleaved vector dofs (x, y) over P2 scalar dofs
    reactions: dict[str, tuple[float, float]]
    solver_info: dict = field(default_factory=dict)

    @property
    def mesh(self) -> MeshTri:
        return self.basis.mesh

    @property
    def displacement(self) -> np.ndarray:
        """(n_vertices, 2) displacement at mesh vertices (mm)."""
        return self.u.reshape(-1, 2)[self.basis.nodal_dofs[0]]

    def displacement_at(self, points) -> np.ndarray:
        """(2, n) displacement at points (2, n) (mm)."""
        return interpolate_nodal(self.basis, self.u.reshape(-1, 2).T, np.asarray(points, dtype=float))

    def _element_stress(self) -> np.ndarray:
        if not hasattr(self, "_cache_elem"):
            self._cache_elem = element_nodal_stress(self.basis, self.u, self.material.plane_stress_matrix())
        return self._cache_elem

    def nodal_stress(self) -> np.ndarray:
        """(3, N) averaged (xx, yy, xy) stress at every P2 node (MPa)."""
        return averaged_nodal_stress(self.basis, self._element_stress())

    def von_mises_nodal(self) -> np.ndarray:
        return von_mises_plane_stress(self.nodal_stress())

    def quadrature_von_mises(self) -> tuple[np.ndarray, np.ndarray]:
        """(coordinates (2, nel, nq), von Mises (nel, nq)) at the stiffness quadrature points."""
        xy, stress = quadrature_stress(self.basis, self.u, self.material.plane_stress_matrix())
        return xy, von_mises_plane_stress(stress)

    def stress_at(self, points, recovery: str = "averaged") -> np.ndarray:
        """(3, n) stress at points (2, n); recovery 'averaged' (smoothed) or 'element' (raw)."""
        pts = np.asarray(points, dtype=float)
        if recovery == "element":
            return stress_at_points(self.basis, self.u, self.material.plane_stress_matrix(), pts)
        if recovery == "averaged":
            return interpolate_nodal(self.basis, self.nodal_stress(), pts)
        raise InputError(f"recovery={recovery!r} is invalid: must be 'averaged' or 'element'")

    def von_mises_at(self, points, recovery: str = "averaged") -> np.ndarray:
        return von_mises_plane_stress(self.stress_at(points, recovery))

    def peak_von_mises(self, center=None, radius: float | None = None, averaged: bool = False) -> PeakStress:
        """Largest von Mises over element nodes (raw, or averaged) within `radius` of `center`."""
        if averaged:
            vm, xy = self.von_mises_nodal(), self.basis.doflocs
        else:
            vm = von_mises_plane_stress(self._element_stress()).ravel()
            xy = element_dof_coordinates(self.basis).reshape(2, -1)
        return peak_in_disc(vm, xy, center, radius)

    def to_dict(self) -> dict:
        peak = self.peak_von_mises()
        disp = self.displacement
        return {
            "kind": "plane_stress_p2",
            "n_vertices": int(self.mesh.p.shape[1]),
            "n_elements": int(self.mesh.t.shape[1]),
            "n_dofs": int(self.u.size),
            "thickness_mm": self.thickness,
            "material": self.material.to_dict(),
            "max_displacement_mm": float(np.linalg.norm(disp, axis=1).max()),
            "peak_von_mises": peak.to_dict(),
            "reactions_N": {k: list(v) for k, v in self.reactions.items()},
            "solver": dict(self.solver_info),
        }


def p2_basis(mesh: MeshTri) -> CellBasis:
    """Scalar P2 basis with a quadrature exact for the affine P2 stiffness."""
    return CellBasis(mesh, ElementTriP2(), intorder=2)


def _support_dofs(basis: CellBasis, s) -> np.ndarray:
    comps = validate_components(s.components, 2, type(s).__name__)
    if isinstance(s, EdgeClamp):
        facets = bd.boundary_edges(basis, s.where)
        sd = np.unique(bd.edge_scalar_dofs(basis, facets))
    elif isinstance(s, RegionClamp):
        sd = np.flatnonzero(np.asarray(s.where(basis.doflocs), dtype=bool))
    else:
        p = np.asarray(s.point, dtype=float).reshape(2, 1)
        vertex = int(np.argmin(np.linalg.norm(basis.mesh.p - p, axis=0)))
        sd = basis.nodal_dofs[0, [vertex]]
    if sd.size == 0:
        raise InputError(f"support {s.name!r} is invalid: its selection matched no node of the mesh")
    return (2 * sd[:, None] + np.array(comps)[None, :]).ravel()


def _load_vector(basis: CellBasis, load, thickness: float) -> np.ndarray:
    if isinstance(load, BearingLoad):
        return bd.bearing_load(basis, load.center, load.radius, load.force, math.radians(load.direction_deg), thickness)
    facets = bd.boundary_edges(basis, load.where)
    if facets.size == 0:
        raise InputError(f"{type(load).__name__} is invalid: its `where` matched no boundary edge")
    if isinstance(load, EdgeTraction):
        return bd.edge_load(basis, facets, load.traction, thickness)
    return bd.edge_load(basis, facets, -load.pressure * bd.outward_normals(basis, facets), thickness)


def solve_plane_stress(
    mesh: MeshTri,
    material: IsotropicMaterial,
    thickness: float,
    supports: Sequence[Support],
    loads: Sequence[Load],
    solver: str = "auto",
) -> PlaneStressResult:
    """Assemble, constrain and solve a plane-stress P2 model; stresses in MPa, displacements in mm."""
    if not (math.isfinite(thickness) and thickness > 0):
        raise InputError(f"thickness={thickness!r} mm is invalid: must be finite and > 0")
    if not supports:
        raise InputError("supports=[] is invalid: at least one support is needed to remove rigid-body motion")
    basis = p2_basis(mesh)
    K = assemble_stiffness(basis, material.plane_stress_matrix(), thickness)
    f = np.zeros(K.shape[0])
    for load in loads:
        f += _load_vector(basis, load, thickness)
    fixed, rows, labels = [], [], []
    for s in supports:
        if isinstance(s, PinnedHole):
            direction = None if s.reaction_direction_deg is None else math.radians(s.reaction_direction_deg)
            C = bd.pin_constraint_rows(basis, s.center, s.radius, direction)
            rows.append(C)
            labels.append((s.name, C))
        else:
            d = _support_dofs(basis, s)
            fixed.append(d)
            labels.append((s.name, d))
    import scipy.sparse as sp

    C = sp.vstack(rows).tocsr() if rows else None
    fixed_dofs = np.concatenate(fixed) if fixed else np.zeros(0, dtype=np.int64)
    u, info = solve_constrained(K, f, fixed_dofs, constraints=C, solver=solver, dof_coordinates=basis.doflocs)
    residual = K @ u - f  # support reaction forces (N) at constrained dofs
    reactions: dict[str, tuple[float, float]] = {}
    for name, sel in labels:
        if isinstance(sel, np.ndarray):
            r = np.zeros(2 * basis.N)
            r[sel] = residual[sel]
        else:  # pin: the reaction is carried by the wall dofs of the constraint
            mask = np.zeros(2 * basis.N, dtype=bool)
            mask[sel.indices] = True
            r = np.where(mask, residual, 0.0)
        rx, ry = r[0::2].sum(), r[1::2].sum()
        old = reactions.get(name, (0.0, 0.0))
        reactions[name] = (old[0] + float(rx), old[1] + float(ry))
    info["n_dofs"] = int(K.shape[0])
    return PlaneStressResult(basis, material, float(thickness), u, reactions, info)
