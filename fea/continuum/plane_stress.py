"""2D plane-stress linear elasticity with quadratic (P2) triangles.

Supports and loads are plain data (dataclasses below); `where` predicates take an
array x of shape (2, n) (mm) and return a boolean array, like scikit-fem's. The result, its
stress recovery and the solve are shared with the 3D model (``base``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from skfem import CellBasis, MeshTri

from ..errors import InputError
from . import boundary2d as bd
from .assembly import assemble_stiffness
from .base import ContinuumResult, p2_basis, supported_system, vector_dofs
from .materials import IsotropicMaterial, von_mises_plane_stress
from .recovery import quadrature_stress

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
            raise InputError(f"BearingLoad force={self.force!r} N is invalid: must be finite and >= 0 "
                             "(use direction_deg to reverse)")


@dataclass(frozen=True)
class HoleTorque:
    """Moment (N mm, counter-clockwise) on the hole wall (center, radius): a uniform tangential
    shear whose moment on the meshed wall chords is exactly `moment` (``boundary2d.wall_torque``)."""

    center: tuple[float, float]
    radius: float
    moment: float

    def __post_init__(self) -> None:
        if not math.isfinite(self.moment):
            raise InputError(f"HoleTorque moment={self.moment!r} N mm is invalid: must be finite")


@dataclass(frozen=True)
class PatchForce:
    """Force (N) on the boundary edges whose midpoints lie within `radius` of `point`, spread so
    that on the meshed edges its resultant is the force and its moment about the point is zero
    (``boundary2d.patch_traction``): a point load on a curved, unevenly meshed contact patch."""

    point: tuple[float, float]
    force: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        if not all(math.isfinite(v) for v in self.force) or not (math.isfinite(self.radius) and self.radius > 0):
            raise InputError(f"PatchForce force={self.force!r} N, radius={self.radius!r} mm is invalid: "
                             "must be finite, with radius > 0")


Support = EdgeClamp | RegionClamp | PointSupport | PinnedHole
Load = EdgeTraction | EdgePressure | BearingLoad | HoleTorque | PatchForce


@dataclass
class PlaneStressResult(ContinuumResult):
    thickness: float = 1.0  # mm, the plate's

    KIND = "plane_stress_p2"

    def quadrature_von_mises(self) -> tuple[np.ndarray, np.ndarray]:
        """(coordinates (2, nel, nq), von Mises (nel, nq)) at the stiffness quadrature points."""
        xy, stress = quadrature_stress(self.basis, self.u, self.stress_matrix())
        return xy, von_mises_plane_stress(stress)

    def _extra_dict(self) -> dict:
        return {"thickness_mm": self.thickness}


def _support_dofs(basis: CellBasis, s) -> np.ndarray:
    if isinstance(s, EdgeClamp):
        facets = bd.boundary_edges(basis, s.where)
        sd = np.unique(bd.edge_scalar_dofs(basis, facets))
    elif isinstance(s, RegionClamp):
        sd = np.flatnonzero(np.asarray(s.where(basis.doflocs), dtype=bool))
    else:
        p = np.asarray(s.point, dtype=float).reshape(2, 1)
        vertex = int(np.argmin(np.linalg.norm(basis.mesh.p - p, axis=0)))
        sd = basis.nodal_dofs[0, [vertex]]
    dofs = vector_dofs(sd, s.components, 2, type(s).__name__)
    if sd.size == 0:
        raise InputError(f"support {s.name!r} is invalid: its selection matched no node of the mesh")
    return dofs


def _load_vector(basis: CellBasis, load, thickness: float) -> np.ndarray:
    if isinstance(load, BearingLoad):
        return bd.bearing_load(basis, load.center, load.radius, load.force, math.radians(load.direction_deg), thickness)
    if isinstance(load, HoleTorque):
        facets = bd.hole_edges(basis, load.center, load.radius)
        traction = bd.wall_torque(basis, facets, load.center, load.moment, thickness)
        return bd.edge_load(basis, facets, traction, thickness)
    if isinstance(load, PatchForce):
        facets, traction = bd.patch_traction(basis, load.point, load.force, load.radius, thickness)
        return bd.edge_load(basis, facets, traction, thickness)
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
    labelled = []
    for s in supports:
        if isinstance(s, PinnedHole):
            direction = None if s.reaction_direction_deg is None else math.radians(s.reaction_direction_deg)
            labelled.append((s.name, bd.pin_constraint_rows(basis, s.center, s.radius, direction)))
        else:
            labelled.append((s.name, _support_dofs(basis, s)))
    u, reactions, info = supported_system(basis, K, f, labelled, solver).solve()
    return PlaneStressResult(basis=basis, material=material, u=u, reactions=reactions, solver_info=info,
                             thickness=float(thickness))
