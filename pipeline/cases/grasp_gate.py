"""The power grasp in the gate: the contact forces of ``cases.grasp`` put on the finger frame.

The cylinder is ``loads.grasp_diameter`` placed as ``cases.grasp.default_grasp_cylinders`` places it
(over the straight finger's intermediate, gripped by the intermediate and the distal); the actuator
pulls with ``loads.grasp_actuator_N``, by default the largest C-D tension the pinch case needs over
the stroke box (the actuator that holds the paper's pinch; through the pulleys C-D carries its whole
pull, ``cases.grasp``). At the pose where the finger closes on the cylinder, the frame carries:

- each touching phalanx's contact force (normal to the cylinder, through its centre) at the contact
  point, as a point load on the bone nearest it with the couple of its offset from the bone's axis;
- the flexors' tensions T_CD and T_DG as the strings' pretensions, and the loops' forces as the
  springs' preloads (the sweep's own: ``finger.loops`` at the pose, as the grasp's statics has them);
- a stop moment (a joint at its stroke end) as equal and opposite couples on the two parts.

A phalanx whose contact force would be negative cannot hold the cylinder (ejection): the cylinder is
pushed out, and the actuator, still pulling, closes the empty finger on to its full-flexion stops
(``cases.catalog.stop_angles``). No placement that both phalanges grip (another design, another
diameter) ends there too. The case is then checked at the stops, with T_CD and T_DG of the same pull
as constant forces (a stalled actuator keeps pulling whatever the parts give), the loops at their
force there, and the stops carrying the rest; its note says why (in ``check``, the report and the
JSON). Without a flexion stop nothing holds the finger against its actuator: the case fails (FoS 0).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from linkfinger.cad import kinematics
from linkfinger.pipeline.cases.catalog import MissingStop, stop_angles
from linkfinger.pipeline.cases.grasp import actuation_moments, default_grasp_cylinders, flexor_tensions, power_grasp
from linkfinger.pipeline.errors import InputError
from linkfinger.pipeline.finger.loops import loop_forces
from linkfinger.pipeline.finger.sweep import FORCES, PoseEvaluator

PIN_OF = {"PIP": ("B", "proximal"), "DIP": ("H", "intermediate")}
CONSTANT_FORCE_EA = 1e-9  # of the string's EA: its tension moves by ~1e-9 x EA x the strain the parts give


@dataclass
class GraspGate:
    poses: list
    lowest: object
    largest: dict
    grasp: object  # the GraspResult
    note: str = ""
    missing_stop: object = None  # the MissingStop when nothing holds the finger against its actuator
    actuator_force: float = 0.0  # N, the pull the case was checked at


def grasp_actuator_force(config, pinch_gate) -> float:
    """loads.grasp_actuator_N, or the pinch case's largest C-D tension (module docstring)."""
    if config.loads.grasp_actuator_N is not None:
        return config.loads.grasp_actuator_N
    return float(pinch_gate.largest["CD"].forces["CD"])


def grasp_result(config, actuator_force: float):
    """The GraspResult of the configured cylinder, or (None, why) when no placement grips it."""
    try:
        ((diameter, centre),) = default_grasp_cylinders(config, (config.loads.grasp_diameter,))
        return power_grasp(config, diameter, centre, actuator_force), ""
    except InputError as exc:
        return None, str(exc)


def _on_bone(model, pose, point):
    """(element, mm from its start, lever (dx, dy) from that point of the axis to ``point``) of the bone
    member (A-B, B-H, H-J, J-K) nearest ``point`` at ``pose``."""
    best = None
    for member in ("AB", "BH", "HJ", "JK"):
        pa, pb = np.asarray(pose.points[member[0]], float), np.asarray(pose.points[member[1]], float)
        axis = pb - pa
        length = float(np.hypot(*axis))
        t = min(max(float((np.asarray(point) - pa) @ axis) / length**2, 0.0), 1.0)
        foot = pa + t * axis
        distance = float(np.hypot(*(np.asarray(point) - foot)))
        if best is None or distance < best[0]:
            best = (distance, member, t * length, np.asarray(point) - foot)
    _, member, x, lever = best
    element, local = model.element_at(member, x)
    return element, local, lever


def ejection_note(grasp) -> str:
    forces = ", ".join(f"{part} {c.force:.3g} N" for part, c in grasp.contacts.items() if c.touching)
    return (f"the {' and the '.join(grasp.ejected)} cannot hold the {grasp.diameter:g} mm cylinder (contact forces "
            f"{forces} at {grasp.actuator_force:.4g} N of pull): the finger does not grasp it (ejection)")


def closing_on_nothing(config, sections, factors, actuator_force: float, why: str, grasp=None) -> GraspGate:
    """The actuator's pull with nothing held (the cylinder ejected, or no placement grips it): the
    finger closes on to its full-flexion stops, which carry T_CD and T_DG (module docstring)."""
    try:
        th1, th2 = stop_angles(config, load="the actuator's pull")
    except MissingStop as exc:  # nothing holds the finger against its actuator: it fails (gates.py)
        return GraspGate([], None, {}, grasp, f"{why}; {exc}", missing_stop=exc, actuator_force=actuator_force)
    flat = replace(config, loads=replace(config.loads, tip_N=0.0))
    evaluate = PoseEvaluator(flat, sections, factors)
    frame = evaluate.model.frame
    for name, tension in flexor_tensions(actuator_force).items():
        member = frame.members[name]
        # the actuator pulls with its force whatever the parts' deflection: a string of negligible EA
        # keeps its pretension (an elastic string would relax as the stops and bones give)
        weak = replace(member.material, E=member.material.E * CONSTANT_FORCE_EA)
        frame.members[name] = replace(member, initial_force=tension, material=weak)
    (pose,) = evaluate.at_angles(np.array([th1]), np.array([th2]))
    at = f"(PIP {pose.pip_deg:.1f}°, DIP {pose.dip_deg:.1f}°)"
    if closes_against_loops(config, th1, th2, actuator_force):
        note = (f"{why}; the actuator's {actuator_force:.4g} N then closes the finger on to its full-flexion stops, "
                f"which carry the strings' pull: checked there {at}")
    else:
        note = (f"{why}; the actuator's {actuator_force:.4g} N cannot close the empty finger against its rubber "
                f"loops, which pull harder at the full-flexion stops: checked there anyway {at}")
    return GraspGate([pose], pose, dict.fromkeys(FORCES, pose), grasp, note, actuator_force=actuator_force)


def closes_against_loops(config, th1: float, th2: float, actuator_force: float) -> bool:
    """Whether the strings' pull flexes both joints against the loops at joint angles (th1, th2): the
    distal about H (D-G against F-I) and intermediate + distal about B (C-D against E-F), the moment
    balances of ``cases.grasp``. A string always flexes its joint; the loops' moment opposes it."""
    linkage = config.design.linkage
    pose = kinematics.pose_at_angles(linkage, th1, th2)
    moments = actuation_moments(pose, flexor_tensions(actuator_force), loop_forces(linkage, config.loads, pose))
    return all((flexing + opening) * flexing > 0.0 for flexing, opening in moments.values())


def grasp_gate(config, sections, factors, pinch_gate) -> GraspGate:
    """The grasp's frame at the pose where the finger closes on the cylinder (module docstring)."""
    actuator = grasp_actuator_force(config, pinch_gate)
    grasp, why = grasp_result(config, actuator)
    if grasp is None or grasp.ejected:
        return closing_on_nothing(config, sections, factors, actuator, why or ejection_note(grasp), grasp)
    loads = grasp.frame_loads()
    flat = replace(config, loads=replace(config.loads, tip_N=0.0))
    evaluate = PoseEvaluator(flat, sections, factors)
    model, frame = evaluate.model, evaluate.model.frame
    for name, tension in loads.string_tensions.items():
        frame.members[name] = replace(frame.members[name], initial_force=float(tension))
    for point, force in loads.contact_forces.values():
        element, at, lever = _on_bone(model, grasp.pose, point)
        moment = float(lever[0] * force[1] - lever[1] * force[0])
        frame.add_member_load(element, at, fx=force[0], fy=force[1], mz=moment)
    for joint, moment in loads.stop_moments.items():
        if moment:
            pin, fork = PIN_OF[joint]
            evaluate.add_nodal_load(pin, mz=float(moment))
            evaluate.add_nodal_load(model.frame.members[model.bone_elements[fork][-1]].start, mz=-float(moment))
    (pose,) = evaluate.at_angles(np.array([grasp.pose.theta1]), np.array([grasp.pose.theta2]))
    return GraspGate([pose], pose, dict.fromkeys(FORCES, pose), grasp, actuator_force=actuator)
