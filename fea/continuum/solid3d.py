"""3D linear elasticity with quadratic (P2, 10-node) tetrahedra.

Linear tetrahedra lock in bending; P2 converges (see pitfalls). Supports and loads are plain data
(dataclasses below); faces are selected by predicates on boundary-face centroids x of shape (3, n)
(mm), as a patch round a point, or as a cylindrical hole wall (``boundary3d``, which also holds the
bearing-pressure derivation). The result, its stress recovery and the solve are shared with the
2D model (``base``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from skfem import MeshTet

from ..errors import InputError
from . import boundary3d as bd3
from .assembly import assemble_stiffness
from .base import ContinuumResult, p2_basis, supported_system, vector_dofs
from .materials import IsotropicMaterial
from .mirror import MirrorPlane

Predicate = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class FaceClamp:
    """Fix `components` on boundary faces whose centroids satisfy `where`."""

    where: Predicate
    components: tuple[int, ...] = (0, 1, 2)
    name: str = "clamp"


@dataclass(frozen=True)
class PatchClamp:
    """Fix `components` on the boundary faces within `radius` of `point` (by their centroids), and
    always on the faces round the boundary vertex nearest to it (``boundary3d.patch_faces``), so the
    patch holds whatever the mesh size."""

    point: tuple[float, float, float]
    radius: float
    components: tuple[int, ...] = (0, 1, 2)
    name: str = "patch"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.radius) and self.radius >= 0):
            raise InputError(f"PatchClamp radius={self.radius!r} mm is invalid: must be finite and >= 0")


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


@dataclass(frozen=True)
class CylinderTorque:
    """Moment (N mm, right-handed about `axis`) on the cylindrical hole wall (axis_point, axis,
    radius) as a uniform tangential shear whose moment on the faceted wall is exact."""

    axis_point: tuple[float, float, float]
    axis: tuple[float, float, float]
    radius: float
    moment: float
    rel_tol: float = 0.02  # wall nodes may sit this fraction of r off the nominal radius

    def __post_init__(self) -> None:
        if not math.isfinite(self.moment):
            raise InputError(f"CylinderTorque moment={self.moment!r} N mm is invalid: must be finite")
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise InputError(f"CylinderTorque radius={self.radius!r} mm is invalid: must be finite and > 0")


Support = FaceClamp | PatchClamp
Load = FaceTraction | FaceForce | CylinderBearingLoad | CylinderTorque


@dataclass
class SolidResult(ContinuumResult):
    """A solved 3D model. With ``mirror`` it is the half of a mirror-symmetric body (see ``mirror``):
    its mesh, dofs and stress arrays are the half's, while ``reactions``, the point queries
    (``displacement_at``, ``stress_at``), the peaks and ``mean_displacement`` answer for the whole
    body."""

    mirror: MirrorPlane | None = None

    KIND = "solid_p2_tet"

    def boundary_faces(self) -> np.ndarray:
        """The whole body's boundary faces that the mesh holds (a half's, less those on the plane)."""
        return _boundary(self.mesh, self.mirror)

    def mean_displacement(self, where: Predicate) -> np.ndarray:
        """Area-weighted mean displacement (3,) over the boundary faces selected by `where`."""
        boundary = self.boundary_faces()
        if self.mirror is None:
            return bd3.mean_over_faces(self.mesh, bd3.select_faces(self.mesh, where, boundary), self.u)
        centroids = self.mesh.p[:, self.mesh.facets[:, boundary]].mean(axis=1)
        direct = np.asarray(where(centroids), dtype=bool)
        twins = np.asarray(where(self.mirror.reflect(centroids)), dtype=bool)  # the other half's faces
        if not (direct.any() or twins.any()):
            raise InputError("face selection `where` is invalid: it matched no boundary face")
        total, area = np.zeros(3), 0.0
        for chosen, mirrored in ((direct, False), (twins, True)):
            if chosen.any():
                integral, a = bd3.integral_over_faces(self.mesh, boundary[chosen], self.u)
                if mirrored:
                    integral = self.mirror.reflect(integral[:, None], vector=True)[:, 0]
                total, area = total + integral, area + a
        return total / area

    def displacement_at(self, points) -> np.ndarray:
        if self.mirror is None:
            return super().displacement_at(points)
        folded, mirrored = self.mirror.fold(points)
        return self.mirror.unfold_vectors(super().displacement_at(folded), mirrored)

    def stress_at(self, points, recovery: str = "averaged") -> np.ndarray:
        if self.mirror is None:
            return super().stress_at(points, recovery)
        folded, mirrored = self.mirror.fold(points)
        return self.mirror.unfold_stresses(super().stress_at(folded, recovery), mirrored)

    def _von_mises_points(self, averaged: bool) -> tuple[np.ndarray, np.ndarray]:
        vm, coords = super()._von_mises_points(averaged)
        if self.mirror is None:
            return vm, coords
        return np.concatenate([vm, vm]), np.hstack([coords, self.mirror.reflect(coords)])

    def _extra_dict(self) -> dict:
        return {} if self.mirror is None else {"mirror": self.mirror.to_dict()}


def _boundary(mesh: MeshTet, mirror: MirrorPlane | None, plane: np.ndarray | None = None) -> np.ndarray:
    """The whole body's boundary faces in ``mesh``: a half's less its faces on the plane (``plane``, if
    found already)."""
    facets = mesh.boundary_facets()
    if mirror is None:
        return facets
    return np.setdiff1d(facets, mirror.plane_faces(mesh) if plane is None else plane)


# the share of a load that a half model carries: a total (force, moment) is split between the halves,
# a traction (per area) is not
def _share(load, mirror: MirrorPlane | None) -> float:
    return 1.0 if mirror is None or isinstance(load, FaceTraction) else 0.5


def _load_vector(mesh: MeshTet, load, info: dict, boundary: np.ndarray | None = None) -> np.ndarray:
    if isinstance(load, CylinderBearingLoad):
        f, info["bearing_scale"] = bd3.bearing_vector(mesh, load.axis_point, load.axis, load.radius, load.force,
                                                     load.direction, load.rel_tol, boundary)
        return f
    if isinstance(load, CylinderTorque):
        faces = bd3.cylinder_faces(mesh, load.axis_point, load.axis, load.radius, load.rel_tol, boundary)
        return bd3.torque_vector(mesh, faces, load.axis_point, load.axis, load.moment)
    facets = bd3.select_faces(mesh, load.where, boundary)
    if isinstance(load, FaceForce):
        return bd3.face_force(mesh, facets, load.force)
    tr = load.traction
    return bd3.face_load(mesh, facets, tr if callable(tr) else bd3.uniform(tr))


def _support_faces(mesh: MeshTet, s, boundary: np.ndarray) -> np.ndarray:
    if isinstance(s, PatchClamp):
        return bd3.patch_faces(mesh, s.point, s.radius, boundary)
    return bd3.select_faces(mesh, s.where, boundary)


MIRROR_SUPPORT = "mirror plane"


def solve_solid(
    mesh: MeshTet,
    material: IsotropicMaterial,
    supports: Sequence[Support],
    loads: Sequence[Load],
    solver: str = "auto",
    mirror: MirrorPlane | None = None,
) -> SolidResult:
    """Assemble (einsum, P2), constrain and solve a 3D elastic model; MPa and mm.

    With ``mirror``, ``mesh`` is the half on the plane's positive side of a body that, with its
    supports and loads, is its own mirror image about the plane; ``supports`` and ``loads`` are the
    whole body's (each load's total is shared equally by the halves), and the result answers for the
    whole body (see ``SolidResult``)."""
    if not supports:
        raise InputError("supports=[] is invalid: at least one FaceClamp is needed to remove rigid-body motion")
    plane = None
    if mirror is not None:
        mirror.check_half(mesh)
        if any(s.name == MIRROR_SUPPORT for s in supports):
            raise InputError(f"support name={MIRROR_SUPPORT!r} is invalid with a MirrorPlane: the plane's own "
                             "support has that name; name it otherwise")
        plane = mirror.plane_faces(mesh)
    boundary = _boundary(mesh, mirror, plane)
    basis = p2_basis(mesh)
    K = assemble_stiffness(basis, material.solid_matrix())
    f = np.zeros(K.shape[0])
    info: dict = {}
    for load in loads:
        f += _share(load, mirror) * _load_vector(mesh, load, info, boundary)
    fixed = [(s.name, vector_dofs(basis.get_dofs(_support_faces(mesh, s, boundary)).all(), s.components, 3,
                                  type(s).__name__))
             for s in supports]
    if mirror is not None:
        fixed.append((MIRROR_SUPPORT, vector_dofs(basis.get_dofs(plane).all(), (mirror.axis,), 3, "MirrorPlane")))
    system = supported_system(basis, K, f, fixed, solver)
    del K  # the reduced system is all the solve needs: 77 MB less at the factorisation, 88k dofs
    u, reactions, solve_info = system.solve()
    if mirror is not None:
        reactions = {name: mirror.whole_body_reaction(r) for name, r in reactions.items() if name != MIRROR_SUPPORT}
    info.update(solve_info)
    return SolidResult(basis=basis, material=material, u=u, reactions=reactions, solver_info=info, mirror=mirror)
