"""FDM printer and material settings the print-readiness checks read (PLA on a 0.4 mm nozzle)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linkfinger.cad.errors import InputError
from linkfinger.cad.params import param

ORIENTATIONS = ("flat", "auto")
# cad knows no materials: a PrintSettings used on its own, with no filament density set, weighs
# PLA (the default material). The pipeline sets the density from the material it analyses.
PLA_DENSITY = 1.24  # g/cm^3


class PrintSettingsError(InputError):
    """A PrintSettings field is outside its valid range."""


@dataclass(frozen=True)
class PrintSettings:
    """FDM printer and material assumptions for the checks (PLA on a 0.4 mm nozzle)."""

    nozzle_diameter: float = param(0.4, unit="mm", ge=0.1, le=2.0,
                                   doc="nozzle diameter, also taken as the perimeter line width")
    perimeters: int = param(2, ge=1, le=20, doc="outline loops per wall; min wall = perimeters x nozzle")
    layer_height: float = param(0.2, unit="mm", ge=0.01, le=1.6,
                                doc="layer height (<= 0.8 x nozzle); 'on the bed' = within one layer")
    build_volume: tuple = param((220.0, 220.0, 250.0), unit="mm", doc="printer build volume [x, y, z]")
    max_overhang_angle: float = param(45.0, unit="deg", ge=0.0, le=89.0,
                                      doc="down-facing faces steeper than this from vertical need support")
    infill_fraction: float = param(1.0, ge=0.0, le=1.0, doc="solid fraction of the interior inside the perimeters")
    solid_layers: int = param(4, ge=0, le=100, doc="solid layers at the top and at the bottom of every part (each)")
    orientation: str = param(
        "flat", choices=ORIENTATIONS,
        doc="how each part lies on the bed: 'flat' = its pin axis (z) vertical, so the finger-plane stresses lie "
            "in the layers (the better of its two faces); 'auto' = the best pose for printing alone (overhang, "
            "support, first layer), whatever it does to strength")
    filament_diameter: float = param(1.75, unit="mm", ge=0.5, le=5.0, doc="filament diameter")
    filament_density: float | None = param(
        None, kind=float, unit="g/cm^3", ge=0.1, le=25.0, doc="filament density, for the mass estimates",
        auto="the material's: material.density if set, else material.name's table value, 1.24 for PLA and "
             "1.27 for PETG")
    # 2.5 nozzle widths: below that the hole perimeter loop leaves (almost) no opening and ooze
    # closes it; such holes are drilled after printing.
    min_hole_diameter: float = param(1.0, unit="mm", ge=0.1, le=50.0,
                                     doc="smallest hole that prints open (at least nozzle_diameter)")
    # Printed flat, the clevis joints need support under the tongue's cut-back and the fork roof
    # (about 300-610 mm^2 per default part); 0 demands support-free parts.
    max_support_area: float = param(800.0, unit="mm^2", ge=0.0, le=1e6,
                                    doc="overhang area a part may need support under (0 = support-free)")
    min_first_layer_area: float = param(10.0, unit="mm^2", ge=0.0, le=1e5,
                                        doc="bed contact below which a part may tip or detach")

    def __post_init__(self):
        self.validate()

    @property
    def density(self) -> float:
        """The filament density used (g/cm^3): as set, else PLA's (see PLA_DENSITY)."""
        return PLA_DENSITY if self.filament_density is None else self.filament_density

    @property
    def min_wall_thickness(self) -> float:
        """Thinnest wall that still gets all perimeters (mm)."""
        return self.perimeters * self.nozzle_diameter

    def validate(self) -> None:
        """Raise PrintSettingsError naming the first field outside its valid range."""
        def check(name, low, high, integer=False, why=""):
            _require_range(name, getattr(self, name), low, high, integer, PrintSettingsError, why)
        check("nozzle_diameter", 0.1, 2.0)
        check("perimeters", 1, 20, integer=True)
        check("layer_height", 0.01, 0.8 * self.nozzle_diameter,
              why=f"at most 0.8 x nozzle_diameter = {self.nozzle_diameter:g} mm: thicker layers do not fuse")
        check("max_overhang_angle", 0.0, 89.0)
        check("infill_fraction", 0.0, 1.0)
        check("solid_layers", 0, 100, integer=True)
        if self.orientation not in ORIENTATIONS:
            raise PrintSettingsError(f"orientation = {self.orientation!r} must be one of "
                                     f"{', '.join(repr(o) for o in ORIENTATIONS)}")
        check("filament_diameter", 0.5, 5.0)
        if self.filament_density is not None:
            check("filament_density", 0.1, 25.0)
        check("min_hole_diameter", self.nozzle_diameter, 50.0,
              why=f"at least nozzle_diameter = {self.nozzle_diameter:g} mm: a narrower hole is under one line wide")
        check("max_support_area", 0.0, 1e6)
        check("min_first_layer_area", 0.0, 1e5)
        if not (isinstance(self.build_volume, (tuple, list)) and len(self.build_volume) == 3):
            raise PrintSettingsError(f"build_volume = {self.build_volume!r} must be a tuple (x, y, z) in mm")
        for axis, size in zip("xyz", self.build_volume):
            _require_range(f"build_volume[{axis}]", size, 1.0, 5000.0, error=PrintSettingsError)


def _require_range(name, value, low, high, integer=False, error=ValueError, why=""):
    """Raise ``error`` unless low <= value <= high (NaN fails), naming the parameter and range (and
    ``why``, for a bound that another setting sets)."""
    kinds = (int, np.integer) if integer else (int, float, np.integer, np.floating)
    if isinstance(value, bool) or not isinstance(value, kinds) or not low <= value <= high:
        raise error(f"{name} = {value!r} must be {'an integer' if integer else 'a number'} "
                    f"in [{low:g}, {high:g}]" + (f" ({why})" if why else ""))
