"""Local wall thickness of a closed triangle mesh by ray casting (embree when installed)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from linkfinger.cad.errors import InputError
from linkfinger.cad.print_settings import _require_range

#: Wall-thickness rays start this far inside the surface so they cannot hit their own face; the
#: offset is added back to the measured distance.
RAY_START_OFFSET = 1e-3


def ray_intersector(mesh: trimesh.Trimesh):
    """Embree intersector when embreex is installed, else trimesh's (much slower) numpy engine."""
    try:
        from trimesh.ray.ray_pyembree import RayMeshIntersector
        return RayMeshIntersector(mesh), "embree"
    except ImportError:
        from trimesh.ray.ray_triangle import RayMeshIntersector
        return RayMeshIntersector(mesh), "numpy (embreex not installed: ~500x slower)"


@dataclass(frozen=True)
class WallThickness:
    minimum: float | None  # mm; None when no ray found the opposite wall
    thin_area: float  # mm^2 of surface whose local thickness is below the limit
    sampled_area: float  # mm^2 of surface whose rays hit (weights of missed rays are dropped)
    samples: int
    missed: int
    engine: str


def measure_wall_thickness(mesh: trimesh.Trimesh, limit: float, samples_per_mm2: float = 4.0,
                           max_samples: int = 200_000, seed: int = 0) -> WallThickness:
    """Local thickness = distance along -normal from a surface point to the next surface.

    Every face gets its centroid plus extra seeded-random points in proportion to its area
    (``samples_per_mm2``, thinned to ``max_samples`` overall); each point carries its face's area
    divided by the face's point count, so ``thin_area`` is an area-weighted estimate.
    """
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"mesh = {type(mesh).__name__} must be a trimesh.Trimesh with at least one face")
    _require_range("limit", limit, 0.0, 1e3)
    _require_range("samples_per_mm2", samples_per_mm2, 0.0, 1e4)
    _require_range("max_samples", max_samples, 1, 10_000_000, integer=True)
    # degenerate faces have no normal to cast along; they carry no area either
    areas = np.where(np.linalg.norm(mesh.face_normals, axis=1) > 0.5, mesh.area_faces, 0.0)
    n_faces = int(np.count_nonzero(areas))
    density = min(samples_per_mm2, max(max_samples - n_faces, 0) / max(areas.sum(), 1e-300))
    per_face = np.where(areas > 0, 1 + np.floor(areas * density), 0).astype(np.int64)
    face = np.repeat(np.arange(len(areas)), per_face)
    rng = np.random.default_rng(seed)
    r1, r2 = np.sqrt(rng.random(len(face))), rng.random(len(face))
    bary = np.column_stack([1 - r1, r1 * (1 - r2), r1 * r2])
    bary[np.r_[True, face[1:] != face[:-1]]] = 1.0 / 3.0
    points = np.einsum("sk,ski->si", bary, mesh.triangles[face])
    directions = -mesh.face_normals[face]
    intersector, engine = ray_intersector(mesh)
    hit_face, hit_ray, locations = intersector.intersects_id(
        points + RAY_START_OFFSET * directions, directions, multiple_hits=False, return_locations=True)
    thickness = np.linalg.norm(locations - points[hit_ray], axis=1)
    weight = (areas / np.maximum(per_face, 1))[face[hit_ray]]
    return WallThickness(float(thickness.min()) if len(thickness) else None,
                         float(weight[thickness < limit].sum()), float(weight.sum()),
                         len(face), len(face) - len(hit_ray), engine)
