"""Mesh convergence of the finger frame: every member subdivided into n, 2n, 4n, ... elements (n = half
the model default, so the default model is the second level).

Refining the frame also samples the varying CAD section ever finer (each element takes the cut at
its own middle), so the stepped beams converge to the real tapering phalanx. Quantities: tip
deflection, peak von Mises and the safety factor, at one pose (default: the sweep's worst).
"""

from __future__ import annotations

import numpy as np

from linkfinger.fea.convergence import run_study
from linkfinger.pipeline import cache
from linkfinger.pipeline.finger.load_case import analyse_pose
from linkfinger.pipeline.finger.sections import finger_sections
from linkfinger.pipeline.modes.strength import printed_walls

QUANTITIES = {"tip deflection": "mm", "max von Mises": "MPa", "FoS": "-"}


def _elements(config, level: int) -> int:
    """Elements per member at ``level``: n, 2n, 4n, ... with n half the model default."""
    return max(1, max(config.fea.elements_per_bone, config.fea.elements_per_arm) // 2) * 2**level


def _level_sections(config, level: int):
    n = _elements(config, level)
    return finger_sections(config.design, n, n, config.fea.stations_per_element, printed_walls(config))


def study_sections(config, levels: int, first: int = 0) -> None:
    """The sections of the study's levels ``first`` .. ``levels`` - 1, computed ahead (into the caches:
    ``finger_sections`` keeps them on disk, where the report's worker reads them for its study)."""
    for level in range(first, levels):
        _level_sections(config, level)


def frame_convergence(config, pose: tuple[float, float], levels: int = 4, progress: bool = True):
    """A fea.convergence StudyResult for the frame at ``pose`` (CD, DG); read from the disk cache when
    this configuration, pose and number of levels were studied before."""
    bone = config.design.linkage.AB

    def build(level: int):
        n = _elements(config, level)
        sections = _level_sections(config, level)
        result = analyse_pose(config, sections, *pose)
        tip = float(np.hypot(*result.tip_displacement))
        n_dof = 3 * len(result.model.frame.nodes)
        return n_dof, bone / n, {"tip deflection": tip, "max von Mises": result.max_von_mises, "FoS": result.fos}

    # a pure function of the configuration: the disk cache (pipeline.cache) answers a repeated report
    return cache.cached("frame-convergence", repr((config, tuple(pose), levels)),
                        lambda: run_study(build, levels=levels, refinement_ratio=2.0, units=QUANTITIES,
                                          progress=progress))
