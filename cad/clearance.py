"""Joint clearances measured on the solids, and the collision-free range of motion.

- radial gap: ``Manifold.min_gap`` between each part and a pin of nominal diameter on the joint
  axis (a 8n-gon, within 1e-4 mm of a true circle at these sizes);
- axial gap: ``min_gap`` between the fork and tongue parts restricted to an annulus around the pin
  (there the fork is just its two cheeks and the tongue its middle layer);
- range of motion: ``min_gap`` between neighbour pairs over a grid of (CD, DG). The relative pose
  of proximal and intermediate depends on CD alone and that of intermediate and distal on DG
  alone, so those pairs are checked on the CD (DG) samples of the grid; proximal-distal on every
  grid pose.

Parts closer than ``tolerance`` count as colliding: at zero clearance faces touch (gap 0) and a
printed pair would fuse or jam.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from manifold3d import Manifold

from linkfinger.cad import kinematics, solids
from linkfinger.cad import solids_profiles as prof
from linkfinger.cad.params import ParameterError

CONTACT_TOLERANCE = 0.01  # mm


@dataclass(frozen=True)
class RadialGap:
    joint: str
    part: str
    pin_diameter: float
    gap: float  # mm, pin surface to hole wall


@dataclass(frozen=True)
class AxialGap:
    joint: str
    gap: float  # mm, tongue face to fork cheek


@dataclass(frozen=True)
class PairClearance:
    pair: tuple[str, str]
    min_gap: float  # mm (capped at the search length)
    worst_cd: float
    worst_dg: float
    poses: int


@dataclass(frozen=True)
class ClearanceReport:
    radial: tuple[RadialGap, ...]
    axial: tuple[AxialGap, ...]
    motion: tuple[PairClearance, ...]
    tolerance: float

    @property
    def min_gap(self) -> float:
        gaps = [g.gap for g in self.radial] + [g.gap for g in self.axial]
        return float(min(gaps + [p.min_gap for p in self.motion]))

    @property
    def collides(self) -> bool:
        return self.min_gap < self.tolerance

    def to_dict(self) -> dict:
        return {"collides": self.collides, "min_gap": self.min_gap, "tolerance": self.tolerance,
                "radial": [asdict(g) for g in self.radial], "axial": [asdict(g) for g in self.axial],
                "motion": [asdict(p) for p in self.motion]}


def _tongue_in_fork_frame(joint: prof.Joint, angle: float) -> np.ndarray:
    return kinematics.dh_transform(joint.origin[0], 0.0, 0.0, angle)


def _pin(design, joint: prof.Joint, n: int) -> Manifold:
    P = design.parts
    return Manifold.cylinder(P.width + 4.0, P.pin_diameter / 2.0, P.pin_diameter / 2.0, 8 * n,
                             True).translate((*joint.origin, 0.0))


def radial_gaps(design, segments: int | None = None, search_length: float = 2.0) -> tuple[RadialGap, ...]:
    """Gap between a nominal pin and each part's hole at B and H (fork frame, extension)."""
    built, n = solids.build_parts(design, segments), solids.segment_count(design, segments)
    out = []
    for j in prof.joints(design):
        pin = _pin(design, j, n)
        to_fork = _tongue_in_fork_frame(j, 0.0)
        for part, solid in ((j.fork, built[j.fork]), (j.tongue, solids.placed(built[j.tongue], to_fork))):
            out.append(RadialGap(j.point, part, design.parts.pin_diameter, solid.min_gap(pin, search_length)))
    a_pin = Manifold.cylinder(design.parts.width + 4.0, design.parts.pin_diameter / 2.0,
                              design.parts.pin_diameter / 2.0, 8 * n, True)
    out.insert(0, RadialGap("A", "proximal", design.parts.pin_diameter,
                            built["proximal"].min_gap(a_pin, search_length)))
    return tuple(out)


def axial_gaps(design, segments: int | None = None, search_length: float = 2.0) -> tuple[AxialGap, ...]:
    """Gap between each tongue face and its fork cheek, measured around the pin."""
    P = design.parts
    built, n = solids.build_parts(design, segments), solids.segment_count(design, segments)
    r_in = P.circumscribed_radius(P.pin_hole_diameter, n) + 0.1
    r_out = P.boss_radius - 0.1
    out = []
    for j in prof.joints(design):
        height = P.width + 4.0
        annulus = (Manifold.cylinder(height, r_out, r_out, 4 * n, True)
                   - Manifold.cylinder(height, r_in, r_in, 4 * n, True)).translate((*j.origin, 0.0))
        cheeks = built[j.fork] ^ annulus
        tongue = solids.placed(built[j.tongue], _tongue_in_fork_frame(j, 0.0)) ^ annulus
        out.append(AxialGap(j.point, cheeks.min_gap(tongue, search_length)))
    return tuple(out)


def motion_clearance(design, n_cd: int = 9, n_dg: int = 9, segments: int | None = None,
                     search_length: float = 2.0) -> tuple[PairClearance, ...]:
    """Smallest gap of each part pair over an n_cd x n_dg grid of string lengths."""
    for name, value in (("n_cd", n_cd), ("n_dg", n_dg)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 2:
            raise ParameterError(name, value, "must be an integer >= 2")
    if not (isinstance(search_length, (int, float)) and 0.0 < search_length <= 100.0):
        raise ParameterError("search_length", search_length, "must be > 0 and <= 100 mm", "mm")
    L = design.linkage
    built = solids.build_parts(design, segments)
    cds = np.linspace(*L.range_of("CD"), n_cd)
    dgs = np.linspace(*L.range_of("DG"), n_dg)
    th1 = kinematics.theta1(L, cds)
    th2 = kinematics.theta2(L, dgs)
    out = []

    def worst(pair, gaps, cd_of, dg_of):
        k = int(np.argmin(gaps))
        return PairClearance(pair, float(gaps[k]), float(cd_of[k]), float(dg_of[k]), len(gaps))

    # proximal-intermediate in frame 0; the DG reported is any (it does not matter): the first
    gaps = [built["proximal"].min_gap(solids.placed(built["intermediate"],
                                                     kinematics.frames(L, t, 0.0)[1]), search_length)
            for t in th1]
    out.append(worst(("proximal", "intermediate"), gaps, cds, np.full(n_cd, dgs[0])))
    # intermediate-distal in frame 1
    gaps = [built["intermediate"].min_gap(solids.placed(built["distal"],
                                                         kinematics.dh_transform(L.BH, 0.0, 0.0, t)),
                                          search_length) for t in th2]
    out.append(worst(("intermediate", "distal"), gaps, np.full(n_dg, cds[0]), dgs))
    gaps, cd_of, dg_of = [], [], []
    for cd, t1 in zip(cds, th1):
        for dg, t2 in zip(dgs, th2):
            gaps.append(built["proximal"].min_gap(solids.placed(built["distal"],
                                                                kinematics.frames(L, t1, t2)[2]),
                                                  search_length))
            cd_of.append(cd)
            dg_of.append(dg)
    out.append(worst(("proximal", "distal"), gaps, cd_of, dg_of))
    return tuple(out)


def clearance_report(design, n_cd: int = 9, n_dg: int = 9, tolerance: float = CONTACT_TOLERANCE,
                     segments: int | None = None, search_length: float = 2.0) -> ClearanceReport:
    """Radial, axial and range-of-motion clearances; ``collides`` if any gap < ``tolerance``."""
    if not (isinstance(tolerance, (int, float)) and 0.0 < tolerance < search_length):
        raise ParameterError("tolerance", tolerance, f"must be > 0 and < search_length = {search_length:g} mm", "mm")
    return ClearanceReport(
        radial_gaps(design, segments, search_length),
        axial_gaps(design, segments, search_length),
        motion_clearance(design, n_cd, n_dg, segments, search_length),
        float(tolerance),
    )
