"""Planar cuts through solids: the cross-sections a beam model of a part needs.

A cut is described by a point on the plane, the plane normal (the beam axis) and an in-plane
"depth" direction; the result is a list of polygons ``(outer, holes)`` in section coordinates
``(v, u)``: u along the depth direction, v = u x normal (across the width), both in mm from the
point. The order (v, u) is the (x, y) convention of a beam section whose depth is y.
"""

from __future__ import annotations

import numpy as np
import shapely
from manifold3d import CrossSection, Manifold

from linkfinger.cad.errors import InputError


class CutError(InputError):
    """A cut misses the solid or is ill-defined (one-line message)."""


def _frame(normal, depth) -> np.ndarray:
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    u = np.asarray(depth, dtype=float)
    u = u - n * np.dot(u, n)
    if np.linalg.norm(u) < 1e-12:
        raise CutError("cut: the depth direction is parallel to the plane normal")
    u = u / np.linalg.norm(u)
    v = np.cross(u, n)
    return np.vstack([v, u, n])  # rows: section x (v), section y (u), plane normal (z)


def cut(solid: Manifold, point, normal, depth, half_depth: float | None = None) -> list[tuple[np.ndarray, list]]:
    """Polygons of ``solid`` cut by the plane through ``point`` normal to ``normal``.

    ``half_depth`` keeps only the part of the cut within that distance of the point along u
    (e.g. one lug of a part whose body the same plane also crosses).
    """
    rotation = _frame(normal, depth)
    offset = -rotation @ np.asarray(point, dtype=float)
    local = solid.transform(np.hstack([rotation, offset[:, None]]).tolist())
    section = local.slice(0.0)
    if half_depth is not None:
        (x0, y0), (x1, y1) = (np.asarray(b) for b in _bounds(section))
        span = 2.0 * (abs(x0) + abs(x1) + 1.0)
        window = CrossSection.square((span, 2.0 * half_depth), center=True)
        section = CrossSection.batch_boolean([section, window], _intersect_op())
    polygons = assemble_rings(section.to_polygons())
    if not polygons:
        raise CutError(f"cut at {tuple(np.round(point, 3))} normal {tuple(np.round(normal, 3))} misses the solid")
    return polygons


def _intersect_op():
    from manifold3d import OpType

    return OpType.Intersect


def _bounds(section: CrossSection):
    b = section.bounds()
    return (b[0], b[1]), (b[2], b[3])


def assemble_rings(rings) -> list[tuple[np.ndarray, list]]:
    """Group rings into (outer, holes): counter-clockwise rings are outers, clockwise ones holes."""
    outers, holes = [], []
    for ring in rings:
        ring = np.asarray(ring, dtype=float)
        if ring.shape[0] < 3:
            continue
        area = 0.5 * np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1])
        (outers if area > 0 else holes).append(ring)
    polygons = [(outer, []) for outer in outers]
    shapes = [shapely.Polygon(outer) for outer in outers]
    for hole in holes:
        probe = shapely.Point(hole.mean(axis=0)) if shapely.Polygon(hole).contains(
            shapely.Point(hole.mean(axis=0))) else shapely.Polygon(hole).representative_point()
        owners = [i for i, s in enumerate(shapes) if s.contains(probe)]
        if owners:
            smallest = min(owners, key=lambda i: shapes[i].area)
            polygons[smallest][1].append(hole)
    return polygons
