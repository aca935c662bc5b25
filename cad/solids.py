"""Parametric solids of the three phalanges: pure functions Design -> manifold3d.Manifold.

Each part is one watertight body in its own frame (cad.design docstring): proximal = frame 0 with
A at the origin, intermediate = frame 1 with B at the origin, distal = frame 2 with H at the
origin; x runs along the bone to the next pin, +y is palmar, the pin axes are along z and the part
is symmetric about z = 0.

Construction of one part:

- bone: convex hull of circles (pin bosses of radius height/2, tip and pad on the distal), full
  width, its z-edges rounded with ``fillet_radius`` by hulling inset rings (exact for a convex
  outline, no minkowski);
- anchor lugs from the pin to C/E, D/F or G/I (``tongue_width`` thick, middle layer, on a tongue
  part; full width on the proximal, which has no tongue at its pin), the concave
  corners where their sides leave the bone rounded with ``corner_fillet_radius``
  (cad.solids_lug_roots);
- at a fork (proximal at B, intermediate at H): the middle slot ``tongue_width + 2 axial_clearance``
  wide is cut back to a flat bottom just behind the tongue part's outline (bone, lugs and their
  fillets) swept over the joint's swing plus ``motion_clearance``;
- at a tongue (intermediate at B, distal at H): the outer layers ``|z| >= tongue_width / 2`` are
  cut back to a flat shoulder just beyond the fork part's bone swept backwards over the same swing
  plus ``motion_clearance``. Flat cuts meet the bone faces square: a cut following the swept
  outline would graze them and leave knife-edge slivers thinner than two perimeters. Both kinds of
  cut stand one ``corner_fillet_radius`` further back and have their inside edges (along y)
  rounded with it (cad.solids_joint_cuts);
- holes, drawn circumscribed (vertex radius r / cos(pi/n)) so that they print at nominal size:
  pin holes along z with axes exactly at A, B, H; rubber-loop holes along z at E, F, I; string
  channels along the bone (x) through the palmar lugs, axes through C, D, G.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from manifold3d import CrossSection, FillRule, JoinType, Manifold, OpType

from linkfinger.cad import solids_joint_cuts as joint_cuts
from linkfinger.cad import solids_lug_roots as roots
from linkfinger.cad import solids_profiles as prof

# re-exported: the parts' names, and where their inside corners are (for stress-concentration work)
from linkfinger.cad.solids_joint_cuts import FORK_SLOT_BOTTOM, TONGUE_SHOULDER, Shoulder, shoulders  # noqa: F401
from linkfinger.cad.solids_lug_roots import LugRoot, lug_roots  # noqa: F401
from linkfinger.cad.solids_profiles import PART_FRAME, PART_NAMES, segment_count  # noqa: F401

EDGE_TOLERANCE = 1e-5  # mm; far below print resolution, far above float32 rounding at 100 mm
FILL_PROUD = 0.05  # mm: the square-edged fill round the proximal's pin stands that far outside the bone


@dataclass(frozen=True)
class Hole:
    """One hole of a part, in the part frame.

    ``point`` is the kinematic point its axis passes through, ``axis`` 'z' or 'x', ``diameter``
    the nominal (inscribed, printed) diameter, ``planes`` the coordinates along the axis of the
    mid-planes of the material it passes through (one per passage), so ``len(planes)`` is the
    number of handles (genus) the hole adds.
    """

    name: str
    role: str  # "pin", "string" or "loop"
    point: tuple[float, float]
    axis: str
    diameter: float
    planes: tuple[float, ...]


def holes(design, part: str) -> tuple[Hole, ...]:
    """Every hole of ``part`` with where its axis lies and how many walls it pierces."""
    L, P = design.linkage, design.parts
    cheek_mid = (P.slot_width / 2.0 + P.width / 2.0) / 2.0
    fork = (cheek_mid, -cheek_mid)
    pin = P.pin_hole_diameter
    out = {
        "proximal": [Hole("A", "pin", (0.0, 0.0), "z", pin, (0.0,)),
                     Hole("B", "pin", (L.AB, 0.0), "z", pin, fork)],
        "intermediate": [Hole("B", "pin", (0.0, 0.0), "z", pin, (0.0,)),
                         Hole("H", "pin", (L.BH, 0.0), "z", pin, fork)],
        "distal": [Hole("H", "pin", (0.0, 0.0), "z", pin, (0.0,))],
    }
    if part not in out:
        raise prof._bad_part(part)
    result = out[part]
    for lug in prof.lugs(design, part):
        if lug.role == "string":
            result.append(Hole(lug.point, "string", lug.tip, "x", P.string_channel_diameter, (lug.tip[0],)))
        else:
            result.append(Hole(lug.point, "loop", lug.tip, "z", P.loop_hole_diameter, (0.0,)))
    return tuple(result)


def expected_genus(design, part: str) -> int:
    """Number of through-holes (handles) the design gives ``part``: one per wall a hole pierces."""
    return sum(len(h.planes) for h in holes(design, part))


def build_part(design, part: str, segments: int | None = None) -> Manifold:
    """The solid of ``part`` ('proximal', 'intermediate' or 'distal') in its own frame."""
    if part not in PART_NAMES:
        raise prof._bad_part(part)
    return build_parts(design, segments)[part]


def build_parts(design, segments: int | None = None) -> dict[str, Manifold]:
    """All three solids, validated first (a bad parameter raises before any meshing)."""
    design.validate()
    return dict(_build_all(design, segment_count(design, segments)))


@lru_cache(maxsize=16)
def _build_all(design, n: int) -> tuple[tuple[str, Manifold], ...]:
    P = design.parts
    steps = joint_cuts.joint_cuts(design, n)
    out = []
    for part in PART_NAMES:
        solid = Manifold.batch_boolean([_rounded_slab(prof.body_circles(design, part), P.width,
                                                      P.fillet_radius, P.fillet_steps, n),
                                        _middle_layer(design, part, n)], OpType.Add)
        cuts = [m for c in steps if c.part == part for m in _joint_cut(design, c, n)]
        cuts += [_hole_solid(h, design, n) for h in holes(design, part)]
        solid = Manifold.batch_boolean([solid, *cuts], OpType.Subtract)
        # booleans on coincident planes leave ~1e-8 mm edges that collapse in a float32 STL
        out.append((part, solid.simplify(EDGE_TOLERANCE)))
    return tuple(out)


def _rounded_slab(circles, width: float, fillet: float, steps: int, n: int) -> Manifold:
    """Convex hull of the circles extruded to ``width`` with z-edges rounded by ``fillet``."""
    phis = np.linspace(0.0, np.pi / 2.0, steps + 1) if fillet > 0 else np.array([0.0])
    levels = []
    for phi in phis:
        inset = fillet * (1.0 - np.cos(phi))
        z = width / 2.0 - fillet + fillet * np.sin(phi) if fillet > 0 else width / 2.0
        xy = np.vstack([prof.ring(c, n, inset) for c in circles])
        for zz in (z, -z):
            levels.append(np.column_stack([xy, np.full(len(xy), zz)]))
    return Manifold.hull_points(np.vstack(levels))


def _middle_layer(design, part, n):
    """The lugs and their root fillets, ``roots.lug_thickness`` thick: the tongue's (the bone around
    them is full width until the tongue shoulder), or the full width on a part without a tongue."""
    P = design.parts
    rings = [prof.lug_ring(lug, P.lug_radius, P.lug_corner_radius, n) for lug in prof.lugs(design, part)]
    section = CrossSection(rings, FillRule.NonZero) + roots.lug_fillets(design, part, n)
    half = roots.lug_thickness(design, part) / 2.0
    layer = _slab(section, -half, half)
    if half < P.width / 2.0 or P.fillet_radius <= 0.0:
        return layer
    # full width: the bone's rounded z-edges would leave the sharp-edged lugs and fillets
    # overhanging a groove (a fin thinner than a perimeter where a fillet runs out on the bone), so
    # the bone is square-edged round the pin over its rounded bands |z| > width / 2 - fillet_radius.
    # The fill stands FILL_PROUD outside the bone's outline and starts that far below the bands:
    # faces or edges that coincided with the bone's would leave degenerate slivers in the union, and
    # much thinner features make the tetrahedral mesh of the 3D study explode
    fill = prof.body_outline(design, part, n).offset(FILL_PROUD, JoinType.Miter, 2.0, n) ^ _pin_block(design, part)
    band = P.width / 2.0 - P.fillet_radius - FILL_PROUD
    return Manifold.batch_boolean([layer, _slab(fill, band, half), _slab(fill, -half, -band)], OpType.Add)


def _pin_block(design, part) -> CrossSection:
    """A square round the part's pin, reaching boss + lug radius + fillet_radius from it: every lug root
    fillet (r < boss radius) ends inside it, and it ends in step faces across the rounded edges."""
    P = design.parts
    reach = P.boss_radius + P.lug_radius + P.fillet_radius
    return CrossSection.square((2.0 * reach, 2.0 * reach), center=True)


def _joint_cut(design, cut: joint_cuts.Shoulder, n: int) -> list[Manifold]:
    """The material a fork slot or tongue shoulder removes: convex x-z profiles swept along y (hulls
    keep every coordinate exact)."""
    span = 4.0 * (abs(cut.x) + design.parts.width + design.parts.height)
    out = []
    for ring in joint_cuts.joint_cut_profiles(design, cut, n):
        x, z = ring.T
        pts = [np.column_stack([x, np.full_like(x, y), z]) for y in (-span, span)]
        out.append(Manifold.hull_points(np.vstack(pts)))
    return out


def _slab(section: CrossSection, z0: float, z1: float) -> Manifold:
    return Manifold.extrude(section, z1 - z0).translate((0.0, 0.0, z0))


def _hole_solid(hole: Hole, design, n: int) -> Manifold:
    P = design.parts
    r = P.circumscribed_radius(hole.diameter, n)
    if hole.axis == "z":
        length = P.width + 2.0
        return Manifold.cylinder(length, r, r, n, True).translate((*hole.point, 0.0))
    # string channel along x through the lug tip only (the lug spans +-lug_radius in x there)
    length = 2.0 * P.lug_radius + 2.0
    cyl = Manifold.cylinder(length, r, r, n, True)
    z_to_x = np.array([[0.0, 0.0, 1.0, hole.point[0]], [1.0, 0.0, 0.0, hole.point[1]],
                       [0.0, 1.0, 0.0, 0.0]])  # x' = z, y' = x, z' = y: a proper rotation
    return cyl.transform(z_to_x)


def placed(solid: Manifold, transform: np.ndarray) -> Manifold:
    """``solid`` moved by a 4x4 homogeneous transform (e.g. from kinematics.frames)."""
    return solid.transform(np.asarray(transform, dtype=float)[:3, :])


# a solid is its own mirror image when it and its image differ by less than this fraction of its volume
MIRROR_TOLERANCE = 1e-9


def mid_plane_half(solid: Manifold) -> Manifold | None:
    """The half z >= 0 of a solid that is its own mirror image about z = 0, as every part is by
    construction (a model of it may then be the half), or None when it is not."""
    image = solid.mirror((0.0, 0.0, 1.0))
    difference = (solid - image).volume() + (image - solid).volume()
    if difference > MIRROR_TOLERANCE * solid.volume():
        return None
    return solid.trim_by_plane((0.0, 0.0, 1.0), 0.0)
