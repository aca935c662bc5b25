"""Which load cases there are, what each one loads, and over which poses it is checked.

- pinch: the paper's case (section 4): ``loads.tip_N`` at the pad K at ``loads.tip_angle`` from the
  distal axis (-90: normal to the pad, pressing it towards the back of the finger), the strings
  holding it. Every pose of the (CD, DG) stroke box is reachable (the finger is underactuated).
- dorsal: ``loads.dorsal_N`` on the back of the fingertip at K, normal to the distal axis towards the
  palm (pushing a door with the back of the finger). It flexes the finger: the flexor strings go
  slack and only the rubber loops resist, so the finger turns until its full-flexion joint stops
  touch (``cad.stops``): beyond the stroke box, at the stops' angles. The case is checked there,
  with the stops as unilateral contacts: that is the pose the load drives every other pose into.
- lateral: ``loads.lateral_N`` sideways at K, out of the finger's plane, at every pose of the box:
  out-of-plane bending and torsion of the bones (``fea.out_of_plane``).
- grasp: a cylinder of ``loads.grasp_diameter`` closed on by the paper's pulley actuation
  (Figure 4) with ``loads.grasp_actuator_N``; the contact forces per phalanx follow from
  quasi-static equilibrium (``cases.grasp``).

The magnitudes' sources are in the README ("Load cases"). A magnitude of 0 leaves the case out.
"""

from __future__ import annotations

import math
from dataclasses import replace

from linkfinger.pipeline.errors import AnalysisError

CASES = ("pinch", "grasp", "dorsal", "lateral")
IN_PLANE_TIP_CASES = ("pinch", "dorsal")  # a tip load at K in the finger's plane: the frame sweep

TITLES = {
    "pinch": "the paper's tip force normal to the pad",
    "grasp": "power grasp of a cylinder through the pulley actuation",
    "dorsal": "dorsal push on the back of the fingertip, carried by the joint stops",
    "lateral": "lateral (sideways) force at the fingertip, out of the finger's plane",
}

DORSAL_ANGLE = 90.0  # deg from the distal axis: normal to it, towards the palm


def magnitude(config, case: str) -> float:
    """The case's load (N); 0 leaves it out of the gate."""
    loads = config.loads
    if case == "pinch":
        return loads.tip_N
    if case == "dorsal":
        return loads.dorsal_N
    if case == "lateral":
        return loads.resolved_lateral_N
    if case == "grasp":
        return 1.0 if loads.grasp_actuator_N is None else loads.grasp_actuator_N
    raise ValueError(f"unknown load case {case!r}")  # a caller's bug: names are validated in check.cases


def active_cases(config) -> tuple[str, ...]:
    """The cases the gate runs: those of ``check.cases`` whose magnitude is not 0."""
    return tuple(c for c in config.check.cases if magnitude(config, c) > 0.0)


def in_plane_config(config, case: str):
    """The configuration whose tip load at K is the case's (pinch: unchanged; dorsal: its force
    towards the palm), for the in-plane frame model."""
    if case == "pinch":
        return config
    if case == "dorsal":
        return replace(config, loads=replace(config.loads, tip_N=config.loads.dorsal_N, tip_angle=DORSAL_ANGLE))
    raise ValueError(f"load case {case!r} is not a tip load in the finger's plane")


def pose_box(config, case: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """((CD low, high), (DG low, high)) of the poses the case is checked over (dorsal: see
    :func:`stop_angles`)."""
    linkage = config.design.linkage
    return linkage.range_of("CD"), linkage.range_of("DG")


class MissingStop(AnalysisError):
    """A load case needs a joint stop the CAD does not have (or the frame does not model)."""


def stop_angles(config, direction: str = "flexion", load: str = "the dorsal load") -> tuple[float, float]:
    """(theta1, theta2) rad with both joints at their ``direction`` stops: where the dorsal load (and
    the actuator's pull on an empty finger) drives it (direction "flexion"). MissingStop names a
    joint without that stop and the ``load`` it cannot carry."""
    from linkfinger.pipeline.finger.load_case import STOP_SEARCH_DEG, joint_stops_of

    stops = {s.joint: s for s in joint_stops_of(config) if s.direction == direction}
    for joint in ("PIP", "DIP"):
        if joint not in stops:
            why = ("fea.joint_stops = false: the frame models no stop" if not config.fea.joint_stops else
                   f"nothing stops it within {STOP_SEARCH_DEG:g} deg beyond the stroke (cad.stops)")
            raise MissingStop(f"the {joint} joint has no {direction} stop to carry {load}: {why}")
    return math.radians(stops["PIP"].theta_deg), math.radians(stops["DIP"].theta_deg)
