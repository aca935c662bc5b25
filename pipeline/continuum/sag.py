"""Deflection compared between the frame and the continuum models: the sag of each bone.

Each model holds a part differently (the frame clamps A and the parts hang on each other, the
continuum models pin the part's proximal hole and stop its rotation), so absolute displacements
are not comparable. The sag is the displacement across the bone at mid-bone minus the chord
through two points near its ends,

    sag = v(x_mid) - ((x_1 - x_mid) v(x_0) + (x_mid - x_0) v(x_1)) / (x_1 - x_0),

v in the part frame (y palmar) on the bone axis (y = 0). A rigid translation or (small) rotation
adds nothing to it, so it measures only the bone's own bending and shear deformation. The chord's
ends lie ``END_FRACTION`` of the bone from each joint (one element of the default 8-element frame
bone), and at least half a ``parts.min_wall`` outside the pin hole (a short bone with a large pin;
the boss wall is at least min_wall thick, so the point stays in the material): away from
the pin holes, the loads on their walls and the continuum models' supports, whose local
deformation would otherwise enter (and converge slowly). The points do not depend on the frame's
mesh (``fea.elements_per_bone``, which may be 1): the frame's v between its nodes is the exact
field of its elements (no load acts along a bone, so M is linear and the shear strain constant in
each element; see :func:`frame_deflection`). In 3D, v is the mean over the planes across the width
that have material there (a fork's cheeks, a tongue, the full width).
"""

from __future__ import annotations

import numpy as np

from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.frame import BONES

Z_PLANES = 15
END_FRACTION = 0.125


def _bone_axis(model, part: str) -> tuple[np.ndarray, float]:
    """(unit vector from the bone's proximal joint to its distal one, global; bone length mm)."""
    start, end = BONES[part]
    a, b = (np.array([model.frame.nodes[k].x, model.frame.nodes[k].y]) for k in (start, end))
    length = float(np.linalg.norm(b - a))
    return (b - a) / length, length


def sag_points(design, length: float) -> tuple[float, float, float]:
    """x (part frame, mm) of the chord's ends and the mid-bone point of a bone ``length`` long."""
    P = design.parts
    x0 = max(END_FRACTION * length, P.pin_hole_diameter / 2.0 + 0.5 * P.min_wall)
    return x0, 0.5 * length, length - x0


def frame_deflection(model, frame_result, part: str, xs) -> list[float]:
    """The frame's displacement across the bone (mm, part-frame y) at ``xs`` along it (mm).

    In a bone element (start node 1, local s in [0, L]) with no load along it, M is linear and the
    shear strain gamma constant, so with M = EI d(theta)/ds and dv/ds = theta + gamma,
    v(s) = v1 + (theta1 + gamma) s + (M1 s^2 / 2 + M' s^3 / 6) / EI; gamma follows from v(L) = v2.
    At a node this is the node's displacement, so the field is the frame's own."""
    names = model.bone_elements[part]
    axis = _bone_axis(model, part)[0]
    normal = np.array([-axis[1], axis[0]])  # the element's local y (the part frame is a rotation)
    compiled = model.frame.compile()
    EI = dict(zip(compiled.beam_names, compiled.beam_EI))
    lengths = [model.frame.length(n) for n in names]
    starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    out = []
    for x in xs:
        i = min(int(np.searchsorted(starts, x, side="right")) - 1, len(names) - 1)
        name, L, s = names[i], lengths[i], float(x - starts[i])
        member = model.frame.members[name]
        d1, d2 = frame_result.displacement(member.start), frame_result.displacement(member.end)
        v1, v2 = (float(normal @ np.array([d.ux, d.uy])) for d in (d1, d2))
        M0, ML = frame_result.member_forces(name, [0.0, L]).M

        def bend(t, M0=M0, slope=(ML - M0) / L, ei=EI[name]):
            return (M0 * t * t / 2.0 + slope * t**3 / 6.0) / ei

        gamma = (v2 - v1 - bend(L)) / L - d1.rz
        out.append(v1 + (d1.rz + gamma) * s + bend(s))
    return out


def frame_sag(design, model, frame_result, part: str) -> dict:
    """Sag (mm) of the part's bone in the frame solution, and the x of its three points."""
    x = sag_points(design, _bone_axis(model, part)[1])
    return {"sag_mm": _chord_sag(x, frame_deflection(model, frame_result, part, x)), "x_mm": list(x)}


def _chord_sag(x, v) -> float:
    (x0, xm, x1), (v0, vm, v1) = x, v
    return float(vm - ((x1 - xm) * v0 + (xm - x0) * v1) / (x1 - x0))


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
        raise AnalysisError(f"bone sag at x = {x:g} mm: no plane across the width has material on the bone axis")
    return float(np.mean(values))


def continuum_sag(result, x, width: float) -> float:
    """Sag (mm) of a bone in a 2D or 3D continuum result (part frame, z = 0 mid-plane) at the
    three x of :func:`frame_sag`."""
    return _chord_sag(x, [_v(result, xi, width) for xi in x])
