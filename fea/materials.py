"""Isotropic linear-elastic materials for frame and continuum analysis.

Units: moduli and strengths in MPa (N/mm^2), density in g/cm^3.

The table holds typical, not guaranteed, values: FDM parts vary with print settings and are weaker
across layers than along them (interlayer strength is often quoted at 50-70 % of in-plane), so
treat the strengths as in-plane upper estimates and override them with measured values.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, fields, replace

from .errors import InputError, InputTypeError

__all__ = ["Material", "MATERIALS", "material", "material_names"]


@dataclass(frozen=True)
class Material:
    """A validated isotropic material; build through :func:`material` or directly."""

    name: str
    E: float  # Young's modulus, MPa
    nu: float  # Poisson's ratio
    yield_strength: float  # MPa
    uts: float  # ultimate tensile strength, MPa
    density: float  # g/cm^3

    def __post_init__(self) -> None:
        _check_positive_finite("E", self.E, "MPa")
        _check_positive_finite("yield_strength", self.yield_strength, "MPa")
        _check_positive_finite("uts", self.uts, "MPa")
        _check_positive_finite("density", self.density, "g/cm^3")
        nu = _as_float("nu", self.nu)
        if not (0.0 <= nu < 0.5):
            raise InputError(
                f"nu = {self.nu!r} is out of range: Poisson's ratio must satisfy 0 <= nu < 0.5"
            )
        if self.uts < self.yield_strength:
            raise InputError(
                f"uts = {self.uts!r} MPa is below yield_strength = {self.yield_strength!r} MPa: "
                "uts must be >= yield_strength"
            )

    @property
    def G(self) -> float:
        """Shear modulus E / (2 (1 + nu)), MPa."""
        return self.E / (2.0 * (1.0 + self.nu))


def _as_float(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputTypeError(f"{name} = {value!r} must be a real number")
    return float(value)


def _check_positive_finite(name: str, value: object, unit: str) -> None:
    v = _as_float(name, value)
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"{name} = {value!r} {unit} is out of range: must be finite and > 0")


# Sources (typical datasheet values; check against the filament actually used):
# - PLA: E, yield and UTS are the values of Herath, Gopura & Lalitharatne (2018), section 6
#   (3.5 GPa, 70 MPa, 73 MPa). nu = 0.36 is the value commonly used for PLA in FE studies;
#   density 1.24 g/cm^3 is NatureWorks Ingeo 4043D's datasheet value.
# - PETG: Eastman Eastar 6763 copolyester datasheet: tensile modulus ~2100 MPa, tensile stress
#   at yield ~50 MPa, density 1.27 g/cm^3; UTS ~53 MPa and nu = 0.38 are typical filament
#   vendor / handbook values for amorphous PET copolymers.
# - Nylon (PA12-like): Evonik Vestamid L / EOS PA 2200 datasheets give a tensile modulus of
#   1400-1800 MPa and a yield stress of 45-50 MPa; density 1.01 g/cm^3 is bulk PA12; nu = 0.39
#   is a typical handbook value for polyamides.
# - Nylon monofilament (actuation string): drawn PA6 / PA66 monofilament has a modulus of
#   about 2-3 GPa and a tensile strength of about 500-900 MPa (a 0.30 mm fishing line rated
#   ~5 kg breaks at ~700 MPa); knots lose 10-50 % of that, so UTS = 600 MPa and a
#   conservative "yield" (onset of permanent set) of 300 MPa are used. Density 1.14 g/cm^3 (PA6).
MATERIALS: dict[str, Material] = {
    m.name: m
    for m in (
        Material("PLA", E=3500.0, nu=0.36, yield_strength=70.0, uts=73.0, density=1.24),
        Material("PETG", E=2100.0, nu=0.38, yield_strength=50.0, uts=53.0, density=1.27),
        Material("nylon", E=1700.0, nu=0.39, yield_strength=45.0, uts=48.0, density=1.01),
        Material(
            "nylon_monofilament", E=2500.0, nu=0.39, yield_strength=300.0, uts=600.0,
            density=1.14,
        ),
    )
}

_OVERRIDABLE = tuple(f.name for f in fields(Material))


def material_names() -> tuple[str, ...]:
    """Names accepted by :func:`material`."""
    return tuple(MATERIALS)


def material(name: str = "PLA", **overrides: float) -> Material:
    """Material ``name`` from the table (case-insensitive), with user ``overrides`` applied.

    Example: ``material("PLA", yield_strength=40.0)`` for measured cross-layer strength.
    Unknown names and out-of-range values raise ``ValueError`` with a one-line message.
    """
    by_lower = {k.lower(): k for k in MATERIALS}
    key = by_lower.get(str(name).lower())
    if key is None:
        close = difflib.get_close_matches(str(name).lower(), list(by_lower), n=1, cutoff=0.3)
        hint = f"; did you mean {by_lower[close[0]]!r}?" if close else ""
        raise InputError(
            f"material name = {name!r} is unknown: valid names are {', '.join(MATERIALS)}{hint}"
        )
    unknown = sorted(set(overrides) - set(_OVERRIDABLE))
    if unknown:
        raise InputError(
            f"material override {unknown[0]!r} is unknown: valid overrides are "
            f"{', '.join(_OVERRIDABLE)}"
        )
    return replace(MATERIALS[key], **overrides)
