"""The finger's design model: one frozen description that kinematics, CAD and FEA all read.

Point naming follows Figure 1/6 of Herath et al. (2018). Origin at the MCP joint A, x along the
proximal bone AB at full extension, +y towards the palm (flexion is a counter-clockwise rotation).

- proximal phalanx (fixed frame 0): A (MCP pin), C = A + (0, AC) palmar string anchor,
  E = A - (0, AE) dorsal rubber-loop post, B = (AB, 0) PIP pin.
- intermediate phalanx (frame 1 at B, rotated by theta1): D = (0, BD) palmar string anchor,
  F = (0, -BF) dorsal post, H = (BH, 0) DIP pin.
- distal phalanx (frame 2 at H, rotated by theta1 + theta2): G = (0, GH) palmar anchor,
  I = (0, -HI) dorsal post, J = (HJ, 0), K = (HJ, JK) fingertip pad point, L = (HJ, -LJ).

Strings C-D and D-G (lengths CD, DG) flex the finger; rubber loops E-F and F-I (EF, FI) extend it.
"""

from __future__ import annotations

from dataclasses import dataclass

from linkfinger.cad.params import ParameterError, check_fields, param
from linkfinger.cad.parts import PartParams

# Plausibility floor of every linkage length: 1 mm, under any printable joint (a pin hole alone is
# 3.3 mm) yet 1/7 of the paper's shortest length (the 7 mm stroke), so a length typed in metres
# (0.04 for 40 mm) is refused as such rather than by the stroke or assembly checks it would fail
# next. The tip offsets JK and LJ may be 0 or small (a short J-K member still analyses).
LINK_FLOOR = 1.0
_LINK = dict(unit="mm", ge=LINK_FLOOR, le=1000.0)
_BONE = dict(_LINK, what="finger link")
_ARM = dict(_LINK, what="anchor or post arm")
_STRING = dict(_LINK, what="string length")
_OFFSET = dict(unit="mm", ge=0.0, le=1000.0)


@dataclass(frozen=True)
class Linkage:
    """Table 2 link lengths and the actuation stroke of the two flexor strings (mm)."""

    AB: float = param(40.0, doc="proximal bone, MCP (A) to PIP (B)", **_BONE)
    BH: float = param(40.0, doc="intermediate bone, PIP (B) to DIP (H)", **_BONE)
    HJ: float = param(30.0, doc="distal bone, DIP (H) to the tip station J", **_BONE)
    AC: float = param(10.0, doc="palmar string-anchor arm at A (PPB1)", **_ARM)
    AE: float = param(10.0, doc="dorsal rubber-loop arm at A (PPT1)", **_ARM)
    BD: float = param(10.0, doc="palmar string-anchor arm at B (PPB2/IPB1)", **_ARM)
    BF: float = param(10.0, doc="dorsal rubber-loop arm at B (PPT2/IPT1)", **_ARM)
    GH: float = param(10.0, doc="palmar string-anchor arm at H (IPB2)", **_ARM)
    HI: float = param(10.0, doc="dorsal rubber-loop arm at H (IPT2)", **_ARM)
    JK: float = param(9.0, doc="palmar offset of the fingertip point K from J", **_OFFSET)
    LJ: float = param(9.0, doc="dorsal offset of the nail point L from J", **_OFFSET)
    stroke: float = param(
        7.0, doc="actuator travel: how much each string shortens from full extension to full flexion",
        what="actuator stroke", **_LINK,
    )
    CD_min: float | None = param(
        None, kind=float, doc="shortest proximal string length C-D (full flexion)",
        auto="CD_max - stroke", **_STRING,
    )
    CD_max: float | None = param(
        None, kind=float, doc="longest proximal string length C-D (full extension)",
        auto="the straight-finger length, PIP = 180 deg", **_STRING,
    )
    DG_min: float | None = param(
        None, kind=float, doc="shortest distal string length D-G (full flexion)",
        auto="DG_max - stroke", **_STRING,
    )
    DG_max: float | None = param(
        None, kind=float, doc="longest distal string length D-G (full extension)",
        auto="the straight-finger length, DIP = 180 deg", **_STRING,
    )

    def range_of(self, name: str) -> tuple[float, float]:
        """The (shortest, longest) length of string 'CD' or 'DG', resolving automatic ends."""
        from linkfinger.cad.kinematics import straight_length

        hi = getattr(self, f"{name}_max")
        hi = straight_length(self, name) if hi is None else hi
        lo = getattr(self, f"{name}_min")
        lo = hi - self.stroke if lo is None else lo
        return lo, hi

    def validate(self) -> Linkage:
        """Check every length and the derived constraints; return self so calls chain."""
        check_fields(self, "linkage")
        from linkfinger.cad.kinematics import assemblable_range

        for name in ("CD", "DG"):
            lo, hi = self.range_of(name)
            if not lo < hi:
                raise ParameterError(
                    f"linkage.{name}_min", lo, f"must be < linkage.{name}_max = {hi:g} mm", "mm"
                )
            a_lo, a_hi = assemblable_range(self)[name]
            for key, value in ((f"{name}_max", hi), (f"{name}_min", lo)):
                if not a_lo <= value <= a_hi:
                    if key.endswith("_min") and getattr(self, key) is None:
                        key, value = "stroke", self.stroke
                        raise ParameterError(
                            "linkage.stroke",
                            value,
                            f"must be <= {hi - a_lo:.3f} mm: {name}_max - stroke = {hi - self.stroke:.3f} mm "
                            f"is below the shortest assemblable {name} = {a_lo:.3f} mm",
                            "mm",
                        )
                    raise ParameterError(
                        f"linkage.{key}",
                        value,
                        f"must lie in the assemblable range [{a_lo:.3f}, {a_hi:.3f}] mm of {name} "
                        "for these link lengths",
                        "mm",
                    )
        return self


@dataclass(frozen=True)
class Design:
    """Everything geometric about one finger."""

    linkage: Linkage = Linkage()
    parts: PartParams = PartParams()

    def validate(self) -> Design:
        self.linkage.validate()
        self.parts.validate(self.linkage)
        return self
