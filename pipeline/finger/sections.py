"""Beam sections of the finger frame, cut from the CAD solids, and the stations where stress is taken.

Every member (the bones A-B, B-H, H-J, the tip offset J-K and the arms A-C, A-E, ...) is cut
perpendicular to its axis along its whole length, each within its own extent: the arms and the tip
offset within the lug's half-width of their axis, since the same plane also crosses the body; the
bones within the bone's depth (``parts.height`` / 2 of the axis), since beyond it lie the lugs and
the pad, members of their own. The cuts are placed
adaptively (:func:`member_profile`): every ``SCAN_STEP`` mm, then halving any interval across which
the section (area or section modulus) changes by more than ``SECTION_TOL``. An interval still
changing that much when only ``BREAK_WIDTH`` wide is a step of the section (a lug root, a tongue
shoulder, a fork's slot bottom): a *break*. So each station carries the section actually cut there,
a step is evaluated on both of its sides and stations are densest where the section changes.

The elements of a member end at every break and are otherwise at most length / n long (n =
``elements_per_bone`` or ``elements_per_arm``); an arm's element takes the stiffness of the cut at
its middle (it never straddles a step), a bone's the weakest of its whole cuts (lugs and pad
included) near its ends and middle. Stress is recovered at every station inside the element,
with that station's own section (plus ``stations_per_element`` evenly spaced ones), so the peak
does not depend on the mesh except through the internal forces. Cuts that a pin or string hole
splits across the depth (no beam section exists there) are not stations: the holes are the
continuum model's business (their Kt). Section coordinates follow the frame member's local axes:
depth along the member's local y (the member axis turned +90 degrees), width across the finger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import shapely

from linkfinger.cad import solids
from linkfinger.cad.cutting import CutError, cut
from linkfinger.fea.printed_sections import printed_section
from linkfinger.fea.sections import Section, compound_section
from linkfinger.pipeline import cache
from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.frame import ARMS, BONES, TIP_PATCH, FingerSections, MemberMesh, Station

SCAN_STEP = 1.0  # mm between the first cuts along a member
SECTION_TOL = 0.03  # neighbouring stations differ by at most 3 % in area and section modulus...
BREAK_WIDTH = 1e-3  # mm ...unless they are this close: the section steps between them
MERGE = 0.05  # mm: breaks this close to each other or to a member end share one node
COLLINEAR_TOL = 1e-6  # mm
END_NUDGE = 1e-3  # mm: an evenly spaced station at an element end is cut this far inside it


LUG_ROOT = "lug root"


class SectionError(AnalysisError):
    """A beam section could not be taken from the solids (one-line message)."""


def _cut(solid, point, axis, name, half_depth=None):
    axis = np.array([axis[0], axis[1], 0.0])
    depth = np.array([-axis[1], axis[0], 0.0])  # the member's local y
    try:
        return cut(solid, [point[0], point[1], 0.0], axis, depth, half_depth)
    except CutError as exc:
        raise SectionError(f"section {name}: {exc}") from None


def _to_section(polygons, name, printed=None):
    try:
        if printed is not None:
            return printed_section(polygons, *printed, name=name)
        return compound_section(polygons, name=name)
    except ValueError as exc:
        raise SectionError(f"section {name}: {exc}") from None


def _simplified(polygons):
    """The cut without its collinear vertices (where the solid's triangles cross the plane), moved
    by at most COLLINEAR_TOL: ~7x fewer vertices, and a prismatic stretch cuts to identical rings."""
    out = []
    for outer, holes in polygons:
        shape = shapely.Polygon(outer, holes).simplify(COLLINEAR_TOL, preserve_topology=True)
        if shape.is_empty or not isinstance(shape, shapely.Polygon):
            return polygons
        out.append((np.asarray(shape.exterior.coords)[:-1], [np.asarray(r.coords)[:-1] for r in shape.interiors]))
    return out


def _geometry_key(polygons) -> bytes:
    """Identical cuts (a prismatic stretch of a member) share one Section: the key is the rounded rings."""
    return b"|".join(np.round(ring, 7).tobytes() for outer, holes in polygons for ring in (outer, *holes))


def _inside_a_hole(error: SectionError) -> bool:
    """A cut that a hole splits across the depth, or that lies wholly inside a hole (a pin hole
    wider than the lug window): no beam section there, so the station is skipped."""
    return "not connected" in str(error) or "misses the solid" in str(error)


def _area_and_modulus(polygons) -> tuple[float, float]:
    """(A, I / c) of a cut by Green's theorem: enough to compare neighbouring cuts cheaply."""
    area = sy = syy = 0.0
    for outer, holes in polygons:
        for role, ring in [(1.0, outer)] + [(-1.0, h) for h in holes]:
            x, y = ring[:, 0], ring[:, 1]
            x1, y1 = np.roll(x, -1), np.roll(y, -1)
            cross = x * y1 - x1 * y
            sign = role * np.sign(np.sum(cross))  # outers count positive, holes negative
            area += sign * np.sum(cross) / 2
            sy += sign * np.sum((y + y1) * cross) / 6
            syy += sign * np.sum((y * y + y * y1 + y1 * y1) * cross) / 12
    yc = sy / area
    ys = np.concatenate([outer[:, 1] for outer, _ in polygons])
    return area, (syy - area * yc**2) / max(ys.max() - yc, yc - ys.min())


class _Member:
    """Cuts of one straight member of a solid, memoised by station."""

    def __init__(self, solid, start, end, name, half_depth=None, printed=None, cuts=None):
        """``cuts``: the memo of this member's cuts by station, shared with the same member taken
        solid or as printed (the cut is the solid's either way; only the section made of it differs)."""
        self.solid, self.name, self.half_depth, self.printed = solid, name, half_depth, printed
        self.a = np.asarray(start, dtype=float)
        self.length = float(np.linalg.norm(np.asarray(end, dtype=float) - self.a))
        self.axis = (np.asarray(end, dtype=float) - self.a) / self.length
        self._polygons = {} if cuts is None else cuts
        self._sections, self._by_geometry = {}, {}

    def polygons(self, s: float):
        """The cut at s mm from the start, or None where a hole splits it."""
        if s not in self._polygons:
            try:
                self._polygons[s] = _simplified(_cut(self.solid, self.a + s * self.axis, self.axis,
                                                     self.label(s), self.half_depth))
            except SectionError as exc:
                if not _inside_a_hole(exc):
                    raise
                self._polygons[s] = None
        return self._polygons[s]

    def section(self, s: float) -> Section | None:
        if s not in self._sections:
            polygons = self.polygons(s)
            section = None
            if polygons is not None:
                key = _geometry_key(polygons)
                if key not in self._by_geometry:
                    try:
                        self._by_geometry[key] = _to_section(polygons, self.label(s), self.printed)
                    except SectionError as exc:
                        if not _inside_a_hole(exc):
                            raise
                        self._by_geometry[key] = None
                section = self._by_geometry[key]
            self._sections[s] = section
        return self._sections[s]

    def label(self, s: float) -> str:
        return f"{self.name} at {s:.3f} mm"

    def connected_near(self, s: float) -> Section:
        """The first connected cut moving from ``s`` towards the member's middle, 0.1 mm at a time."""
        toward_middle = np.sign(self.length / 2 - s) or 1.0
        for shift in np.arange(0.0, abs(self.length / 2 - s) + 0.1, 0.1):
            section = self.section(float(s + toward_middle * shift))
            if section is not None:
                return section
        raise SectionError(f"section {self.name}: no connected cross-section between {s:.2f} mm and the middle")


PINS_OF = {"proximal": "A", "intermediate": "B", "distal": "H"}


@dataclass(frozen=True)
class CornerStation:
    """A re-entrant corner of a part, and the frame station whose stress it concentrates."""

    name: str  # e.g. "proximal C lug root"
    kind: str  # LUG_ROOT, or cad.solids_joint_cuts' TONGUE_SHOULDER / FORK_SLOT_BOTTOM
    part: str
    member: str  # "AC", "AB", ...
    position: float  # mm from the member's start: the narrow side, where the fillet ends
    geometry: object  # the cad.solids LugRoot or Shoulder

    @property
    def step(self) -> tuple[str, float, float] | None:
        """A thickness step's (kind, wide, narrow thickness in mm), which with its fillet radius fixes its
        Kt model; None for a lug root."""
        if self.kind == LUG_ROOT:
            return None
        return (self.kind, self.geometry.wide_thickness, self.geometry.narrow_thickness)


@lru_cache(maxsize=16)
def corner_stations(design) -> tuple[CornerStation, ...]:
    """Every re-entrant corner of the solids (cad.solids.lug_roots, cad.solids.shoulders) with its frame
    station: a lug root at the root distance along its arm (where the lug is free on both sides), a
    tongue shoulder or fork slot bottom where its fillet meets the narrow side of the bone."""
    out = []
    for part, pin in PINS_OF.items():
        bone = "".join(BONES[part])
        for root in solids.lug_roots(design, part):
            out.append(CornerStation(f"{part} {root.point} lug root", LUG_ROOT, part, f"{pin}{root.point}",
                                     float(root.root_distance), root))
        for step in solids.shoulders(design, part):
            x = step.x + step.narrow_side * step.fillet_radius
            out.append(CornerStation(f"{part} {step.joint} {step.kind}", step.kind, part, bone, float(x), step))
    return tuple(out)


def member_profile(member: _Member, s_end: float | None = None, forced=()) -> tuple[list[float], list[float]]:
    """(stations, breaks) along [0, s_end] (default the whole member), in mm from its start; ``forced``
    positions are stations whatever the section does there."""
    s_end = member.length if s_end is None else s_end
    if s_end <= 0.0:
        return [], []
    grid = np.unique(np.concatenate([np.linspace(0.0, s_end, max(2, math.ceil(s_end / SCAN_STEP)) + 1),
                                     [f for f in forced if 0.0 < f < s_end]]))
    measure = {}

    def at(s):
        if s not in measure:
            polygons = member.polygons(s)
            measure[s] = None if polygons is None else _area_and_modulus(polygons)
        return measure[s]

    breaks, pending = [], list(zip(grid[:-1].tolist(), grid[1:].tolist()))
    while pending:
        lo, hi = pending.pop()
        a, b = at(lo), at(hi)
        if a is None or b is None or all(abs(p - q) <= SECTION_TOL * min(p, q) for p, q in zip(a, b)):
            continue
        if hi - lo <= BREAK_WIDTH:
            breaks.append(0.5 * (lo + hi))
            continue
        mid = 0.5 * (lo + hi)
        pending += [(lo, mid), (mid, hi)]
    stations = sorted(s for s, m in measure.items() if m is not None)
    return stations, sorted(breaks)


def _nodes(length: float, breaks, count: int) -> list[float]:
    """Element ends: every break (merged within MERGE) and at most length / count apart."""
    fixed = [0.0]
    for b in breaks:
        if b - fixed[-1] > MERGE and length - b > MERGE:
            fixed.append(b)
    fixed.append(length)
    nodes = [0.0]
    for lo, hi in zip(fixed[:-1], fixed[1:]):
        k = max(1, math.ceil((hi - lo) * count / length - 1e-9))
        nodes += [lo + (hi - lo) * i / k for i in range(1, k + 1)]
    return nodes


def _weakest(member: _Member, x0: float, x1: float) -> Section | None:
    """The weakest (least I) connected cut near an element's ends and at its middle."""
    nudge = min(END_NUDGE, (x1 - x0) / 4)
    cuts = [member.section(x) for x in (x0 + nudge, 0.5 * (x0 + x1), x1 - nudge)]
    cuts = [c for c in cuts if c is not None]
    return min(cuts, key=lambda c: c.I) if cuts else None


def _mesh(member: _Member, count: int, per_element: int, s_end: float | None = None, forced=(),
          stiffness: _Member | None = None) -> MemberMesh:
    """The member's elements and stations; ``stiffness`` (a bone's whole cut, lugs and pad included)
    gives each element the weakest of its cuts near the ends and middle, else the cut at its middle."""
    stations, breaks = member_profile(member, s_end, forced)
    s_end = member.length if s_end is None else s_end
    nodes = _nodes(member.length, breaks, count)
    sections, element_stations = [], []
    positions = np.asarray(stations)
    for i, (x0, x1) in enumerate(zip(nodes[:-1], nodes[1:])):
        middle = 0.5 * (x0 + x1)
        chosen = _weakest(stiffness, x0, x1) if stiffness is not None else member.section(middle)
        sections.append(chosen or member.connected_near(middle))
        last = i == len(nodes) - 2
        inside = positions[(positions >= x0) & ((positions < x1) | (last & (positions <= x1)))].tolist()
        nudge = min(END_NUDGE, (x1 - x0) / 4)
        even = np.linspace(x0 + nudge, x1 - nudge, per_element).tolist()
        # one station per position (within 1e-9 mm), cut where it lies; its offset from the element's
        # start is kept inside the element (a rounded position could step past its end)
        chosen = sorted({round(s, 9): s for s in inside + [s for s in even if s <= s_end]}.values())
        element_stations.append(tuple(Station(min(max(s - x0, 0.0), x1 - x0), sec) for s in chosen
                                      if (sec := member.section(s)) is not None))
    return MemberMesh(member.name, member.length, tuple(nodes), tuple(sections), tuple(element_stations),
                      tuple(breaks))


def finger_sections(design, elements_per_bone: int, arm_elements: int = 2,
                    stations_per_element: int = 2, printed: tuple | None = None) -> FingerSections:
    """All sections and stress stations of the frame model of ``design`` (pose independent).

    ``printed`` = (wall along the section's width, wall along its depth, infill modulus ratio) takes
    every section as printed (``fea.printed_sections``); None: solid. The stations do not change."""
    return _finger_sections(design, elements_per_bone, arm_elements, stations_per_element,
                            None if printed is None else tuple(float(v) for v in printed))


def part_points(linkage) -> dict[str, dict[str, np.ndarray]]:
    """Each phalanx's points in its own frame (the frame its solid is built in)."""
    L = linkage
    return {
        "proximal": {"A": (0, 0), "B": (L.AB, 0), "C": (0, L.AC), "E": (0, -L.AE)},
        "intermediate": {"B": (0, 0), "H": (L.BH, 0), "D": (0, L.BD), "F": (0, -L.BF)},
        "distal": {"H": (0, 0), "J": (L.HJ, 0), "K": (L.HJ, L.JK), "G": (0, L.GH), "I": (0, -L.HI)},
    }


@lru_cache(maxsize=16)
def _member_cuts(design) -> dict:
    """(member, role) -> that member's cuts by station: one memo for the solid and the printed
    sections of ``design`` (the report takes both: the sweep as printed, the continuum's comparisons solid)."""
    return {}


@lru_cache(maxsize=16)
def _members(design, printed: tuple | None) -> dict:
    """The frame's members of ``design``, each with its memoised cuts: shared by every mesh of the
    design (a mesh study's levels cut mostly the same stations, and scan the same profiles)."""
    parts = solids.build_parts(design)
    points = part_points(design.linkage)
    half_lug = design.parts.lug_radius
    cuts = _member_cuts(design)

    def member(part, start, end, role, half_depth):
        name = f"{start}{end}"
        return _Member(parts[part], points[part][start], points[part][end], name, half_depth, printed,
                       cuts.setdefault((name, role), {}))

    bones, arms = {}, {}
    for part, (start, end) in BONES.items():
        # stresses within the bone's depth: beyond it are the lugs and the pad, members of their own
        # (the arms, the tip offset) whose fibres are not the bone's. Stiffness from the whole cut,
        # the weakest near each element's ends and middle: the pad does stiffen the distal bone, but
        # a short stub of lug is not a bone fibre in bending (the continuum's sag agrees within 5 %)
        bones[part] = (member(part, start, end, "bone", design.parts.boss_radius),
                       member(part, start, end, "whole", None))
        for arm_start, arm_end in ARMS[part]:
            arms[f"{arm_start}{arm_end}"] = member(part, arm_start, arm_end, "arm", half_lug)
    tip = member("distal", "J", "K", "arm", half_lug)
    return {"bones": bones, "arms": arms, "tip": tip}


# cut once per design and mesh (~0.5-1 s), on disk: the report's two processes both take them
@cache.persistent("finger-sections")
def _finger_sections(design, elements_per_bone: int, arm_elements: int, per_element: int,
                     printed: tuple | None) -> FingerSections:
    members = _members(design, printed)
    forced = {}
    for corner in corner_stations(design):
        forced.setdefault(corner.member, []).append(corner.position)
    bones, arms = {}, {}
    for part, (start, end) in BONES.items():
        bone, whole = members["bones"][part]
        bones[part] = _mesh(bone, elements_per_bone, per_element, forced=forced.get(f"{start}{end}", ()),
                            stiffness=whole)
    for name, member in members["arms"].items():
        arms[name] = _mesh(member, arm_elements, per_element, forced=forced.get(name, ()))
    tip = members["tip"]
    # the fingertip load is a contact patch on the pad around K, not a beam load: no stations in it
    return FingerSections(bones, arms, _mesh(tip, arm_elements, per_element, max(0.0, tip.length - TIP_PATCH)))
