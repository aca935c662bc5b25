"""Configuration sections of the analysis: the load case, the material, FEA options and the gate."""

from __future__ import annotations

from dataclasses import dataclass, replace

from linkfinger.cad.params import ParameterError, param
from linkfinger.fea.connections import PIN_MATERIALS, STRING_MATERIALS, string_material
from linkfinger.fea.materials import material
from linkfinger.fea.printed_strength import PRINTED_ALLOWABLES, printed_allowables

# The sideways force a pinch can put on the pad is its friction: mu times the normal (tip) force. The
# largest coefficient measured for printed PLA against a rubber-lined counterface, 0.76 +/- 0.05
# (Materials Science-Poland 2025, doi:10.2478/msp-2025-0039, table of friction and wear: mu 0.62 to
# 0.76 over nine pressure/speed settings), taken as the pad against a grasped object.
PAD_FRICTION = 0.76


@dataclass(frozen=True)
class LoadCase:
    """The paper's load case (section 4): 20 N payload, 10 N string tension, 5 N rubber loops."""

    tip_N: float = param(20.0, unit="N", doc="payload on the fingertip pad at K", ge=0.0, le=1000.0)
    tip_angle: float = param(
        -90.0, unit="deg", ge=-180.0, le=180.0,
        doc="direction of the tip force in the distal frame, from the distal axis H->J; -90 = normal "
            "to the pad, pushing it towards the back of the finger as a grasped object does",
    )
    string_N: float = param(10.0, unit="N", doc="pretension of the strings C-D and D-G", ge=0.0, le=1000.0)
    string_material: str = param(
        "steel_cable", choices=tuple(STRING_MATERIALS),
        doc="the actuation string: its breaking strength, knot efficiency and modulus (fea.connections)")
    string_diameter: float = param(1.0, unit="mm", doc="diameter of the actuation string", gt=0.0, le=10.0)
    string_modulus: float | None = param(None, kind=float, unit="MPa", doc="Young's modulus of the string",
                                         gt=0.0, le=1e6, auto="the string material's")
    rubber_N: float = param(5.0, unit="N", doc="force of each rubber loop E-F and F-I with the finger straight",
                            ge=0.0, le=1000.0)
    rubber_stiffness: float = param(0.5, unit="N/mm", doc="stiffness of each rubber loop: its force grows by this "
                                    "per mm of stretch from the straight finger", ge=0.0, le=1e5)
    dorsal_N: float = param(
        20.0, unit="N", ge=0.0, le=1000.0,
        doc="dorsal case: force on the back of the fingertip at K, towards the palm (pushing a door); the strings "
            "go slack and the full-flexion joint stops carry it (0: not run)")
    lateral_N: float | None = param(
        None, kind=float, unit="N", ge=0.0, le=1000.0,
        doc="lateral case: sideways force at the fingertip K, out of the finger's plane (0: not run)",
        auto="0.76 x tip_N, the most the pinch's pad force carries sideways by friction")
    grasp_diameter: float = param(40.0, unit="mm", gt=0.0, le=200.0,
                                  doc="grasp case: diameter of the grasped cylinder")
    grasp_actuator_N: float | None = param(
        None, kind=float, unit="N", ge=0.0, le=10000.0,
        doc="grasp case: the actuator's pull on the two pulley strings (0: not run)",
        auto="the largest C-D tension the pinch case needs (through the pulleys C-D carries the whole pull)")

    @property
    def resolved_lateral_N(self) -> float:
        """The lateral case's force: as set, or the pad's friction limit in the pinch, PAD_FRICTION x tip_N."""
        return self.lateral_N if self.lateral_N is not None else PAD_FRICTION * self.tip_N

    @property
    def resolved_string_modulus(self) -> float:
        return self.string_modulus if self.string_modulus is not None else string_material(self.string_material).E


@dataclass(frozen=True)
class MaterialChoice:
    """The phalanx material: a table entry, optionally with measured values overriding it; the pins'."""

    name: str = param("PLA", doc="material of the printed parts", choices=tuple(PRINTED_ALLOWABLES))
    as_printed: bool = param(
        True, doc="take the parts as printed (as-printed sections, printed strength by direction); false: solid "
                  "bulk material against its yield strength, the paper's criterion")
    pin: str = param("hardened_steel", choices=tuple(PIN_MATERIALS), doc="material of the joint pins")
    in_layer_strength: float | None = param(
        None, kind=float, unit="MPa", gt=0.0, le=1e5, doc="printed strength in the layers (as_printed)",
        auto="from the printed-strength table")
    across_layer_strength: float | None = param(
        None, kind=float, unit="MPa", gt=0.0, le=1e5, doc="printed strength across the layers (as_printed)",
        auto="from the printed-strength table")
    interlayer_shear_strength: float | None = param(
        None, kind=float, unit="MPa", gt=0.0, le=1e5, doc="shear strength of the bond between layers (as_printed)",
        auto="from the printed-strength table")
    E: float | None = param(None, kind=float, unit="MPa", gt=0.0, le=1e6, doc="Young's modulus", auto="from the table")
    nu: float | None = param(None, kind=float, ge=0.0, lt=0.5, doc="Poisson's ratio", auto="from the table")
    yield_strength: float | None = param(
        None, kind=float, unit="MPa", gt=0.0, le=1e5,
        doc="bulk yield strength: the members' allowable with as_printed = false (the paper's criterion)",
        auto="from the table",
    )
    uts: float | None = param(None, kind=float, unit="MPa", gt=0.0, le=1e5, doc="ultimate tensile strength",
                              auto="from the table")
    # the range of print.filament_density, which takes this value when it is not set
    density: float | None = param(
        None, kind=float, unit="g/cm^3", ge=0.1, le=25.0,
        doc="density; the parts' mass is weighed at it unless print.filament_density is set", auto="from the table")

    def resolve(self):
        overrides = {k: getattr(self, k) for k in ("E", "nu", "yield_strength", "uts", "density")}
        return material(self.name, **{k: v for k, v in overrides.items() if v is not None})

    def resolve_printed(self):
        """The printed allowables of the table entry, with the overrides applied."""
        table = printed_allowables(self.name)
        overrides = {"in_layer": self.in_layer_strength, "across_layer": self.across_layer_strength,
                     "interlayer_shear": self.interlayer_shear_strength}
        return replace(table, **{k: v for k, v in overrides.items() if v is not None})

    def validate(self) -> MaterialChoice:
        table = printed_allowables(self.name)
        in_layer = table.in_layer if self.in_layer_strength is None else self.in_layer_strength
        across = table.across_layer if self.across_layer_strength is None else self.across_layer_strength
        if across > in_layer:  # the criterion takes a printed part as weaker across its layers
            if self.in_layer_strength is not None:
                raise ParameterError("material.in_layer_strength", in_layer,
                                     f"must be >= the across-layer strength {across:g} MPa "
                                     "(lower material.across_layer_strength with it)", "MPa")
            raise ParameterError("material.across_layer_strength", across,
                                 f"must be <= the in-layer strength {in_layer:g} MPa", "MPa")
        try:
            self.resolve()
        except ValueError as exc:
            raise ParameterError("material", self.name, str(exc)) from None
        return self


@dataclass(frozen=True)
class FeaOptions:
    """How the finger is turned into a frame and analysed."""

    theory: str = param("timoshenko", choices=("timoshenko", "euler"), doc="beam theory of the phalanx members")
    geometry: str = param(
        "nonlinear", choices=("nonlinear", "linear"),
        doc="nonlinear: the gate also solves the in-plane cases in large rotations at the critical poses and "
            "keeps each mode's lower FoS, and fea details the pose in large rotations; linear: small rotations only")
    elements_per_bone: int = param(
        8, ge=1, le=2000, doc="beam elements per phalanx bone (at most bone/n long; more where the section steps)")
    elements_per_arm: int = param(8, ge=1, le=2000, doc="beam elements per anchor/post arm and the tip offset")
    # Every element already takes stress at the member's section stations (each cut where it is,
    # both sides of every step); these evenly spaced ones come on top.
    stations_per_element: int = param(
        2, ge=2, le=1001, doc="evenly spaced stress points per element, besides the section stations")
    sweep_grid: int = param(
        21, ge=2, le=316, doc="poses per axis of the (CD, DG) grid over the stroke box, refined at its minima")
    hole_kt: bool = param(True, doc="multiply frame stress by the pin-hole concentration factor Kt where measured")
    joint_stops: bool = param(
        True, doc="model the joint stops found on the CAD (hyperextension, full flexion) as unilateral contacts")
    solid_verification: bool = param(
        True, doc="also verify the proximal phalanx with 3D P2 tetrahedra in report/converge "
                  "(a three-level mesh study; its solutions are cached)")


@dataclass(frozen=True)
class CheckOptions:
    """The CI gate of `linkfinger check`."""

    min_fos: float = param(2.0, gt=0.0, le=1000.0, doc="smallest acceptable safety factor of every failure mode")
    require_print_ready: bool = param(True, doc="fail the gate when a part is not print-ready")
    cases: tuple = param(("pinch", "grasp", "dorsal", "lateral"),
                         doc="load cases the gate and the report run (pinch, grasp, dorsal, lateral)")

    def validate(self) -> CheckOptions:
        from linkfinger.pipeline.cases.catalog import CASES

        for name in self.cases:
            if name not in CASES:
                raise ParameterError("check.cases", name, f"must be one of {', '.join(CASES)}")
        if not self.cases:
            raise ParameterError("check.cases", [], f"must name at least one of {', '.join(CASES)}")
        if len(set(self.cases)) != len(self.cases):
            raise ParameterError("check.cases", list(self.cases), "must not repeat a case")
        return self
