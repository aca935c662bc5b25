"""Deflection compared between the frame and the continuum models: the sag of each bone.

Each model holds a part differently (the frame clamps A and the parts hang on each other, the
continuum models pin the part's proximal hole and stop its rotation), so absolute displacements
are not comparable. The sag is the displacement across the bone at mid-bone minus the chord
through two points near its ends,

    sag = v(x_mid) - ((x_1 - x_mid) v(x_0) + (x_mid - x_0) v(x_1)) / (x_1 - x_0),

v in the part frame (y palmar) on the bone axis (y = 0). A rigid translation or (small) rotation
adds nothing to it, so it measures only the bone's own bending and shear deformation. The points
are the frame's bone nodes next to each joint and the one nearest to mid-bone: one element away
from the pin holes, the loads on their walls and the continuum models' supports, whose local
deformation would otherwise enter (and converge slowly). In 3D, v is the mean over the planes
across the width that have material there (a fork's cheeks, a tongue, the full width).
"""

from __future__ import annotations

import numpy as np

from linkfinger.pipeline.finger.frame import BONES

Z_PLANES = 15


def _bone_axis(model, part: str) -> tuple[np.ndarray, float]:
    """(unit vector from the bone's proximal joint to its distal one, global; bone length mm)."""
    start, end = BONES[part]
    a, b = (np.array([model.frame.nodes[k].x, model.frame.nodes[k].y]) for k in (start, end))
    length = float(np.linalg.norm(b - a))
    return (b - a) / length, length


def sag_points(model, part: str) -> tuple[tuple[str, str, str], tuple[float, float, float]]:
    """(node names, x in the part frame (mm)) of the three points of the sag."""
    names = model.bone_elements[part]
    n = len(names)
    if n < 3:
        raise ValueError(f"fea.elements_per_bone={n} is invalid for the bone sag: must be >= 3")
    start, end = BONES[part]
    length = _bone_axis(model, part)[1]
    idx = (1, n // 2, n - 1)
    return tuple(f"{start}{end}#{i}" for i in idx), tuple(length * i / n for i in idx)


def _chord_sag(x, v) -> float:
    (x0, xm, x1), (v0, vm, v1) = x, v
    return float(vm - ((x1 - xm) * v0 + (xm - x0) * v1) / (x1 - x0))


def frame_sag(model, frame_result, part: str) -> dict:
    """Sag (mm) of the part's bone in the frame solution, and the x of its three points."""
    nodes, x = sag_points(model, part)
    axis = _bone_axis(model, part)[0]
    normal = np.array([-axis[1], axis[0]])  # the part frame is a rotation of the global one

    def v(name):
        d = frame_result.displacement(name)
        return float(normal @ np.array([d.ux, d.uy]))

    return {"sag_mm": _chord_sag(x, [v(n) for n in nodes]), "x_mm": list(x)}


def _v(result, x: float, width: float) -> float:
    if result.mesh.dim() == 2:
        return float(result.displacement_at(np.array([[x], [0.0]]))[1, 0])
    values = []
    for z in np.linspace(-width / 2, width / 2, Z_PLANES + 2)[1:-1]:
        try:
            values.append(result.displacement_at(np.array([[x], [0.0], [z]]))[1, 0])
        except ValueError:  # this plane cuts a slot, not the material
            continue
    if not values:
        raise ValueError(f"x={x:g} mm: no plane across the width has material on the bone axis")
    return float(np.mean(values))


def continuum_sag(result, x, width: float) -> float:
    """Sag (mm) of a bone in a 2D or 3D continuum result (part frame, z = 0 mid-plane) at the
    three x of :func:`frame_sag`."""
    return _chord_sag(x, [_v(result, xi, width) for xi in x])
