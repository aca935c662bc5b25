"""An independent large-rotation equilibrium of the finger: rigid phalanges, the same strings,
rubber loops and dead tip load as the frame model, solved as two joint angles.

Test-only. It shares nothing with the frame solvers but the kinematics (the D-H points): the
equilibrium is the stationary potential energy in the joint angles (theta1, theta2),

    sum_m F_m(l_m) dl_m/dtheta_i - F_tip . dx_K/dtheta_i = 0,

with each string's tension N0 + EA (l - l0) / l0 while positive (l0 its length at the unloaded
pose, N0 its pretension: the frame's tension-only member) and each loop's force P0 + k (l - l_s),
l_s its length with the finger straight (CD and DG at their longest), where it holds P0.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import root

from linkfinger.cad import kinematics

STRINGS = (("C", "D"), ("D", "G"))
LOOPS = (("E", "F"), ("F", "I"))


def _lengths(linkage, th1, th2):
    points = kinematics.points_at_angles(linkage, th1, th2)
    return ({a + b: float(np.hypot(*(points[b] - points[a]))) for a, b in STRINGS + LOOPS}, points)


def rigid_link_equilibrium(linkage, cd, dg, *, tip_N, tip_angle_deg, string_EA, string_N, rubber_N,
                           rubber_stiffness):
    """(theta1, theta2, tip displacement (dx, dy), string tensions) of the loaded finger starting
    from the pose (CD, DG); the tip load is dead: its direction is set at the unloaded pose."""
    th0 = np.array([float(kinematics.theta1(linkage, cd)), float(kinematics.theta2(linkage, dg))])
    rest, points0 = _lengths(linkage, *th0)
    (_, cd_hi), (_, dg_hi) = linkage.range_of("CD"), linkage.range_of("DG")
    straight, _ = _lengths(linkage, float(kinematics.theta1(linkage, cd_hi)), float(kinematics.theta2(linkage, dg_hi)))
    angle = th0.sum() + math.radians(tip_angle_deg)
    force = tip_N * np.array([math.cos(angle), math.sin(angle)])

    def member_forces(lengths):
        out = {}
        for a, b in STRINGS:
            name = a + b
            out[name] = max(0.0, string_N + string_EA * (lengths[name] - rest[name]) / rest[name])
        for a, b in LOOPS:
            name = a + b
            out[name] = max(0.0, rubber_N + rubber_stiffness * (lengths[name] - straight[name]))
        return out

    def potential_gradient(th):
        h = 1e-6
        grad = np.zeros(2)
        lengths, _ = _lengths(linkage, *th)
        forces = member_forces(lengths)
        for i in range(2):
            step = np.zeros(2)
            step[i] = h
            (lp, pp), (lm, pm) = _lengths(linkage, *(th + step)), _lengths(linkage, *(th - step))
            grad[i] = sum(forces[n] * (lp[n] - lm[n]) / (2 * h) for n in forces)
            grad[i] -= force @ ((pp["K"] - pm["K"]) / (2 * h))
        return grad

    solution = root(potential_gradient, th0, method="hybr", options={"xtol": 1e-11})
    scale = tip_N * np.linalg.norm(points0["K"] - points0["A"]) + 1.0
    residual = float(np.max(np.abs(potential_gradient(solution.x))))
    if residual > 1e-7 * scale:  # the finite-difference gradient's noise floor is ~1e-9 of the moments
        raise RuntimeError(f"rigid-link equilibrium did not converge: {solution.message} (residual {residual:.3g})")
    lengths, points = _lengths(linkage, *solution.x)
    tensions = member_forces(lengths)
    return solution.x, points["K"] - points0["K"], {n: tensions[n] for n in ("CD", "DG")}
