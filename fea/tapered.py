"""Fibre stresses of a linearly tapered beam from the exact wedge solutions (plane stress).

Engineering beam theory takes the normal stress on a cross-section as linear, sigma = N/A - M y / I,
whatever the slope of the faces. On a tapered member that misses a term of order
tan(alpha) V d / M (alpha: the angle between the faces, d: the depth): the inclined face must be
traction-free, so it carries shear, and the stress along it differs from the flexure formula. On a
stubby, tapered bone (M / (V d) ~ 1, tan(alpha) ~ 0.1) that is ~10 %.

A straight-sided wedge has closed-form fields that leave both faces traction-free: the radial
(Flamant) field sigma_r = (a cos t + b sin t) / r for a force at the apex, and Inglis's field
sigma_r = -4 C sin 2t / r^2, tau = 2 C (cos 2t - cos 2beta) / r^2 for a moment (t measured from the
bisector, faces at t = +-beta). Away from load introduction (Saint-Venant) the stress in a tapered
beam is their sum, with the section's force and moment carried to the apex. At a face the state is
uniaxial along the face, so von Mises there is |sigma_r|.

Units: mm, N, MPa; forces and moments per member (the thickness divides them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InputError

# |slope difference| below which the faces count as parallel: the wedge fields' force and moment
# parts grow like 1/spread and cancel, losing log10(1/spread) digits, while the flexure formula's
# error there is O(spread)
PARALLEL_TOL = 1e-6
SERIES_BELOW = 1e-2  # half-angle (rad) below which the wedge integrals are taken from their series


@dataclass(frozen=True)
class FibreStresses:
    """Signed stress along each face at the section (MPa): top (larger y) and bottom."""

    top: float
    bottom: float
    tapered: bool  # False: faces parallel, the flexure formula's values


def _cross(a, b) -> float:
    return a[0] * b[1] - a[1] * b[0]


def _rectangle_flexure(y_top, y_bottom, N, M, thickness):
    depth = y_top - y_bottom
    area, inertia = depth * thickness, thickness * depth**3 / 12.0
    return N / area - M * (depth / 2) / inertia, N / area + M * (depth / 2) / inertia


def _odd_part(beta: float) -> float:
    """beta - sin(2 beta) / 2, without cancellation for small beta."""
    if beta < SERIES_BELOW:
        b2 = beta * beta
        return beta**3 * (2.0 / 3.0 - b2 * (2.0 / 15.0 - b2 * 4.0 / 315.0))
    return beta - 0.5 * math.sin(2 * beta)


def _moment_integral(beta: float) -> float:
    """sin(2 beta) - 2 beta cos(2 beta), without cancellation for small beta."""
    if beta < SERIES_BELOW:
        b2 = beta * beta
        return beta**3 * (8.0 / 3.0 - b2 * (16.0 / 15.0 - b2 * 16.0 / 105.0))
    return math.sin(2 * beta) - 2 * beta * math.cos(2 * beta)


def wedge_fibre_stresses(x: float, y_top: float, slope_top: float, y_bottom: float, slope_bottom: float,
                         N: float, S: float, M: float, thickness: float) -> FibreStresses:
    """Stress along the top and bottom faces at the section x of a plate of uniform thickness.

    The faces are the lines through (x, y_top) and (x, y_bottom) with the given slopes dy/dx. The
    section's stress resultants are those acting on the material at smaller x from the material at
    larger x: N along +x, S along +y, M counter-clockwise about the mid-depth point (x, (y_top +
    y_bottom) / 2), so that the flexure formula reads sigma = N/A - M (y - y_mid) / I and the shear is
    S = -dM/dx. Parallel faces give the flexure formula exactly.
    """
    values = (x, y_top, slope_top, y_bottom, slope_bottom, N, S, M, thickness)
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"wedge_fibre_stresses arguments={values!r} are invalid: must all be finite")
    if not y_top > y_bottom:
        raise InputError(f"y_top={y_top!r} mm is invalid: must be > y_bottom={y_bottom!r} mm")
    if not thickness > 0:
        raise InputError(f"thickness={thickness!r} mm is invalid: must be > 0")
    n, s, m = N / thickness, S / thickness, M / thickness  # per unit thickness
    depth = y_top - y_bottom
    spread = slope_top - slope_bottom
    if abs(spread) < PARALLEL_TOL:
        top, bottom = _rectangle_flexure(y_top, y_bottom, N, M, thickness)
        return FibreStresses(top, bottom, False)
    apex_x = x - depth / spread
    apex = (apex_x, y_bottom + slope_bottom * (apex_x - x))
    mid = (x, 0.5 * (y_top + y_bottom))
    top_point, bottom_point = (x, y_top), (x, y_bottom)
    # the wedge's own frame: origin at the apex, x' along the bisector pointing at the section
    angle_top = math.atan2(top_point[1] - apex[1], top_point[0] - apex[0])
    angle_bottom = math.atan2(bottom_point[1] - apex[1], bottom_point[0] - apex[0])
    half = 0.5 * ((angle_top - angle_bottom + math.pi) % (2 * math.pi) - math.pi)
    bisector = angle_bottom + half
    beta = abs(half)
    # the part of the wedge between the apex and the section receives the resultants: from the
    # material at larger x when the apex is behind the section, from the smaller-x side otherwise
    sign = 1.0 if apex_x < x else -1.0
    force = (sign * n, sign * s)
    moment_apex = sign * (m + _cross((mid[0] - apex[0], mid[1] - apex[1]), (n, s)))
    c, sn = math.cos(bisector), math.sin(bisector)
    fx, fy = c * force[0] + sn * force[1], -sn * force[0] + c * force[1]  # in the wedge frame
    a = fx / (beta + 0.5 * math.sin(2 * beta))
    b = fy / _odd_part(beta)
    C = moment_apex / (2.0 * _moment_integral(beta))

    def sigma_r(point, t):
        r = math.hypot(point[0] - apex[0], point[1] - apex[1])
        return (a * math.cos(t) + b * math.sin(t)) / r - 4.0 * C * math.sin(2 * t) / r**2

    t_top = (angle_top - bisector + math.pi) % (2 * math.pi) - math.pi
    t_bottom = (angle_bottom - bisector + math.pi) % (2 * math.pi) - math.pi
    return FibreStresses(sigma_r(top_point, t_top), sigma_r(bottom_point, t_bottom), True)
