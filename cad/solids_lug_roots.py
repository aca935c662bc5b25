"""Lug roots: the re-entrant corners where an anchor lug leaves the bone in the finger plane (x-y).

Each long side of a lug that starts inside the bone leaves the bone polygon at a sharp concave
corner. It is rounded with ``parts.corner_fillet_radius``: the middle layer gets the material
between the corner and the circle of radius r that touches both the lug side and the bone polygon
(its centre is where the side's line, moved out by r, lies r from the bone). :func:`lug_roots`
reports the corners and fillets from this very geometry (the polygons the solid is built on), for
stress-concentration work.

The checks :class:`cad.parts.PartParams` makes on the fillet radius live here too, next to the
geometry they are about.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from manifold3d import CrossSection, FillRule, OpType

from linkfinger.cad import solids_profiles as prof
from linkfinger.cad.solids_profiles import (
    PART_NAMES,
    Lug,
    _bad_part,
    body_circles,
    hull_ring,
    lug_ring,
    lugs,
    segment_count,
    sharp_outline,
)

SIDE_SLANT = math.cos(math.radians(30.0))  # a lug edge this close to the arm's axis is one of its sides


@dataclass(frozen=True)
class LugRoot:
    """Where an anchor lug leaves the bone in the finger plane (x-y, part frame, mm).

    ``corners`` are the sharp vertices (before filleting) where the lug's straight sides leave the
    bone outline, ordered by x; ``side_distances`` their distances along the arm from the part's
    pin; ``corner_angles`` the opening angle (deg) of the notch between the lug side and the bone
    outline there (90 where the lug leaves a straight bone side square); ``centres`` the centres
    of the fillet arcs of radius ``fillet_radius`` that round them (the corner itself when the
    radius is 0). ``root_distance`` is the larger side distance: beyond it the lug is free on both
    sides, ``width`` (2 lug_radius) wide in the plane and ``thickness`` (:func:`lug_thickness`) along z.
    A lug wider than the boss has no corner on a side that starts outside the bone.
    """

    point: str
    role: str
    direction: tuple[float, float]  # unit vector from the pin to the lug tip
    root_distance: float
    corners: tuple[tuple[float, float], ...]
    side_distances: tuple[float, ...]
    corner_angles: tuple[float, ...]
    centres: tuple[tuple[float, float], ...]
    fillet_radius: float
    width: float
    thickness: float


def lug_roots(design, part: str, segments: int | None = None) -> tuple[LugRoot, ...]:
    """The lug roots of ``part``, palmar lug (string) first, as the solid has them. A lug that leaves
    the bone at no re-entrant corner (its sides start outside the bone, or the fingertip pad covers
    it) has no root and is left out: nothing there concentrates stress, and nothing is filleted."""
    design.validate()
    if part not in PART_NAMES:
        raise _bad_part(part)
    P = design.parts
    out = []
    for lug in lugs(design, part):
        mine = sorted((f for f in _fillets(design, part, segment_count(design, segments)) if f.lug == lug),
                      key=lambda f: tuple(f.vertex))
        if not mine:
            continue
        out.append(LugRoot(
            lug.point, lug.role, _pair(_axis(lug)), max(f.distance for f in mine),
            tuple(_pair(f.vertex) for f in mine), tuple(f.distance for f in mine),
            tuple(math.degrees(f.angle) for f in mine), tuple(_pair(f.centre) for f in mine),
            P.corner_fillet_radius, 2.0 * P.lug_radius, lug_thickness(design, part),
        ))
    return tuple(out)


def lug_thickness(design, part: str) -> float:
    """The lugs of a tongue part swing inside their fork with the tongue: ``tongue_width`` thick. A
    part without a tongue at its pin (the proximal, at the MCP) has full-width lugs, so they leave
    the bone without a step in thickness (a second re-entrant corner, across the width)."""
    return design.parts.tongue_width if part in _tongue_parts(design) else design.parts.width


def lug_fillets(design, part: str, segments: int) -> CrossSection:
    """Material the lug-root fillets add to the middle layer, overlapping the bone and the lugs.

    Each piece runs along its fillet arc (vertices on the circle, ``segments`` per turn) and closes
    inside the material, so its edges cross the lug side and the bone outline only transversally,
    just beside the tangent points. A piece with an edge along the outline (a morphological closing,
    say) nearly coincides with the bone's faces and leaves sliver triangles in the 3D union.
    """
    rings = [_fillet_ring(f, segments) for f in _fillets(design, part, segments)]
    rings = [r for r in rings if r is not None]
    if not rings:
        return CrossSection()
    return CrossSection.batch_boolean([CrossSection([r], FillRule.NonZero) for r in rings], OpType.Add)


def full_outline(design, part: str, segments: int) -> CrossSection:
    """Bone plus lugs plus the lug-root fillets: everything of the part in the middle (tongue) layer."""
    return sharp_outline(design, part, segments) + lug_fillets(design, part, segments)


# ---- the checks PartParams.validate makes ------------------------------------------------------
@dataclass(frozen=True)
class _Design:
    """Linkage and parts as a design (cad.design imports cad.parts, which asks the checks here)."""

    linkage: object
    parts: object


@lru_cache(maxsize=64)  # every validate() asks it (each lug_roots, shoulders, build_parts call)
def fillet_problem(linkage, parts) -> str | None:
    """Why ``parts.corner_fillet_radius`` does not fit the lug roots (None when it does), as the
    'must be ...' part of a ParameterError message:

    - a fillet must end on its lug's flat side: on a string lug at least min_wall short of the
      channel, which leaves through those flat faces (no thin lip may form beside its exit); on a
      loop lug before the rounding of the lug's end (the loop hole runs along z, clear of it);
    - on a tongue part the lug-root fillets (and the lugs) must end before the tongue-shoulder
      fillet begins, at height / 2 + motion_clearance from the pin or beyond: they lie in the
      plane where that fillet starts, and the booleans would leave slivers where they meet.
    """
    design, P = _Design(linkage, parts), parts
    r, n = P.corner_fillet_radius, P.segments
    if r <= 0.0:
        return None
    ends = list(_fillet_ends(design))
    if any(_signed_distance(end + r * f.normal, bone)[0] < r - 1e-9 for _, f, end, bone in ends):
        limit, part, f = min(((_largest_fillet_ending_at(end, f.normal, bone), part, f) for part, f, end, bone in ends),
                             key=lambda t: t[0])
        end = "min_wall short of its string channel" if f.lug.role == "string" else "before its rounded end"
        return (f"must be <= {_floor(limit):g} mm for these parts (the fillet at the root of the {part}'s lug "
                f"{f.lug.point} must end on the lug's flat side {end})")
    start = P.boss_radius + P.motion_clearance
    for part in _tongue_parts(design):
        if _middle_reach(design, part, n, r) > start - 1e-9:
            limit = _largest_fillet_before(design, part, n, start)
            return (f"must be <= {_floor(limit):g} mm for these parts (the lug-root fillets of the {part} must "
                    f"end before its tongue-shoulder fillet begins, height / 2 + motion_clearance = {start:g} mm "
                    "from the pin)")
    return None


def _tongue_parts(design) -> list[str]:
    return [j.tongue for j in prof.joints(design)]


def _middle_reach(design, part: str, n: int, r: float) -> float:
    """How far (+x) the lugs and their root fillets of radius r reach from the part's pin."""
    P = design.parts
    xs = [float(np.max(lug_ring(lug, P.lug_radius, P.lug_corner_radius, n)[:, 0])) for lug in lugs(design, part)]
    for c in _corners(design, part, n):
        ring = _fillet_ring(_with_fillet(c, r, _bone(design, part, n)), n)
        if ring is not None:
            xs.append(float(np.max(ring[:, 0])))
    return max(xs)


def _largest_fillet_before(design, part: str, n: int, x: float) -> float:
    r0 = 0.0
    if _middle_reach(design, part, n, 0.0) > x - 1e-9:
        return 0.0
    r1 = design.parts.corner_fillet_radius
    for _ in range(40):
        mid = 0.5 * (r0 + r1)
        r0, r1 = (mid, r1) if _middle_reach(design, part, n, mid) <= x - 1e-9 else (r0, mid)
    return r0


def _fillet_ends(design):
    """(part, corner, farthest point on the lug side a fillet may reach, bone polygon) per corner."""
    P = design.parts
    for part in PART_NAMES:
        bone = _bone(design, part, P.segments)
        for c in _corners(design, part, P.segments):
            arm = float(np.hypot(*c.lug.tip))
            if c.lug.role == "string":
                reach = arm - P.string_channel_diameter / 2.0 - P.min_wall
            else:  # the flat side ends where the corner rounding of the lug's end begins (lug_ring)
                reach = arm + P.lug_radius - P.lug_corner_radius
            end = c.vertex + (reach - c.distance) / float(c.along @ _axis(c.lug)) * c.along
            yield part, c, end, bone


def _floor(limit: float) -> float:
    """The limit rounded down to 1 um, so that the value the message quotes is itself allowed."""
    return math.floor(limit * 1000.0 + 1e-6) / 1000.0


# ---- geometry ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Fillet:
    lug: Lug
    along: np.ndarray  # unit, along the lug side, out of the bone
    normal: np.ndarray  # unit, out of the lug through this side
    vertex: np.ndarray  # the sharp corner: where the side leaves the bone polygon
    inside: np.ndarray  # a point inside both the lug and the bone
    angle: float  # rad, opening of the notch between the side and the bone outline
    t1: np.ndarray | None = None  # tangent point on the lug side
    centre: np.ndarray | None = None
    t2: np.ndarray | None = None  # tangent point on the bone polygon

    @property
    def distance(self) -> float:
        """Distance of the corner along the arm from the pin."""
        return float(self.vertex @ _axis(self.lug))


@lru_cache(maxsize=64)
def _bone(design, part: str, n: int) -> np.ndarray:
    return hull_ring(body_circles(design, part), n)


@lru_cache(maxsize=64)
def _corners(design, part: str, n: int) -> tuple[_Fillet, ...]:
    """Where each long side of each lug polygon leaves the bone polygon (no fillet yet)."""
    P = design.parts
    bone = _bone(design, part, n)
    out = []
    for lug in lugs(design, part):
        axis = _axis(lug)
        ring = lug_ring(lug, P.lug_radius, P.lug_corner_radius, n)
        for a, b in zip(ring, np.roll(ring, -1, axis=0)):
            inside_a, inside_b = (_signed_distance(p, bone)[0] < -1e-9 for p in (a, b))
            if inside_a == inside_b:
                continue
            if not inside_a:
                a, b = b, a
            along = (b - a) / np.linalg.norm(b - a)
            if abs(float(along @ axis)) < SIDE_SLANT:
                continue  # the round pin end of a lug wider than the boss, hidden in the other lug
            normal = np.array([-along[1], along[0]])
            normal = normal if normal @ a > 0.0 else -normal  # away from the lug's axis (the pin is on it)
            u, out_dir = _exit(a, along, normal, bone)
            angle = math.acos(float(np.clip(along @ out_dir, -1.0, 1.0)))
            out.append(_Fillet(lug, along, normal, a + u * along, 0.5 * a, angle))
    return tuple(out)


@lru_cache(maxsize=64)
def _fillets(design, part: str, n: int) -> tuple[_Fillet, ...]:
    bone = _bone(design, part, n)
    return tuple(_with_fillet(c, design.parts.corner_fillet_radius, bone) for c in _corners(design, part, n))


def _with_fillet(c: _Fillet, r: float, bone) -> _Fillet:
    """The corner with its fillet of radius r: the circle touching the lug side beyond the corner
    (centre on the side's line moved out by r) and the bone polygon (centre r from it)."""
    if r <= 0.0:
        return _Fillet(c.lug, c.along, c.normal, c.vertex, c.inside, c.angle, c.vertex, c.vertex, c.vertex)
    base = c.vertex + r * c.normal

    def gap(t):
        return _signed_distance(base + t * c.along, bone)[0] - r

    centre = base + _crossing(gap, r) * c.along
    return _Fillet(c.lug, c.along, c.normal, c.vertex, c.inside, c.angle, centre - r * c.normal, centre,
                   _signed_distance(centre, bone)[1])


def _fillet_ring(f: _Fillet, n: int) -> np.ndarray | None:
    """The polygon of one fillet piece: the arc from the lug side to the bone, closed inside."""
    q = f.centre
    r = float(np.linalg.norm(f.t1 - q))
    a1, a2 = (math.atan2(*(p - q)[::-1]) for p in (f.t1, f.t2))
    turn = (a2 - a1 + math.pi) % (2.0 * math.pi) - math.pi  # the short way, past the corner
    if r <= 0.0 or abs(turn) < 1e-9:
        return None  # no fillet, or the side leaves the bone tangentially: nothing to round
    steps = max(2, math.ceil(abs(turn) / (2.0 * math.pi / n)))
    angles = a1 + turn * np.arange(1, steps) / steps
    arc = q + r * np.column_stack([np.cos(angles), np.sin(angles)])
    # start and end just inside the lug and the bone, as deep as a chord's sagitta
    dip = r * (1.0 - math.cos(turn / steps))
    return np.vstack([[f.t1 - dip * f.normal], arc, [f.t2 - dip * (q - f.t2) / r], [f.inside]])


def _axis(lug: Lug) -> np.ndarray:
    tip = np.asarray(lug.tip, dtype=float)
    return tip / np.linalg.norm(tip)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _exit(start, along, normal, ring) -> tuple[float, np.ndarray]:
    """Distance along the ray from ``start`` (inside the convex ring) to the boundary, and the unit
    direction in which the boundary runs away from the lug (towards ``normal``) there."""
    a = ring
    e = np.roll(ring, -1, axis=0) - a
    d = np.broadcast_to(along, e.shape)
    denom = _cross(d, e)
    ok = np.abs(denom) > 1e-15
    safe = np.where(ok, denom, 1.0)
    u = np.where(ok, _cross(a - start, e) / safe, -np.inf)
    t = np.where(ok, _cross(a - start, d) / safe, -1.0)
    hit = ok & (u > 0.0) & (t >= -1e-9) & (t <= 1.0 + 1e-9)
    u_exit = float(np.min(u[hit]))
    vertex = start + u_exit * along
    ends = np.vstack([a[hit], a[hit] + e[hit]])
    w = ends[int(np.argmax((ends - vertex) @ normal))]  # the bone runs on away from the lug
    return u_exit, (w - vertex) / np.linalg.norm(w - vertex)


def _signed_distance(p, ring) -> tuple[float, np.ndarray]:
    """Signed distance from ``p`` to a convex CCW ring (negative inside) and the nearest boundary point."""
    a = ring
    e = np.roll(ring, -1, axis=0) - a
    t = np.clip(np.einsum("ij,ij->i", p - a, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
    q = a + t[:, None] * e
    d = np.linalg.norm(p - q, axis=1)
    k = int(np.argmin(d))
    inside = bool(np.all(_cross(e, p - a) >= 0.0))
    return (-float(d[k]) if inside else float(d[k])), q[k]


def _largest_fillet_ending_at(point, normal, bone) -> float:
    """Radius of the circle touching the lug side at ``point`` (on its outer side) and the bone."""

    def gap(r):
        return _signed_distance(point + r * normal, bone)[0] - r

    if gap(0.0) <= 0.0:
        return 0.0
    return _crossing(lambda r: -gap(r), 1.0)


def _crossing(f, step: float) -> float:
    """Where the rising function ``f`` (<= 0 at 0) turns positive, by doubling ``step`` and then
    bisection; infinite when it stays <= 0 however far (a circle that never reaches the bone)."""
    lo, hi = 0.0, step
    for _ in range(200):
        if f(hi) > 0.0:
            break
        lo, hi = hi, 2.0 * hi
    else:
        return math.inf
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) <= 0.0 else (lo, mid)
    return hi


def _pair(p) -> tuple[float, float]:
    return (float(p[0]), float(p[1]))
