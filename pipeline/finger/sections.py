"""Beam sections of the finger frame, cut from the CAD solids.

Each bone element gets the weakest section of the solid cut perpendicular to the bone near the element's
middle; each arm (A-C, A-E, ...) and the tip offset J-K is two elements cut perpendicular to the
arm at their middles, limited to the lug's width, since the same plane also crosses the body.
Section coordinates follow the frame member's local axes: depth along the member's local y (the
member axis turned +90 degrees), width across the finger.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from linkfinger.cad import solids
from linkfinger.cad.cutting import CutError, cut
from linkfinger.fea.sections import compound_section
from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.frame import ARMS, BONES, FingerSections

ARM_ELEMENTS = 2
SAMPLE_FRACTIONS = (0.02, 0.5, 0.98)  # where each element is cut, as fractions of its length


class SectionError(AnalysisError):
    """A beam section could not be taken from the solids (one-line message)."""


def _cut(solid, point, axis, name, half_depth=None):
    axis = np.array([axis[0], axis[1], 0.0])
    depth = np.array([-axis[1], axis[0], 0.0])  # the member's local y
    try:
        return cut(solid, [point[0], point[1], 0.0], axis, depth, half_depth)
    except CutError as exc:
        raise SectionError(f"section {name}: {exc}") from None


def _section(solid, point, axis, name, half_depth=None):
    return _to_section(_cut(solid, point, axis, name, half_depth), name)


def _to_section(polygons, name):
    try:
        return compound_section(polygons, name=name)
    except ValueError as exc:
        raise SectionError(f"section {name}: {exc}") from None


def _inside_a_hole(error: SectionError) -> bool:
    """A cut that a hole splits across the depth, or that lies wholly inside a hole (a pin hole
    wider than the lug window): no beam section there, so the station is skipped."""
    return "not connected" in str(error) or "misses the solid" in str(error)


def _quick_modulus(polygons) -> float:
    """I / c of a cut by Green's theorem: enough to rank candidate cuts before building one fully."""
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
    return (syy - area * yc**2) / max(ys.max() - yc, yc - ys.min())


def finger_sections(design, elements_per_bone: int, arm_elements: int = ARM_ELEMENTS) -> FingerSections:
    """All sections of the frame model of ``design`` (pose independent)."""
    return _finger_sections(design, elements_per_bone, arm_elements)


def part_points(linkage) -> dict[str, dict[str, np.ndarray]]:
    """Each phalanx's points in its own frame (the frame its solid is built in)."""
    L = linkage
    return {
        "proximal": {"A": (0, 0), "B": (L.AB, 0), "C": (0, L.AC), "E": (0, -L.AE)},
        "intermediate": {"B": (0, 0), "H": (L.BH, 0), "D": (0, L.BD), "F": (0, -L.BF)},
        "distal": {"H": (0, 0), "J": (L.HJ, 0), "K": (L.HJ, L.JK), "G": (0, L.GH), "I": (0, -L.HI)},
    }


@lru_cache(maxsize=16)
def _finger_sections(design, elements_per_bone: int, arm_elements: int) -> FingerSections:
    parts = solids.build_parts(design)
    points = part_points(design.linkage)
    half_lug = design.parts.lug_radius
    bones, arms = {}, {}
    for part, (start, end) in BONES.items():
        pts = points[part]
        bones[part] = _stepped(parts[part], pts[start], pts[end], f"{start}{end}", elements_per_bone)
        for arm_start, arm_end in ARMS[part]:
            arms[f"{arm_start}{arm_end}"] = _stepped(
                parts[part], pts[arm_start], pts[arm_end], f"{arm_start}{arm_end}", arm_elements, half_lug
            )
    pts = points["distal"]
    tip = _stepped(parts["distal"], pts["J"], pts["K"], "JK", arm_elements, half_lug)
    return FingerSections(bones, arms, tip)


def _stepped(solid, start, end, name, count, half_depth=None):
    """Sections of ``count`` equal elements from ``start`` to ``end``.

    Each element takes the weakest (smallest section modulus) of the cuts near its two ends and at
    its middle, so a stepped beam never overstates the phalanx's strength where the section changes
    abruptly (a lug leaving the body) and refinement converges from the safe side. A cut through a
    pin hole splits the section across its depth (no beam section exists there) and is skipped: the
    hole itself is the continuum model's business (its Kt).
    """
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    length = float(np.linalg.norm(b - a))
    axis = (b - a) / length
    step = length / count
    sections = []
    for i in range(count):
        candidates = []
        for station in i * step + step * np.array(SAMPLE_FRACTIONS):
            label = f"{name} at {station:.2f} mm"
            try:
                polygons = _cut(solid, a + station * axis, axis, label, half_depth)
            except SectionError as exc:
                if not _inside_a_hole(exc):
                    raise
                continue
            candidates.append((_quick_modulus(polygons), station, polygons, label))
        chosen = None
        for _, _station, polygons, label in sorted(candidates, key=lambda c: c[0]):
            try:
                chosen = _to_section(polygons, label)
                break
            except SectionError as exc:
                if not _inside_a_hole(exc):
                    raise
        if chosen is None:
            chosen = _connected_near_middle(solid, a, axis, length, (i + 0.5) * step, name, half_depth)
        sections.append(chosen)
    return sections


def _connected_near_middle(solid, a, axis, length, s, name, half_depth):
    """The first connected cut moving from ``s`` towards the member's middle, 0.1 mm at a time."""
    toward_middle = np.sign(length / 2 - s) or 1.0
    for shift in np.arange(0.0, abs(length / 2 - s) + 0.1, 0.1):
        station = s + toward_middle * shift
        try:
            return _section(solid, a + station * axis, axis, f"{name} at {station:.2f} mm", half_depth)
        except SectionError as exc:
            if not _inside_a_hole(exc):
                raise
    raise SectionError(f"section {name}: no connected cross-section between {s:.2f} mm and the middle")
