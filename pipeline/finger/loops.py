"""The rubber loops E-F (proximal to intermediate) and F-I (intermediate to distal): their force at a pose.

A loop is a linear spring of stiffness ``loads.rubber_stiffness`` that holds ``loads.rubber_N`` with the
finger straight (both strings at their longest, CD_max and DG_max: the pose the loops return the finger
to, the paper's section 2). Flexing stretches it, so at any other pose it pulls with

    rubber_N + rubber_stiffness x (its length there - its length straight),

never less than 0 (a rubber loop cannot push). Every model of the finger takes its loops' forces from
here: the frame at each pose of a sweep, the grasp's statics, the stop poses of the dorsal case.
"""

from __future__ import annotations

import numpy as np

from linkfinger.cad import kinematics

LOOPS = (("E", "F"), ("F", "I"))


def straight_lengths(linkage) -> dict[str, float]:
    """Each loop's length (mm) with the finger straight, where it holds ``rubber_N``."""
    (_, cd_hi), (_, dg_hi) = linkage.range_of("CD"), linkage.range_of("DG")
    straight = kinematics.pose(linkage, cd_hi, dg_hi)
    return {f"{a}{b}": float(getattr(straight, f"{a}{b}")) for a, b in LOOPS}


def loop_force(loads, length, straight_length):
    """The force (N) of a loop ``length`` mm long that is ``straight_length`` mm long straight."""
    return np.maximum(loads.rubber_N + loads.rubber_stiffness * (np.asarray(length, dtype=float) - straight_length),
                      0.0)


def loop_forces(linkage, loads, pose) -> dict[str, float]:
    """{"EF", "FI"} -> N at ``pose`` (a cad.kinematics pose)."""
    rest = straight_lengths(linkage)
    return {name: float(loop_force(loads, getattr(pose, name), rest[name])) for name in rest}


def loop_forces_many(linkage, loads, points: np.ndarray) -> np.ndarray:
    """(P, 2) the forces of E-F and F-I at P poses, from their points (P, 12, 2) in
    ``kinematics.POINT_NAMES`` order (``kinematics.points_many``)."""
    rest = straight_lengths(linkage)
    index = {name: k for k, name in enumerate(kinematics.POINT_NAMES)}
    out = np.empty((points.shape[0], len(LOOPS)))
    for j, (a, b) in enumerate(LOOPS):
        length = np.hypot(*(points[:, index[b]] - points[:, index[a]]).T)
        out[:, j] = loop_force(loads, length, rest[f"{a}{b}"])
    return out
