"""Small result types shared by the 2D and 3D continuum models."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class PeakStress:
    """Largest von Mises value (MPa) and where it occurs (mm)."""

    value: float
    location: tuple[float, ...]

    def to_dict(self) -> dict:
        return {"von_mises_MPa": self.value, "location_mm": list(self.location)}


def peak_in_disc(values: np.ndarray, coords: np.ndarray, center=None, radius: float | None = None) -> PeakStress:
    """Maximum of `values` over points `coords` (dim, n) within `radius` of `center` (all if None)."""
    mask = np.ones(values.size, dtype=bool)
    if center is not None or radius is not None:
        if center is None or radius is None or not radius > 0:
            raise InputError(f"center={center!r}, radius={radius!r} is invalid: give both, with radius > 0 mm")
        c = np.asarray(center, dtype=float).reshape(-1, 1)
        mask = np.linalg.norm(coords - c, axis=0) <= radius
        if not mask.any():
            raise InputError(f"center={tuple(np.ravel(center))}, radius={radius} mm is invalid: "
                             "no mesh node lies within it")
    k = np.flatnonzero(mask)[np.argmax(values[mask])]
    return PeakStress(float(values[k]), tuple(float(v) for v in coords[:, k]))


def validate_components(components, dim: int, owner: str) -> tuple[int, ...]:
    comps = tuple(int(c) for c in components)
    if not comps or any(c not in range(dim) for c in comps) or len(set(comps)) != len(comps):
        raise InputError(f"{owner} components={components!r} is invalid: must be distinct values in 0..{dim - 1}")
    return comps
