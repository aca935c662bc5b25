"""Meshes for continuum FEA.

2D: quality triangulation of a polygon with holes by Shewchuk's Triangle (PyPI
``triangle``), with a global size h and optional local refinement zones.
3D: tetrahedralisation of a closed triangle surface by TetGen (PyPI ``tetgen``) with
quality switches (radius-edge ratio and minimum dihedral angle); without them the
mesh of a CAD-like STL is unusable (see pitfalls).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from skfem import MeshTet, MeshTri

from ..errors import InputError

MIN_ANGLE_DEG = 30.0  # Triangle guarantees termination up to ~33.8 deg


@dataclass(frozen=True)
class Circle:
    """A circular hole (or outline), discretised on the arc at the local mesh size."""

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise InputError(f"Circle radius={self.radius!r} mm is invalid: must be finite and > 0")


@dataclass(frozen=True)
class Refinement:
    """Local size `h` (mm) within `radius` of `center`, growing by `grading` per mm outside."""

    center: tuple[float, float]
    radius: float
    h: float
    grading: float = 0.3

    def __post_init__(self) -> None:
        if not (self.h > 0 and math.isfinite(self.h)):
            raise InputError(f"Refinement h={self.h!r} mm is invalid: must be finite and > 0")
        if not (self.radius >= 0 and math.isfinite(self.radius)):
            raise InputError(f"Refinement radius={self.radius!r} mm is invalid: must be finite and >= 0")
        if not (self.grading > 0):
            raise InputError(f"Refinement grading={self.grading!r} is invalid: must be > 0")


def _size_field(h: float, refinements: Sequence[Refinement]):
    def size(xy: np.ndarray) -> np.ndarray:
        s = np.full(xy.shape[0], h, dtype=float)
        for r in refinements:
            d = np.hypot(xy[:, 0] - r.center[0], xy[:, 1] - r.center[1])
            s = np.minimum(s, r.h + r.grading * np.maximum(d - r.radius, 0.0))
        return s

    return size


def _as_ring(ring, name: str) -> np.ndarray:
    arr = np.asarray(ring, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 3 or not np.all(np.isfinite(arr)):
        raise InputError(f"{name} is invalid: must be a finite (n >= 3, 2) array of mm coordinates, "
                         f"got shape {arr.shape}")
    if np.allclose(arr[0], arr[-1]):
        arr = arr[:-1]
    return arr


def _discretise_ring(ring: np.ndarray, size) -> np.ndarray:
    """Split each polygon edge so that no piece exceeds the local mesh size."""
    nxt = np.roll(ring, -1, axis=0)
    length = np.linalg.norm(nxt - ring, axis=1)
    local = np.minimum(size(ring), size(nxt))
    n_pieces = np.maximum(1, np.ceil(length / local).astype(int))
    pts = [ring[i] + (nxt[i] - ring[i]) * (np.arange(n)[:, None] / n) for i, n in enumerate(n_pieces)]
    return np.vstack(pts)


def _discretise_circle(c: Circle, size) -> np.ndarray:
    cx, cy = c.center
    probe = np.linspace(0, 2 * np.pi, 73)[:-1]
    local = size(np.column_stack([cx + c.radius * np.cos(probe), cy + c.radius * np.sin(probe)])).min()
    n = max(12, int(math.ceil(2 * math.pi * c.radius / local)))
    th = 2 * np.pi * np.arange(n) / n
    return np.column_stack([cx + c.radius * np.cos(th), cy + c.radius * np.sin(th)])


def _snap_to_circles(p: np.ndarray, boundary: np.ndarray, circles: Sequence[tuple[Circle, int]]) -> None:
    """Move the boundary vertices that Triangle inserted on a circle's chords back onto the arc.

    A chord of a circle discretised with n segments lies at most its sag r (1 - cos(pi / n)) inside
    the arc, so boundary vertices within twice that of the arc are on its chords. Only boundary
    vertices move: an interior vertex is never that close to a quality mesh's wall (a sag-based
    tolerance from the mesh size instead grows past the hole itself for a radius below the size)."""
    for c, n in circles:
        d = np.hypot(p[boundary, 0] - c.center[0], p[boundary, 1] - c.center[1])
        tol = 2.0 * c.radius * (1.0 - math.cos(math.pi / n)) + 1e-9 * c.radius
        on = boundary[np.abs(d - c.radius) < tol]
        rel = p[on] - np.asarray(c.center)
        p[on] = np.asarray(c.center) + rel * (c.radius / np.hypot(rel[:, 0], rel[:, 1]))[:, None]


def mesh_polygon(
    outer,
    holes: Sequence = (),
    h: float = 1.0,
    refinements: Sequence[Refinement] = (),
    max_refine_passes: int = 8,
) -> MeshTri:
    """Triangulate the region inside `outer` and outside every hole.

    outer and each hole: an (n, 2) ring of mm coordinates or a `Circle`.
    h: global maximum edge length (mm); refinements: local smaller sizes.
    Returns a linear-geometry scikit-fem MeshTri (use P2 elements on it).
    """
    import shapely.geometry as sg
    import triangle as tr

    if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
        raise InputError(f"h={h!r} mm is invalid: must be finite and > 0")
    size = _size_field(float(h), refinements)
    rings, circles = [], []
    for k, ring in enumerate([outer, *holes]):
        name = "outer" if k == 0 else f"holes[{k - 1}]"
        if isinstance(ring, Circle):
            rings.append(_discretise_circle(ring, size))
            circles.append((ring, len(rings[-1])))
        else:
            rings.append(_discretise_ring(_as_ring(ring, name), size))
    poly = sg.Polygon(rings[0], [r for r in rings[1:]])
    if not poly.is_valid or poly.area <= 0:
        from shapely.validation import explain_validity

        raise InputError(f"outer/holes do not form a valid polygon with holes: {explain_validity(poly)}")

    verts, segs, offset = [], [], 0
    for r in rings:
        n = len(r)
        verts.append(r)
        idx = offset + np.arange(n)
        segs.append(np.column_stack([idx, np.roll(idx, -1)]))
        offset += n
    geometry = {"vertices": np.vstack(verts), "segments": np.vstack(segs)}
    if len(rings) > 1:
        geometry["holes"] = np.array([sg.Polygon(r).representative_point().coords[0] for r in rings[1:]])

    area_of = lambda s: math.sqrt(3.0) / 4.0 * s * s  # noqa: E731 - equilateral triangle of edge s
    out = tr.triangulate(geometry, f"pq{MIN_ANGLE_DEG}a{area_of(h):.10g}")
    for _ in range(max_refine_passes if refinements else 0):
        p, t = out["vertices"], out["triangles"]
        target = area_of(size(p[t].mean(axis=1)))
        e1, e2 = p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]
        area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        if np.all(area <= 1.2 * target):
            break
        out = tr.triangulate(
            {"vertices": p, "triangles": t, "segments": out["segments"], "triangle_max_area": target,
             **({"holes": geometry["holes"]} if "holes" in geometry else {})},
            f"rpq{MIN_ANGLE_DEG}a",
        )
    p = np.array(out["vertices"], dtype=float)
    _snap_to_circles(p, np.unique(np.asarray(out["segments"], dtype=np.int64)), circles)
    return MeshTri(np.ascontiguousarray(p.T), np.ascontiguousarray(np.asarray(out["triangles"], dtype=np.int64).T))


@contextlib.contextmanager
def _silenced_stdout():
    """TetGen's wrapper printf()s progress lines to fd 1; keep library output clean."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def tetrahedralize_surface(
    vertices,
    faces,
    h: float,
    radius_edge_ratio: float = 1.5,
    min_dihedral_deg: float = 15.0,
) -> MeshTet:
    """Quality tetrahedral mesh of a closed, outward-oriented triangle surface.

    h: target maximum edge length (mm), imposed as TetGen's volume bound h^3 / (6 sqrt 2).
    """
    import tetgen
    import trimesh

    if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
        raise InputError(f"h={h!r} mm is invalid: must be finite and > 0")
    if not radius_edge_ratio >= 1.1:
        raise InputError(f"radius_edge_ratio={radius_edge_ratio!r} is invalid: must be >= 1.1")
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int32)
    surface = trimesh.Trimesh(v, f, process=False)
    if not surface.is_watertight:
        raise InputError("surface is invalid: it must be closed (watertight); repair it before meshing")
    if surface.volume <= 0:
        raise InputError(f"surface volume={surface.volume:.6g} mm^3 is invalid: faces must point outwards")
    max_volume = h**3 / (6.0 * math.sqrt(2.0))
    with _silenced_stdout():
        tg = tetgen.TetGen(v, f)
        nodes, elems = tg.tetrahedralize(
            switches=f"pq{radius_edge_ratio:g}/{min_dihedral_deg:g}a{max_volume:.10g}Q"
        )[:2]
    if len(elems) == 0:
        raise InputError("surface could not be tetrahedralised (TetGen returned no elements): "
                         "check for self-intersections")
    return MeshTet(np.ascontiguousarray(np.asarray(nodes, dtype=float).T),
                   np.ascontiguousarray(np.asarray(elems, dtype=np.int64).T))


def load_surface(path: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) of an STL/OBJ/PLY file, loaded without vertex merging."""
    import trimesh

    mesh = trimesh.load(path, force="mesh", process=False)
    mesh.merge_vertices()  # STL stores each triangle separately: weld exact duplicates only
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)
