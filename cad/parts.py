"""Part (solid-model) parameters of the three phalanges, with their cross-field checks.

The linkage (cad.design.Linkage) fixes where the joints and anchor points are; these parameters fix
how big the printed bodies, lugs and holes are around them. Hardware sizes (pin, string, rubber
loop) are absolute and do not follow a scaled linkage.

Joint convention: at each joint the *proximal* part is the fork (two outer cheeks) and the distal
part is the tongue (middle layer of thickness ``tongue_width``): proximal phalanx = fork at B,
intermediate = tongue at B and fork at H, distal = tongue at H. The lugs reaching C/E, D/F and G/I
are ``tongue_width`` thick and lie in the middle layer, so the lugs at B and H swing inside the
neighbour's fork slot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from linkfinger.cad.params import ParameterError, check_fields, param

_MM = dict(unit="mm")


@dataclass(frozen=True)
class PartParams:
    """Sizes of the printed phalanges (mm) and the mesh resolution."""

    width: float = param(20.0, doc="finger width along z (pin axis direction)", gt=2.0, le=60.0, what="finger width",
                         **_MM)
    height: float = param(
        14.0, doc="bone depth along y (palmar-dorsal); also the boss diameter around each pin",
        gt=2.0, le=60.0, what="bone depth", **_MM,
    )
    tongue_width: float = param(
        10.0, doc="thickness (z) of the tongue at B/H and of the anchor lugs of the intermediate and distal (the "
        "proximal's lugs are full width)", gt=0.5, le=60.0, what="tongue", **_MM
    )
    axial_clearance: float = param(
        0.15, doc="gap (z) between each side of a tongue and its fork cheek", ge=0.0, le=3.0, **_MM
    )
    pin_diameter: float = param(
        3.0, doc="nominal diameter of the joint pins (hardware, not scaled)", gt=0.5, le=20.0, what="pin",
        **_MM
    )
    pin_clearance: float = param(
        0.15, doc="radial gap between a pin and its printed hole", ge=0.0, le=2.0, **_MM
    )
    string_channel_diameter: float = param(
        1.5, doc="diameter of the string channels through the palmar lugs C, D, G",
        gt=0.1, le=10.0, what="string channel", **_MM,
    )
    loop_hole_diameter: float = param(
        2.5, doc="diameter of the rubber-loop holes through the dorsal posts E, F, I",
        gt=0.1, le=10.0, what="loop hole", **_MM,
    )
    lug_radius: float = param(
        4.0, doc="half-width of the anchor lugs (radius of their rounded ends)", gt=0.2, le=20.0, what="lug",
        **_MM
    )
    fillet_radius: float = param(
        1.5, doc="radius of the rounded edges of the bone bodies", ge=0.0, le=20.0, **_MM
    )
    fillet_steps: int = param(4, doc="facets per rounded edge quarter-circle", ge=1, le=32)
    corner_fillet_radius: float = param(
        1.0, doc="radius of the fillets at every inside corner: lug roots, tongue shoulders, fork slot "
        "bottoms (0: sharp corners)", ge=0.0, le=10.0, **_MM,
    )
    pad_radius: float = param(
        5.0, doc="radius of the fingertip pad whose most palmar point is K", gt=0.5, le=40.0, what="fingertip pad",
        **_MM
    )
    motion_clearance: float = param(
        0.4, doc="gap kept between the moving surfaces of neighbouring parts over the range of motion",
        ge=0.0, le=5.0, **_MM,
    )
    motion_margin_deg: float = param(
        2.0, doc="extra joint swing beyond the string stroke cleared at both ends", ge=0.0, le=30.0,
        unit="deg",
    )
    sweep_step_deg: float = param(
        2.0, doc="angular step of the swept cut-outs that clear the moving neighbour", gt=0.05,
        le=10.0, unit="deg",
    )
    min_wall: float = param(
        0.8, doc="thinnest wall allowed beside a hole or in a cheek (2 perimeters of a 0.4 mm nozzle)",
        ge=0.1, le=10.0, what="printed wall", **_MM,
    )
    segments: int = param(48, doc="polygon segments per full circle (holes, bosses)", ge=8, le=1024)

    # ---- derived sizes -------------------------------------------------------------------------
    @property
    def boss_radius(self) -> float:
        return self.height / 2.0

    @property
    def slot_width(self) -> float:
        """z-width of a fork slot: the tongue plus an axial clearance on each side."""
        return self.tongue_width + 2.0 * self.axial_clearance

    @property
    def cheek_thickness(self) -> float:
        return (self.width - self.slot_width) / 2.0

    @property
    def pin_hole_diameter(self) -> float:
        """Nominal (printed, inscribed) diameter of a pin hole."""
        return self.pin_diameter + 2.0 * self.pin_clearance

    @property
    def lug_corner_radius(self) -> float:
        """Corner rounding of the flat lug ends: half the wall left beside the larger lug hole."""
        return 0.5 * (self.lug_radius - max(self.string_channel_diameter, self.loop_hole_diameter) / 2.0)

    @staticmethod
    def circumscribed_radius(diameter: float, segments: int) -> float:
        """Vertex radius of an n-gon whose flats touch the circle of ``diameter``."""
        return diameter / 2.0 / math.cos(math.pi / segments)

    # ---- checks --------------------------------------------------------------------------------
    def validate(self, linkage) -> PartParams:
        """Range-check every field, then the geometric fits that depend on the linkage."""
        check_fields(self, "parts")
        w = self.min_wall
        max_tongue = self.width - 2.0 * self.axial_clearance - 2.0 * w
        if self.tongue_width > max_tongue + 1e-12:
            raise ParameterError(
                "parts.tongue_width", self.tongue_width,
                f"must be <= width - 2 axial_clearance - 2 min_wall = {max_tongue:g} mm "
                "(the tongue must fit its fork with cheeks at least min_wall thick)", "mm",
            )
        max_pin = self.height - 2.0 * self.pin_clearance - 2.0 * w
        if self.pin_diameter > max_pin + 1e-12:
            raise ParameterError(
                "parts.pin_diameter", self.pin_diameter,
                f"must be <= height - 2 pin_clearance - 2 min_wall = {max_pin:g} mm "
                "(the pin hole must leave min_wall in its boss)", "mm",
            )
        lug_wall = min(self.lug_radius, self.tongue_width / 2.0) - w
        for name in ("string_channel_diameter", "loop_hole_diameter"):
            value = getattr(self, name)
            if value / 2.0 > lug_wall + 1e-12:
                raise ParameterError(
                    f"parts.{name}", value,
                    f"must be <= 2 (min(lug_radius, tongue_width / 2) - min_wall) = {2 * lug_wall:g} mm "
                    "(the hole must leave min_wall in its lug)", "mm",
                )
        hole_r = max(self.string_channel_diameter, self.loop_hole_diameter) / 2.0
        arms = {n: getattr(linkage, n) for n in ("AC", "AE", "BD", "BF", "GH", "HI")}
        shortest = min(arms, key=arms.get)
        max_height = 2.0 * (arms[shortest] - hole_r - w)
        if self.height > max_height + 1e-12:
            raise ParameterError(
                "parts.height", self.height,
                f"must be <= 2 (linkage.{shortest} - hole radius - min_wall) = {max_height:g} mm "
                "(string and loop holes at the arm ends must lie outside the bone)", "mm",
            )
        max_fillet = min(self.cheek_thickness, self.boss_radius - self.pin_hole_diameter / 2.0 - w)
        if self.fillet_radius > max_fillet + 1e-12:
            raise ParameterError(
                "parts.fillet_radius", self.fillet_radius,
                f"must be <= min(cheek thickness, boss wall) = {max_fillet:g} mm", "mm",
            )
        max_pad = linkage.JK + self.boss_radius
        if self.pad_radius > max_pad + 1e-12:
            raise ParameterError(
                "parts.pad_radius", self.pad_radius,
                f"must be <= linkage.JK + height / 2 = {max_pad:g} mm (pad centre inside the bone)",
                "mm",
            )
        r = self.corner_fillet_radius
        for limit, formula, why in (
            (self.slot_width / 2.0, "tongue_width / 2 + axial_clearance", "the two fillets at a fork slot bottom "
             "must fit in the slot"),
            ((self.width - self.tongue_width) / 2.0, "(width - tongue_width) / 2", "the fillet at a tongue "
             "shoulder must fit on the shoulder face"),
        ):
            if r > limit + 1e-9:
                shown = math.floor(limit * 1000.0 + 1e-6) / 1000.0  # rounded down: the value quoted is allowed
                raise ParameterError("parts.corner_fillet_radius", r, f"must be <= {formula} = {shown:g} mm ({why})",
                                     "mm")
        # each joint cut steps back one fillet radius from the moving neighbour
        reach = max(arms.values()) + self.lug_radius + self.boss_radius + self.motion_clearance + 2.0 * r
        for name in ("AB", "BH"):
            if getattr(linkage, name) < reach - 1e-12:
                raise ParameterError(
                    f"linkage.{name}", getattr(linkage, name),
                    "must be >= longest arm + lug_radius + height / 2 + motion_clearance + 2 corner_fillet_radius "
                    f"= {reach:g} mm for these parts (the joint features at both ends of the bone must not "
                    "overlap)", "mm",
                )
        if linkage.HJ < self.height - 1e-12:
            raise ParameterError(
                "linkage.HJ", linkage.HJ, f"must be >= parts.height = {self.height:g} mm for these parts",
                "mm",
            )
        self._check_lug_fillets(linkage)
        return self

    def _check_lug_fillets(self, linkage) -> None:
        # the limits come from the lug and bone polygons themselves (see cad.solids_lug_roots)
        from linkfinger.cad.solids_lug_roots import fillet_problem

        problem = fillet_problem(linkage, self)
        if problem is not None:
            raise ParameterError("parts.corner_fillet_radius", self.corner_fillet_radius, problem, "mm")
