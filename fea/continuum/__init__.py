"""Continuum verification FEA: 2D plane stress (P2 triangles) and 3D solids (P2 tetrahedra).

General toolkit: geometry comes in as polygons (mm) or closed triangle surfaces; supports
and loads are data with `where` predicates on coordinates. Units: mm, N, MPa.
"""

from .base import ContinuumResult, p2_basis
from .materials import IsotropicMaterial, von_mises_3d, von_mises_plane_stress
from .meshing import Circle, Refinement, load_surface, mesh_polygon, tetrahedralize_surface
from .mirror import MirrorPlane
from .plane_stress import (
    BearingLoad,
    EdgeClamp,
    EdgePressure,
    EdgeTraction,
    HoleTorque,
    PatchForce,
    PinnedHole,
    PlaneStressResult,
    PointSupport,
    RegionClamp,
    solve_plane_stress,
)
from .results import PeakStress
from .solid3d import (
    CylinderBearingLoad,
    CylinderTorque,
    FaceClamp,
    FaceForce,
    FaceTraction,
    PatchClamp,
    SolidResult,
    solve_solid,
)

__all__ = [
    "BearingLoad",
    "Circle",
    "ContinuumResult",
    "CylinderBearingLoad",
    "CylinderTorque",
    "EdgeClamp",
    "EdgePressure",
    "EdgeTraction",
    "FaceClamp",
    "FaceForce",
    "FaceTraction",
    "HoleTorque",
    "IsotropicMaterial",
    "MirrorPlane",
    "PatchClamp",
    "PatchForce",
    "PeakStress",
    "PinnedHole",
    "PlaneStressResult",
    "PointSupport",
    "Refinement",
    "RegionClamp",
    "SolidResult",
    "load_surface",
    "mesh_polygon",
    "p2_basis",
    "solve_plane_stress",
    "solve_solid",
    "tetrahedralize_surface",
    "von_mises_3d",
    "von_mises_plane_stress",
]
