"""Mirror symmetry of a 3D model: a body, its supports and its loads that are their own mirror images
about a plane x[axis] = offset are modelled by the half on the plane's positive side, held normal
to the plane on its faces there. The whole body's displacement at a mirrored point is the mirror
image of the half's (the normal component changes sign), and so is its stress (the two shears
that involve the normal change sign); von Mises is the same at both points.

A half has half the unknowns, and a sparse factorisation's fill and time grow faster than the size:
a 46k-dof half of a phalanx against its 88k-dof whole (P2 tetrahedra), a three-level mesh study took
0.43 of the time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from skfem import MeshTet

from ..errors import InputError

# Voigt order (xx, yy, zz, yz, xz, xy): the shears that involve each axis
_SHEARS_WITH = {0: (4, 5), 1: (3, 5), 2: (3, 4)}
# a vertex this close to the plane, relative to the mesh's size, lies on it
PLANE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class MirrorPlane:
    """The plane x[axis] = offset (mm) about which the whole body is its own mirror image."""

    axis: int = 2
    offset: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.axis, bool) or self.axis not in (0, 1, 2):
            raise InputError(f"MirrorPlane axis={self.axis!r} is invalid: must be 0, 1 or 2 (x, y or z)")
        if not (isinstance(self.offset, (int, float)) and math.isfinite(self.offset)):
            raise InputError(f"MirrorPlane offset={self.offset!r} mm is invalid: must be finite")

    def tolerance(self, mesh: MeshTet) -> float:
        """Distance (mm) within which a vertex of ``mesh`` lies on the plane."""
        return PLANE_TOLERANCE * max(float(np.ptp(mesh.p, axis=1).max()), 1.0)

    def check_half(self, mesh: MeshTet) -> None:
        """Raise unless ``mesh`` lies on the positive side of the plane."""
        lowest = float(mesh.p[self.axis].min())
        if lowest < self.offset - self.tolerance(mesh):
            raise InputError(f"mesh is invalid for {self}: it reaches x[{self.axis}] = {lowest:.6g} mm, "
                             f"below the plane at {self.offset:g} mm (give the half on its positive side)")

    def on_plane(self, mesh: MeshTet) -> np.ndarray:
        """Which vertices of ``mesh`` lie on the plane (bool, one per vertex)."""
        return np.abs(mesh.p[self.axis] - self.offset) <= self.tolerance(mesh)

    def plane_faces(self, mesh: MeshTet) -> np.ndarray:
        """The half's boundary faces on the plane (inside the whole body); never empty."""
        facets = mesh.boundary_facets()
        on = np.all(self.on_plane(mesh)[mesh.facets[:, facets]], axis=0)
        if not on.any():
            raise InputError(f"mesh is invalid for {self}: no boundary face lies on the plane "
                             f"x[{self.axis}] = {self.offset:g} mm (give the half cut there)")
        return facets[on]

    def reflect(self, points, vector: bool = False) -> np.ndarray:
        """Mirror images of points (3, n); of vectors (3, n), which do not move with the plane's offset,
        with ``vector``."""
        out = np.array(points, dtype=float)
        out[self.axis] = (0.0 if vector else 2.0 * self.offset) - out[self.axis]
        return out

    def fold(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(the points, those on the negative side mirrored onto the half; which were mirrored)."""
        pts = np.array(points, dtype=float)
        mirrored = pts[self.axis] < self.offset
        pts[:, mirrored] = self.reflect(pts[:, mirrored])
        return pts, mirrored

    def unfold_vectors(self, values: np.ndarray, mirrored: np.ndarray) -> np.ndarray:
        """Vectors (3, n) found at folded points, as they are at the points themselves."""
        out = np.array(values, dtype=float)
        out[self.axis, mirrored] *= -1.0
        return out

    def unfold_stresses(self, values: np.ndarray, mirrored: np.ndarray) -> np.ndarray:
        """Voigt stresses (6, n) found at folded points, as they are at the points themselves."""
        out = np.array(values, dtype=float)
        for s in _SHEARS_WITH[self.axis]:
            out[s, mirrored] *= -1.0
        return out

    def whole_body_reaction(self, half: tuple[float, float, float]) -> tuple[float, float, float]:
        """A support's reaction on the whole body from its half's: twice the in-plane components; the
        normal ones of the two halves cancel."""
        return tuple(0.0 if c == self.axis else 2.0 * float(r) for c, r in enumerate(half))

    def to_dict(self) -> dict:
        return {"axis": self.axis, "offset": self.offset, "model": "half"}
