"""The parameters a designer may change to make a design pass, their values and their valid ranges.

Geometry (``parts.*``), printing (``print.*``) and the material's strengths and stiffness
(``material.*``): not the loads, the gate's own settings (``check.*``), the analysis options
(``fea.*``), mesh resolutions (``parts.segments``, ``parts.fillet_steps``, ``parts.sweep_step_deg``)
or the thresholds the print-readiness checks hold a part to (``parts.min_wall``,
``parts.motion_clearance``, ``print.min_hole_diameter``, ...). The linkage is the paper's mechanism:
changing it changes the finger's motion, not only its strength, so it is not offered either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from linkfinger.cad.params import parameter_fields
from linkfinger.pipeline.config.loader import apply_override, sections
from linkfinger.pipeline.errors import BAD_INPUT, FAILED_ANALYSIS

DESIGN_PARAMETERS = (
    "parts.width", "parts.height", "parts.tongue_width", "parts.axial_clearance", "parts.pin_diameter",
    "parts.pin_clearance", "parts.string_channel_diameter", "parts.loop_hole_diameter", "parts.lug_radius",
    "parts.fillet_radius", "parts.corner_fillet_radius", "parts.pad_radius",
    "print.nozzle_diameter", "print.perimeters", "print.layer_height", "print.infill_fraction", "print.solid_layers",
    "material.in_layer_strength", "material.across_layer_strength", "material.interlayer_shear_strength",
    "material.yield_strength", "material.uts", "material.E",
)

# A suggestion keeps the parameter within this factor of its value (and inside its declared range):
# a strength declared up to 1e5 MPa could always "pass" a design, but no printed material is ten
# times stronger than another, and a part three times as thick is another design.
MAX_FACTOR = 2.0

# where an automatic material value comes from: the printed-strength table or the bulk table
_PRINTED = {"in_layer_strength": "in_layer", "across_layer_strength": "across_layer",
            "interlayer_shear_strength": "interlayer_shear"}
_BULK = ("E", "nu", "yield_strength", "uts", "density")


@dataclass(frozen=True)
class Parameter:
    key: str  # "parts.tongue_width"
    value: float  # the design's (an automatic material value resolved from its table)
    unit: str
    low: float  # the searched range: the declared one (open bounds moved just inside), within
    high: float  # MAX_FACTOR of the value
    integer: bool
    automatic: bool  # the design leaves it to the material table
    declared: tuple[float, float] = (-math.inf, math.inf)

    @property
    def scale(self) -> float:
        """What a relative change is relative to: the value, or 1 unit when it is 0."""
        return abs(self.value) if self.value != 0.0 else 1.0

    def clip(self, value: float) -> float:
        return min(max(value, self.low), self.high)


def _field(config, key: str):
    section, name = key.split(".")
    obj = sections(config)[section]
    return obj, next(f for f in parameter_fields(obj) if f.name == name)


def parameter(config, key: str) -> Parameter:
    """The parameter ``key`` of ``config`` with its value and declared range."""
    obj, f = _field(config, key)
    meta, name = f.metadata, f.name
    value = getattr(obj, name)
    automatic = value is None
    if automatic:
        value = (getattr(config.material.resolve_printed(), _PRINTED[name]) if name in _PRINTED
                 else getattr(config.material.resolve(), name))
    integer = meta["kind"] is int

    def inside(bound, sign):  # an open bound: the nearest value the declaration accepts
        if integer:
            return bound + sign
        return bound + sign * max(1e-9, 1e-6 * abs(bound))

    low = meta["ge"] if meta.get("ge") is not None else (
        inside(meta["gt"], 1) if meta.get("gt") is not None else -math.inf)
    high = meta["le"] if meta.get("le") is not None else (
        inside(meta["lt"], -1) if meta.get("lt") is not None else math.inf)
    value = float(value)
    searched = (max(low, value / MAX_FACTOR), min(high, value * MAX_FACTOR)) if value > 0.0 else (low, high)
    if integer:
        searched = (math.ceil(searched[0]), math.floor(searched[1]))
    return Parameter(key, value, meta.get("unit", ""), float(searched[0]), float(searched[1]), integer, automatic,
                     (float(low), float(high)))


def with_value(config, p: Parameter, value: float):
    """(``config`` with ``p`` set to ``value``, None) or (None, why it is not a valid design)."""
    value = int(round(value)) if p.integer else float(value)
    try:
        return apply_override(config, p.key, value, source="what to change"), None
    except BAD_INPUT as exc:
        return None, str(exc)


def valid_limit(config, p: Parameter, bad: float, good: float | None = None, tolerance: float = 1e-3):
    """(the value nearest ``bad``, an invalid design, on the way from ``good``, default the design's
    own value, that still makes a valid design, why just beyond it is not): the parameter's
    cross-field limit (e.g. the tongue must fit its fork), by bisection to ``tolerance`` of its scale."""
    good = p.value if good is None else good
    while abs(bad - good) > tolerance * p.scale and (not p.integer or abs(bad - good) > 1):
        middle = 0.5 * (good + bad)
        if p.integer:
            middle = math.floor(middle) if bad < good else math.ceil(middle)
            if middle in (good, bad):
                break
        if with_value(config, p, middle)[0] is None:
            bad = middle
        else:
            good = middle
    return good, with_value(config, p, bad)[1]


REFUSED = BAD_INPUT + FAILED_ANALYSIS  # a design the analysis refuses is not a candidate
