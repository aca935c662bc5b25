"""The plane models the gate measures its stress concentrations on: each phalanx at one pose.

One plane-stress solve per part at ``H_GATE`` (the verification study's level 1), its mesh refined at
the pin and loop holes and at the lug-root fillets (as on the study's level 0), loaded by the frame's
forces at the pose. The hole Kt and the lug-root Kt both read it; cached per (configuration, pose).
"""

from __future__ import annotations

from functools import lru_cache

from linkfinger.cad.solids_profiles import PART_NAMES
from linkfinger.pipeline.continuum import plane
from linkfinger.pipeline.continuum.loads import frame_state, part_material

H_GATE = 1.0  # mm: global mesh size of the gate's plane models (the verification study's level 1)
# the lug-root fillets as on the study's level 0 (r / 4): the governing corners' peaks there are
# within 0.2 % of the finest level's on the default design, at 0.6 s less per check
CORNER_H_GATE = 2.0


@lru_cache(maxsize=8)
def gate_models(config, pose: tuple[float, float]) -> dict:
    """{'frame': (PoseResult, FrameResult), 'parts': part -> (PlaneGeometry, PartLoads, PlaneStressResult)}."""
    result, frame_result, loads = frame_state(config, pose)
    material = part_material(config)
    parts = {}
    for part in PART_NAMES:
        geometry = plane.plane_geometry(config.design, part)
        parts[part] = (geometry, loads[part], plane.solve_part(config.design, geometry, loads[part], material, H_GATE,
                                                                     CORNER_H_GATE))
    return {"frame": (result, frame_result), "parts": parts}
