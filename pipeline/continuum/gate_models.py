"""The plane models the gate measures its stress concentrations on: each phalanx at one pose.

One plane-stress solve per part at ``H_GATE``, its mesh refined at the pin and loop holes and at the
lug-root fillets, loaded by the frame's forces at the pose. The hole Kt and the lug-root Kt both read
it; cached per (configuration, pose), and on disk with the other plane solutions (``solutions``). It is
the mesh of the verification study's finest level: at the sweep's worst pose, the study the report's
worker makes there reads the gate's solutions instead of solving them again.
"""

from __future__ import annotations

from functools import lru_cache

from linkfinger.cad.solids_profiles import PART_NAMES
from linkfinger.pipeline.continuum import plane
from linkfinger.pipeline.continuum.loads import frame_state, part_material

H_GATE = 1.0  # mm: global mesh size of the gate's plane models (the verification study's finest level)


@lru_cache(maxsize=8)
def gate_models(config, pose: tuple[float, float]) -> dict:
    """{'frame': (PoseResult, FrameResult), 'parts': part -> (PlaneGeometry, PartLoads, PlaneStressResult)}."""
    result, frame_result, loads = frame_state(config, pose)
    material = part_material(config)
    parts = {}
    for part in PART_NAMES:
        geometry = plane.plane_geometry(config.design, part)
        parts[part] = (geometry, loads[part], plane.solve_part(config.design, geometry, loads[part], material, H_GATE))
    return {"frame": (result, frame_result), "parts": parts}
