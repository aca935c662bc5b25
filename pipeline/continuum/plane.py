"""Plane-stress (P2) model of one phalanx: its CAD side profile, the frame's loads, weak supports.

Geometry: the silhouette from ``cad.solids_sections.side_profile``; its z through-holes (pins, loop holes)
are meshed as true circles of the nominal diameter so bearing loads act on an exact arc. A string
channel runs along x through its lug, so the silhouette has no hole there; the model gives it a
z-hole of the channel diameter at the channel axis and loads that as a bearing (an idealisation of
the lug tip only; it is flagged as such in the hole table).

Thickness: the true body width (``design.parts.width``, 16 mm by default), not the equivalent
thickness volume/area. Each part is loaded by balanced forces and held statically determinately,
so the internal forces at a station do not depend on the stiffness elsewhere, and the stress at a
bone station depends only on the local plate thickness. The bone is full width between its joint
cuts, so the true width makes the 2D and frame stresses comparable there; the equivalent thickness
(12.7 mm for the proximal) would understate every bone stress by ~20 %. Lugs, cheeks and tongues
are thinner in reality: their stresses in this model scale by width / local thickness, while the
hole Kt (a ratio of two stresses of the same model) does not depend on the thickness.

Loads: pins and holes take a cosine ``BearingLoad``; the MCP clamp moment at A (the frame clamps A)
enters as a ``HoleTorque``, a uniform tangential shear on the A hole wall, scaled so its moment is
exact on the meshed chords; the fingertip load at K is a ``PatchForce`` on the pad within
``TIP_PATCH`` mm of K (resultant exact, no moment about K). Loads that are frame round-off
(``PartLoads.negligible``) are left out. Supports: a ``PinnedHole`` at the part's proximal pin
plus one ``PointSupport`` (y) at the back of the boss; the loads balance, so both reactions come
out at round-off level (reported).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import shapely.geometry as sg
from skfem import MeshTri

from linkfinger.cad import solids, solids_profiles, solids_sections
from linkfinger.fea.continuum import (
    BearingLoad,
    Circle,
    HoleTorque,
    IsotropicMaterial,
    PatchForce,
    PinnedHole,
    PointSupport,
    Refinement,
    mesh_polygon,
    solve_plane_stress,
)
from linkfinger.pipeline.continuum import solutions
from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.frame import TIP_PATCH
from linkfinger.pipeline.finger.sections import PINS_OF

HOLE_REFINE_RATIO = 0.25  # mesh size at holes as a fraction of the global size
HOLE_REFINE_RING = 1.0  # mm of fine mesh around each hole wall
GRADING = 0.3
PEAK_RING = 0.5  # mm beyond the hole wall searched for its peak
CORNER_RING = 0.1  # the corner peak is sought within r + CORNER_RING x lug width of a fillet centre
CORNER_DIVISIONS = 8  # fillet mesh size at the gate's h (1 mm): r / 8; every size halves with h
SHARP_CORNER_SIZE = 0.05  # mesh size at a sharp corner as a fraction of h


@dataclass(frozen=True)
class HoleGeometry:
    name: str
    role: str  # pin, loop, string
    center: tuple[float, float]
    radius: float
    edge_distance: float  # hole centre to the nearest outer edge of the profile (mm)
    true_thickness: float  # material length the load bears on in the real part (mm)


@dataclass(frozen=True)
class CornerGeometry:
    """A lug root's fillets as the side profile has them (part frame, mm)."""

    name: str  # the lug's point: "C", "E", ...
    member: str  # the arm: "AC", ...
    root_distance: float  # mm along the arm from the pin: the lug's nominal section (width x model thickness)
    centres: tuple[tuple[float, float], ...]  # fillet centres (the sharp corner itself at r = 0)
    radius: float
    width: float  # the lug's width in the plane (its nominal section's depth)

    @property
    def search_radius(self) -> float:
        """The peak is sought within r + CORNER_RING x width of each fillet centre."""
        return self.radius + CORNER_RING * self.width


@dataclass(frozen=True)
class PlaneGeometry:
    part: str
    outer: np.ndarray
    holes: tuple[HoleGeometry, ...]
    thickness: float
    area: float
    corners: tuple[CornerGeometry, ...] = ()

    def hole(self, name: str) -> HoleGeometry:
        for h in self.holes:
            if h.name == name:
                return h
        raise KeyError(f"the {self.part} has no hole {name!r}")


def true_bearing_thickness(design, part: str, hole) -> float:
    """What the pin/string bears on: both cheeks of a fork, the tongue, a lug, or the full body."""
    P = design.parts
    if hole.role != "pin":
        return P.tongue_width if hole.axis == "z" else 2.0 * P.lug_radius  # lug, or channel length
    if len(hole.planes) == 2:
        return P.width - P.slot_width
    return P.tongue_width if is_tongue(part, hole.name) else P.width


def is_tongue(part: str, pin: str) -> bool:
    """Whether ``part`` is the tongue (not the fork) at the pin ``pin``: the intermediate at B, the distal at H."""
    return (part, pin) in (("intermediate", "B"), ("distal", "H"))


@lru_cache(maxsize=16)
def plane_geometry(design, part: str) -> PlaneGeometry:
    """The part's plane-model geometry (cached per design: the gate models, the hole and lug modes and
    the verification all read it; nothing mutates it)."""
    profile = solids_sections.side_profile(design, part)
    if len(profile.regions) != 1:
        raise AnalysisError(f"the {part} side profile has {len(profile.regions)} pieces: "
                            "no plane model of it can be built")
    region = profile.regions[0]
    outline = sg.Polygon(region.outer).exterior
    holes = []
    for h in solids.holes(design, part):
        center = (float(h.point[0]), float(h.point[1]))
        holes.append(HoleGeometry(h.name, h.role, center, h.diameter / 2.0, float(outline.distance(sg.Point(center))),
                                  true_bearing_thickness(design, part, h)))
    unmatched = [r for r in region.holes
                 if min(math.dist(r.mean(axis=0), h.center) for h in holes) > 0.05]
    if unmatched:
        raise AnalysisError(f"the {part} side profile has {len(unmatched)} hole(s) that match no CAD hole")
    pin = PINS_OF[part]
    corners = tuple(CornerGeometry(root.point, f"{pin}{root.point}", float(root.root_distance), root.centres,
                                   float(root.fillet_radius), float(root.width))
                    for root in solids.lug_roots(design, part))
    outer = region.outer
    circles = [(centre, c.radius) for c in corners for centre in c.centres]
    circles += [((b.x, b.y), b.r) for b in solids_profiles.body_circles(design, part)]
    for centre, radius in circles:
        outer = true_arc(outer, centre, radius)
    return PlaneGeometry(part, outer, tuple(holes), float(profile.thickness), float(region.area), corners)


ARC_CHORD_DEG = 1.0  # a fillet is redrawn with chords of 1 degree: finer than any mesh level resolves


def true_arc(ring: np.ndarray, centre, radius: float) -> np.ndarray:
    """``ring`` with every run of vertices on the circle (centre, radius) redrawn as a fine arc.

    The CAD draws fillets and bosses as polygons of ``parts.segments`` per circle; their vertices are
    corners that a mesh refined towards a fillet would resolve one by one (the peak would creep up
    at every level, like a faceted hole's), so the plane model takes the arcs themselves."""
    if radius <= 0.0:
        return ring
    d = np.hypot(ring[:, 0] - centre[0], ring[:, 1] - centre[1])
    on = np.abs(d - radius) <= 1e-6 * max(1.0, radius)
    if on.sum() < 2 or on.all():
        return ring
    start = int(np.flatnonzero(~on)[0])  # roll so that no run wraps round the ring's start
    ring, on = np.roll(ring, -start, axis=0), np.roll(on, -start)
    pieces, k = [], 0
    while k < len(ring):
        if not on[k]:
            pieces.append(ring[k:k + 1])
            k += 1
            continue
        last = k
        while last + 1 < len(ring) and on[last + 1]:
            last += 1
        pieces.append(_arc(ring[k:last + 1], centre, radius) if last > k else ring[k:k + 1])
        k = last + 1
    return np.vstack(pieces)


def _arc(run: np.ndarray, centre, radius: float) -> np.ndarray:
    """The arc through a run of vertices on the circle, turning as they do, with fine chords."""
    angles = np.unwrap(np.arctan2(run[:, 1] - centre[1], run[:, 0] - centre[0]))
    sweep = float(angles[-1] - angles[0])
    n = max(1, math.ceil(abs(math.degrees(sweep)) / ARC_CHORD_DEG))
    t = angles[0] + sweep * np.linspace(0.0, 1.0, n + 1)
    return np.column_stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)])


def corner_mesh_size(corner: CornerGeometry, h: float) -> float:
    """Mesh size at a lug-root fillet for global size h: r / CORNER_DIVISIONS at the gate's h = 1 mm,
    halving with h; SHARP_CORNER_SIZE x h at a sharp corner (whose peak then grows: singular)."""
    if corner.radius <= 0.0:
        return SHARP_CORNER_SIZE * h
    return min(h * HOLE_REFINE_RATIO, h * corner.radius / CORNER_DIVISIONS)


def mesh_part(geometry: PlaneGeometry, h: float, corner_h: float | None = None) -> MeshTri:
    """P2-ready triangle mesh: global size h, h * HOLE_REFINE_RATIO near every hole, finer at the
    lug-root fillets (corner_mesh_size of ``corner_h``, default h)."""
    h_hole = h * HOLE_REFINE_RATIO
    refinements = [Refinement(g.center, g.radius + HOLE_REFINE_RING, h_hole, GRADING) for g in geometry.holes]
    refinements += [Refinement(centre, c.search_radius, corner_mesh_size(c, corner_h or h), GRADING)
                    for c in geometry.corners for centre in c.centres]
    return mesh_polygon(geometry.outer, [Circle(g.center, g.radius) for g in geometry.holes], h=h,
                        refinements=refinements)


@lru_cache(maxsize=32)
def part_mesh(design, part: str, h: float, corner_h: float | None = None) -> MeshTri:
    """:func:`mesh_part` of the part's plane geometry, kept: a mesh study meshes ahead of its loads."""
    return mesh_part(plane_geometry(design, part), h, corner_h)


def part_model_loads(geometry: PlaneGeometry, loads):
    """fea.continuum load objects for one part's PartLoads (round-off loads left out)."""
    names = {h.name: h for h in geometry.holes}
    out = []
    for p in loads.loads:
        if not loads.negligible(p.magnitude):
            if p.name in names:
                g = names[p.name]
                out.append(BearingLoad(g.center, g.radius, p.magnitude, p.direction_deg))
            else:
                out.append(PatchForce(p.point, p.force, TIP_PATCH))
        if p.name in names and not loads.negligible(p.moment, names[p.name].radius):
            g = names[p.name]
            out.append(HoleTorque(g.center, g.radius, p.moment))
        elif p.name not in names and not loads.negligible(p.moment, geometry.holes[0].radius):
            raise AnalysisError(f"moment at {p.name!r} is invalid for the plane model: it has no hole to carry it")
    return out


def part_supports(geometry: PlaneGeometry, design):
    pin = next(h for h in geometry.holes if h.role == "pin" and h.center == (0.0, 0.0))
    back = (pin.center[0] - design.parts.boss_radius, pin.center[1])
    return [PinnedHole(pin.center, pin.radius, name=f"pin {pin.name}"), PointSupport(back, (1,), name="rotation stop")]


def solve_part(design, geometry: PlaneGeometry, loads, material: IsotropicMaterial, h: float,
               corner_h: float | None = None):
    """Mesh at size h (the fillets as at ``corner_h``, default h) and solve; returns the PlaneStressResult."""
    def solve(unit_loads, unit_material):
        return solve_plane_stress(part_mesh(design, geometry.part, h, corner_h), unit_material, geometry.thickness,
                                  part_supports(geometry, design), part_model_loads(geometry, unit_loads))

    return solutions.solution("plane", (design, geometry.part, h, corner_h), loads, material, solve)


def nominal_stress(hole: HoleGeometry, force: float, thickness: float) -> float:
    """Lug net-section stress F / ((2 e - d) t) (MPa)."""
    return force / ((2.0 * hole.edge_distance - 2.0 * hole.radius) * thickness)


def corner_peak(result, corner: CornerGeometry):
    """The largest node-averaged von Mises near the lug root's fillets (PeakStress)."""
    peaks = [result.peak_von_mises(centre, corner.search_radius, averaged=True) for centre in corner.centres]
    return max(peaks, key=lambda p: p.value)


def loaded_holes(geometry, loads):
    """(HoleGeometry, PointLoad) of every hole whose force is not round-off (``PartLoads.negligible``)."""
    names = {p.name: p for p in loads.loads if not loads.negligible(p.magnitude)}
    return [(h, names[h.name]) for h in geometry.holes if h.name in names]
