"""Isotropic linear-elastic material: constitutive matrices and von Mises stress.

Voigt order: 2D (xx, yy, xy); 3D (xx, yy, zz, yz, xz, xy). Shear strains are
engineering strains (gamma = 2 eps), so D maps engineering strain to stress.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class IsotropicMaterial:
    """Young's modulus E (MPa) and Poisson's ratio nu."""

    E: float
    nu: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.E) and self.E > 0.0):
            raise InputError(f"E={self.E!r} MPa is invalid: must be finite and > 0")
        if not (math.isfinite(self.nu) and -1.0 < self.nu < 0.5):
            raise InputError(f"nu={self.nu!r} is invalid: must lie in (-1, 0.5)")

    @property
    def shear_modulus(self) -> float:
        return self.E / (2.0 * (1.0 + self.nu))

    def plane_stress_matrix(self) -> np.ndarray:
        """3x3 plane-stress D (sigma_zz = 0)."""
        E, nu = self.E, self.nu
        c = E / (1.0 - nu * nu)
        return c * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, (1.0 - nu) / 2.0]])

    def solid_matrix(self) -> np.ndarray:
        """6x6 3D isotropic D."""
        E, nu = self.E, self.nu
        lam = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
        mu = self.shear_modulus
        D = np.zeros((6, 6))
        D[:3, :3] = lam
        D[np.arange(3), np.arange(3)] += 2.0 * mu
        D[np.arange(3, 6), np.arange(3, 6)] = mu
        return D

    def to_dict(self) -> dict:
        return asdict(self)


def von_mises_plane_stress(stress: np.ndarray) -> np.ndarray:
    """von Mises of plane stress; `stress` has (xx, yy, xy) on its first axis."""
    sxx, syy, sxy = stress[0], stress[1], stress[2]
    return np.sqrt(np.maximum(sxx * sxx - sxx * syy + syy * syy + 3.0 * sxy * sxy, 0.0))


def von_mises_3d(stress: np.ndarray) -> np.ndarray:
    """von Mises of a 3D state; `stress` has (xx, yy, zz, yz, xz, xy) on its first axis."""
    sxx, syy, szz, syz, sxz, sxy = stress[:6]
    j2 = ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2) / 6.0 + syz**2 + sxz**2 + sxy**2
    return np.sqrt(np.maximum(3.0 * j2, 0.0))
