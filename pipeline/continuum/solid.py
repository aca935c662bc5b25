"""3D (P2 tetrahedra) model of one phalanx: the exported CAD mesh with the frame's loads.

The part's triangle mesh (``cad.export.part_mesh``, the same surface as its STL), or rather its
half z >= 0 (``model_surface``: the part and its loads are mirror images of themselves about the
mid-plane, so the half model, held normal to the plane, answers for the whole part), is
tetrahedralised by TetGen. Loads, in the part frame (z = 0 is the mid-plane), as on the whole part:

- pins and loop holes (axes along z): ``CylinderBearingLoad`` on the hole wall;
- string channels (axes along x): the component across the channel as a ``CylinderBearingLoad``
  on the channel wall; the component along it (the string pulling along its channel, held by
  its knot or turn) as a uniform ``FaceForce`` on the lug face the knot bears on, an annulus of
  ``KNOT_RADII`` channel radii around the exit;
- the MCP clamp moment at A as a ``CylinderTorque``, a uniform tangential shear on the A hole wall;
- the fingertip load at K as a uniform ``FaceForce`` on the pad faces within ``TIP_PATCH`` mm.

The faceted walls carry the analytic tractions to O(h^2), so the loads balance to ~1e-3 rather
than round-off; the part is held by one small clamped patch at the back of its proximal boss
(``SUPPORT_RADIUS``, at least the faces round the surface vertex there), whose reaction is that
small imbalance (reported).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from linkfinger.cad.export import part_mesh, to_trimesh
from linkfinger.cad.solids import build_part, mid_plane_half
from linkfinger.fea.continuum import (
    CylinderBearingLoad,
    CylinderTorque,
    FaceForce,
    IsotropicMaterial,
    MirrorPlane,
    PatchClamp,
    solve_solid,
    tetrahedralize_surface,
)
from linkfinger.pipeline.continuum import solutions
from linkfinger.pipeline.finger.frame import TIP_PATCH

KNOT_RADII = (1.0, 2.5)
SUPPORT_RADIUS = 1.5


# circle segments of the meshed surface: the stations' sections do not depend on it (fillets have
# their own steps), only the hole facets do; 16 keeps the 3D study (h = 4, 2, 1.5 mm) within ~40 s
SURFACE_SEGMENTS = 16
# TetGen's quality bounds. The exported surface has edges down to ~1e-3 mm (where fillets meet
# booleans), and a radius-edge bound of 2 with 10 degree dihedrals refines round each of them:
# 50k tetrahedra (246k DOF) at any maximum edge of 4 mm or more, and 3.5-6.5 GB to solve. At 5 and
# no dihedral bound the same part meshes into 12k (67k DOF) at 5 mm and the bone stations of the
# default design move by 0.1-1 % against the finer-quality study's finest level (P2 elements
# tolerate the flatter tetrahedra; the hole peaks, classified singular or mesh-dependent, move more)
RADIUS_EDGE_RATIO = 5.0
MIN_DIHEDRAL_DEG = 0.0


def wall_tolerance(segments: int = SURFACE_SEGMENTS) -> float:
    """Relative radial tolerance that finds a circumscribed n-gon hole's wall: its vertices sit at
    r / cos(pi / n), 2 % outside r at 16 segments."""
    return 1.0 / math.cos(math.pi / segments) - 1.0 + 0.01


@lru_cache(maxsize=8)
def model_surface(design, part: str, segments: int = SURFACE_SEGMENTS):
    """(surface, mirror plane or None): the part's exported surface (circles of ``segments``) or, as
    every part is its own mirror image about its mid-plane z = 0 and so are the loads (all in the
    plane), the half z >= 0 of it, cut by that plane (``fea.continuum.mirror``). The half model gives
    the whole part's stresses with half the DOF: the default proximal's three-level study took 3.8 s
    and 0.46 GB (the process's peak) against 8.9 s and 0.66 GB for the whole part."""
    half = mid_plane_half(build_part(design, part, segments))
    if half is None:
        return part_mesh(design, part, segments), None
    return to_trimesh(half), MirrorPlane(axis=2, offset=0.0)


def model_volume(design, part: str, segments: int = SURFACE_SEGMENTS) -> float:
    """Volume (mm^3) of the part's 3D model: the part's, or its half's."""
    return float(model_surface(design, part, segments)[0].volume)


@lru_cache(maxsize=8)
def mesh_solid(design, part: str, h: float, segments: int = SURFACE_SEGMENTS):
    """Tetrahedra of the part's 3D model (``model_surface``), max edge ~h (mm)."""
    surface = model_surface(design, part, segments)[0]
    return tetrahedralize_surface(surface.vertices, surface.faces, h, RADIUS_EDGE_RATIO, MIN_DIHEDRAL_DEG)


def solid_loads(design, geometry, loads, segments: int = SURFACE_SEGMENTS):
    """fea.continuum 3D load objects for one part's PartLoads (geometry: a PlaneGeometry)."""
    P = design.parts
    tol = wall_tolerance(segments)
    holes = {h.name: h for h in geometry.holes}
    out = []
    for p in loads.loads:
        if loads.negligible(p.magnitude) and loads.negligible(p.moment, geometry.holes[0].radius):
            continue
        fx, fy = p.force
        if p.name not in holes:
            kx, ky = p.point
            out.append(FaceForce(lambda x, kx=kx, ky=ky: np.hypot(x[0] - kx, x[1] - ky) <= TIP_PATCH, (fx, fy, 0.0)))
            continue
        g = holes[p.name]
        cx, cy = g.center
        if g.role == "string":
            if not loads.negligible(fy):
                out.append(CylinderBearingLoad((cx, cy, 0.0), (1.0, 0.0, 0.0), g.radius, abs(fy),
                                               (0.0, math.copysign(1.0, fy), 0.0), rel_tol=tol))
            if not loads.negligible(fx):
                face_x = cx - math.copysign(P.lug_radius, fx)
                r0, r1 = (k * g.radius for k in KNOT_RADII)

                def knot(x, face_x=face_x, cy=cy, r0=r0, r1=r1):
                    rho = np.hypot(x[1] - cy, x[2])
                    return (np.abs(x[0] - face_x) < 1e-3) & (rho >= r0) & (rho <= r1)

                out.append(FaceForce(knot, (fx, 0.0, 0.0)))
            continue
        if not loads.negligible(p.magnitude):
            out.append(CylinderBearingLoad((cx, cy, 0.0), (0.0, 0.0, 1.0), g.radius, p.magnitude,
                                           (fx / p.magnitude, fy / p.magnitude, 0.0), rel_tol=tol))
        if not loads.negligible(p.moment, g.radius):
            out.append(CylinderTorque((cx, cy, 0.0), (0.0, 0.0, 1.0), g.radius, p.moment, rel_tol=tol))
    return out


def solid_support(design, geometry):
    """The clamped patch at the back of the proximal boss: the faces within SUPPORT_RADIUS of its
    mid-plane point, and always those round the surface vertex nearest to it (a coarse level of a
    deep bone facets its boss with faces whose centroids all lie farther out: parts.height = 14 mm,
    h = 4 mm, nearest centroid 2.1 mm)."""
    pin = next(h for h in geometry.holes if h.role == "pin" and h.center == (0.0, 0.0))
    back = (pin.center[0] - design.parts.boss_radius, pin.center[1], 0.0)
    return [PatchClamp(back, SUPPORT_RADIUS, name="support patch")]


def solve_part_3d(design, geometry, loads, material: IsotropicMaterial, h: float,
                  segments: int = SURFACE_SEGMENTS):
    """The part's 3D model at TetGen maximum edge h (mm), solved (or read from the disk cache)."""
    mirror = model_surface(design, geometry.part, segments)[1]

    def solve(unit_loads, unit_material):
        return solve_solid(mesh_solid(design, geometry.part, h, segments), unit_material,
                           solid_support(design, geometry), solid_loads(design, geometry, unit_loads, segments),
                           mirror=mirror)

    return solutions.solution("solid", (design, geometry.part, h, segments, RADIUS_EDGE_RATIO, MIN_DIHEDRAL_DEG,
                                        mirror), loads, material, solve)
