"""`linkfinger fea --case grasp|lateral`: what the case does to the finger, in numbers and words."""

from __future__ import annotations

import math

from linkfinger.cad import kinematics
from linkfinger.pipeline.cases.grasp_gate import grasp_actuator_force, grasp_result
from linkfinger.pipeline.cases.lateral import _Lateral, lateral_allowable, lateral_gate
from linkfinger.pipeline.continuum.corner_kt import corner_factors, corner_kts
from linkfinger.pipeline.finger.sweep import model_sections, sweep
from linkfinger.pipeline.report.model import text_table


def case_detail(config, case: str, pose=None) -> tuple[dict, str]:
    """(JSON data, terminal text) of the grasp or lateral case; ``pose`` (CD, DG) details the lateral
    case at that pose instead of its worst."""
    if case == "grasp":
        return _grasp(config)
    if case == "lateral":
        return _lateral(config, pose)
    raise ValueError(f"no detail for load case {case!r}")  # a caller's bug: the CLI sends the tip cases elsewhere


def _grasp(config):
    sections = model_sections(config)
    pinch = sweep(config, sections, None, None, forces=True, detail=False)
    force = grasp_actuator_force(config, pinch)
    grasp, why = grasp_result(config, force)
    if grasp is None:
        return {"grasp": None, "note": why}, (f"no grasp: {why}; the actuator closes the empty finger on to its "
                                              "full-flexion stops, where the gate checks the case")
    data = grasp.to_dict()
    p = grasp.pose
    rows = [[part, "yes" if c.touching else "no", f"{c.force:.4g}" if c.touching else "-",
             "EJECTED" if c.ejected else ""] for part, c in grasp.contacts.items()]
    text = "\n".join([
        f"cylinder {grasp.diameter:g} mm at ({grasp.centre[0]:.2f}, {grasp.centre[1]:.2f}) mm; actuator pull "
        f"{grasp.actuator_force:.4g} N ({_pull_source(config)}); "
        f"flexors C-D {grasp.string_tensions['CD']:.4g} N, D-G {grasp.string_tensions['DG']:.4g} N",
        f"closing sequence: {' -> '.join(grasp.sequence)}; final pose CD {p.CD:.2f}, DG {p.DG:.2f} mm "
        f"(PIP {p.pip_deg:.1f}°, DIP {p.dip_deg:.1f}°)",
        text_table(["phalanx", "touching", "contact force N", ""], rows, ".4g"),
        f"equilibrium residuals (N mm): {', '.join(f'{k} {v:.2g}' for k, v in grasp.residuals.items())}",
        ("ejection: " + ", ".join(grasp.ejected) + " cannot hold the cylinder (a negative contact force); "
         "the actuator then closes the empty finger on to its full-flexion stops, where the gate checks the "
         "case") if grasp.ejected else "every touching phalanx holds (no ejection)",
    ])
    return {"grasp": data}, text


def _pull_source(config) -> str:
    return "loads.grasp_actuator_N" if config.loads.grasp_actuator_N is not None else "what the pinch case needs"


def _lateral(config, pose):
    sections = model_sections(config)
    linkage = config.design.linkage
    worst_linear = sweep(config, sections, None, None, detail=False).lowest
    corners = corner_kts(config, (worst_linear.CD, worst_linear.DG))
    factors = corner_factors(corners)
    if pose is not None:
        kinematics.pose(linkage, *pose)  # a pose outside the stroke is bad input
        evaluate = _Lateral(config, sections, factors)
        at = evaluate(float(kinematics.theta1(linkage, pose[0])), float(kinematics.theta2(linkage, pose[1])))
        poses = [at]
    else:
        gate = lateral_gate(config, sections, factors)
        at, poses = gate.lowest, gate.poses
    allowable, why = lateral_allowable(config)
    data = {"lateral_N": config.loads.resolved_lateral_N, "allowable_MPa": allowable, "allowable_basis": why,
            "pose": {"CD": at.CD, "DG": at.DG, "pip_deg": at.pip_deg, "dip_deg": at.dip_deg},
            "max_von_mises_MPa": at.max_von_mises, "fos": at.fos, "member": at.member, "part": at.part,
            "kt": at.kt, "max_uz_mm": at.max_displacement, "joint_forces_N": dict(at.forces),
            "poses_evaluated": len(poses)}
    rows = [[name, f"{force:.4g}"] for name, force in at.forces.items()]
    text = "\n".join([
        f"sideways force {config.loads.resolved_lateral_N:g} N at K (out of the finger's plane), with the strings' "
        "pretension and the loops' preload in the plane",
        f"{'pose given' if pose is not None else f'worst of {len(poses)} poses'}: CD {at.CD:.2f}, DG {at.DG:.2f} mm "
        f"(PIP {at.pip_deg:.1f}°, DIP {at.dip_deg:.1f}°)",
        f"max combined von Mises {at.max_von_mises:.4g} MPa at {at.member} ({at.part})"
        + (f", corner Kt {at.kt:.3g}" if at.kt > 1.0 else "")
        + f"; against {allowable:.4g} MPa ({why}): FoS {at.fos:.3g}" if math.isfinite(at.fos) else "no stress",
        f"largest out-of-plane displacement {at.max_displacement:.4g} mm",
        "joint forces (pins with their out-of-plane couple; 'tongue': the tongue's hole):",
        text_table(["force", "N"], rows, ".4g"),
    ])
    return data, text
