"""The load case on the finger frame at one pose: internal forces, stresses at every station, safety factor."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from linkfinger.cad import kinematics
from linkfinger.cad.errors import InputError as CadInputError
from linkfinger.cad.stops import joint_stops
from linkfinger.fea.errors import FrameError
from linkfinger.fea.materials import material as table_material
from linkfinger.fea.nonlinear import LINEAR_ROTATION_LIMIT, rotation_measure, solve_nonlinear
from linkfinger.fea.solver import solve
from linkfinger.fea.stress import max_von_mises, peak_von_mises_many
from linkfinger.pipeline import cache
from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.frame import FingerFrame, build_finger_frame
from linkfinger.pipeline.modes.strength import member_allowable


@dataclass
class MemberStress:
    element: str
    part: str
    max_von_mises: float  # MPa
    station: float  # mm from the element's start
    y: float  # mm from the centroid, + towards the palm side of the section
    fibre: str
    N: float  # internal forces at that station
    V: float
    M: float


@dataclass
class PoseResult:
    CD: float
    DG: float
    pip_deg: float
    dip_deg: float
    members: list[MemberStress]
    max_von_mises: float
    worst: MemberStress
    fos: float
    max_displacement: float
    max_displacement_node: str
    tip_displacement: tuple[float, float]
    string_forces: dict
    slack_strings: list
    spring_forces: dict
    mcp_reaction: dict
    condition_estimate: float
    equilibrium_residual: float
    theory: str
    model: FingerFrame = field(repr=False)
    displacements: dict = field(repr=False, default_factory=dict)
    # linear theory's validity at this pose, and (fea.geometry = "nonlinear") the same frame in large
    # rotations: {"linear": {"max_rotation_rad", "limit_rad", "within"}, "large_rotations": {...} | None}
    geometry: dict = field(default_factory=dict)
    stop_forces: dict = field(default_factory=dict)  # joint stop -> its contact force (N, >= 0)

    def to_dict(self) -> dict:
        return {
            **{key: getattr(self, key) for key in ("CD", "DG", "pip_deg", "dip_deg")},
            "theory": self.theory,
            "max_von_mises_MPa": self.max_von_mises,
            "location": {
                "member": self.worst.element,
                "part": self.worst.part,
                "station_mm": self.worst.station,
                "y_mm": self.worst.y,
                "fibre": self.worst.fibre,
            },
            "fos": self.fos,
            "max_displacement_mm": self.max_displacement,
            "max_displacement_node": self.max_displacement_node,
            "tip_displacement_mm": list(self.tip_displacement),
            "string_forces_N": self.string_forces,
            "slack_strings": self.slack_strings,
            "spring_forces_N": self.spring_forces,
            "mcp_reaction": self.mcp_reaction,
            "condition_estimate": self.condition_estimate,
            "equilibrium_residual": self.equilibrium_residual,
            "geometry": self.geometry,
            "stop_forces_N": self.stop_forces,
            "members": [vars(m) for m in self.members],
        }


# heights over the depth where each station's von Mises is maximised (plus the section's kinks and a
# parabolic refinement, fea.stress.max_von_mises): 101 finds the peak of the default design's
# stations within 1e-7 of 401 at a quarter of the cost, which the 10^4-pose sweep needs
DEPTH_SAMPLES = 101


def _member_stress(model, name, forces) -> MemberStress:
    """The largest von Mises over an element's stations, each with the section cut there."""
    stations = model.element_stations[name]
    _, (k,) = peak_von_mises_many([st.section for st in stations], forces.N[None, :], forces.V[None, :],
                                  forces.M[None, :], DEPTH_SAMPLES)
    station = stations[k]
    vm = max_von_mises(station.section, forces.N[k], forces.V[k], forces.M[k], DEPTH_SAMPLES)
    return MemberStress(name, model.element_part[name], vm.value, station.x, vm.y, vm.fibre,
                        float(forces.N[k]), float(forces.V[k]), float(forces.M[k]))


def materials(config):
    """(the part material, its ``yield_strength`` the allowable its members' FoS is against
    (``modes.strength.member_allowable``); the string material with the string's modulus)."""
    part_material = config.material.resolve()
    allowable, _ = member_allowable(config)
    part_material = replace(part_material, yield_strength=allowable, uts=max(part_material.uts, allowable))
    string_material = table_material("nylon_monofilament", E=config.loads.resolved_string_modulus)
    return part_material, string_material


STOP_SEARCH_DEG = 120.0  # how far beyond each stroke end the CAD is searched for the joint stops


def joint_stops_of(config) -> tuple:
    """The joint stops the frame models (``fea.joint_stops``): those found on the CAD."""
    if not config.fea.joint_stops:
        return ()
    return _found_stops(config.design)


# the CAD search (~0.6 s) on disk: the report's two processes both need it, at about the same time
@cache.persistent("joint-stops")
def _found_stops(design) -> tuple:
    try:
        stops = joint_stops(design, search_deg=STOP_SEARCH_DEG)
    except CadInputError:  # parts touching at a stroke end: print readiness reports it; no stop is modelled
        return ()
    return tuple(s for s in stops if s.found)


def finger_model(config, sections, pose, part_material=None, string_material=None) -> FingerFrame:
    """The finger frame of ``config`` at ``pose``, with its joint stops."""
    if part_material is None:
        part_material, string_material = materials(config)
    return build_finger_frame(pose, sections, config.loads, part_material, string_material, config.fea.theory,
                              joint_stops_of(config), config.design.linkage,
                              part_material.E * config.design.parts.width)


def analyse_pose(config, sections, cd: float, dg: float, pose=None) -> PoseResult:
    """Solve the load case at string lengths (CD, DG) (or at the kinematic ``pose`` given, which may lie
    beyond the stroke: a joint at its stop) and recover stresses everywhere."""
    pose = pose or kinematics.pose(config.design.linkage, cd, dg)
    cd, dg = pose.CD, pose.DG
    part_material, string_material = materials(config)
    model = finger_model(config, sections, pose, part_material, string_material)
    try:
        result = solve(model.frame)
    except FrameError as exc:
        raise AnalysisError(f"the finger frame at CD = {cd:g}, DG = {dg:g} mm cannot carry the load case: "
                            f"{exc}") from None
    held = [c.name for c in model.stops if not result.slack[result.axial_names.index(c.name)]]
    if len(result.slack_strings) == len(result.string_forces) and not held:
        raise AnalysisError(
            f"both strings go slack at CD = {cd:g}, DG = {dg:g} mm with loads.tip_angle = "
            f"{config.loads.tip_angle:g} deg: nothing holds the finger against the tip load "
            "(only the rubber loops); use a tip force that presses into the pad (tip_angle near -90)"
        )
    members = [_member_stress(model, name, result.member_forces(name, [st.x for st in stations]))
               for name, stations in model.element_stations.items() if stations]
    if not members:
        raise AnalysisError("the finger frame has no stress station: every cut of its members lies in a hole")
    worst = max(members, key=lambda m: m.max_von_mises)
    geometry = {"linear": rotation_check(model, result), "large_rotations": None}
    if config.fea.geometry == "nonlinear":
        geometry["large_rotations"] = _large_rotations(model, part_material.yield_strength, cd, dg)
    u = result.displacement_array
    magnitude = np.hypot(u[:, 0], u[:, 1])
    i_max = int(np.argmax(magnitude))
    tip = result.displacement("K")
    reaction = result.reaction("A")
    yield_strength = part_material.yield_strength
    return PoseResult(
        CD=float(cd), DG=float(dg), pip_deg=pose.pip_deg, dip_deg=pose.dip_deg,
        members=members, max_von_mises=worst.max_von_mises, worst=worst,
        fos=yield_strength / worst.max_von_mises if worst.max_von_mises > 0 else float("inf"),
        max_displacement=float(magnitude[i_max]), max_displacement_node=result.node_names[i_max],
        tip_displacement=(tip.ux, tip.uy),
        string_forces=result.string_forces, slack_strings=result.slack_strings,
        spring_forces=result.spring_forces,
        mcp_reaction={"fx_N": reaction.fx, "fy_N": reaction.fy, "mz_Nmm": reaction.mz},
        condition_estimate=float(result.conditioning.unscaled),
        equilibrium_residual=float(result.equilibrium.relative),
        theory=config.fea.theory, model=model,
        displacements={n: (d.ux, d.uy, d.rz) for n, d in result.displacements.items()}, geometry=geometry,
        stop_forces={c.name: float(result.contact_forces.get(c.name, 0.0)) for c in model.stops},
    )


def rotation_check(model, result) -> dict:
    """{"max_rotation_rad", "limit_rad", "within"}: the largest member chord rotation of ``result`` (a
    linear or nonlinear solve of ``model``) against linear theory's limit (fea.nonlinear)."""
    rotation = float(rotation_measure(model.frame, result))
    return {"max_rotation_rad": rotation, "limit_rad": LINEAR_ROTATION_LIMIT,
            "within": bool(rotation <= LINEAR_ROTATION_LIMIT)}


def _large_rotations(model, allowable: float, cd: float, dg: float) -> dict:
    """The pose's frame solved in large rotations: tip displacement, string forces, max von Mises, FoS."""
    try:
        result = solve_nonlinear(model.frame)
    except FrameError as exc:  # the gate fails it (finger.nonlinear); the detail says why
        return {"converged": False, "error": f"the finger frame at CD = {cd:g}, DG = {dg:g} mm cannot carry the "
                                             f"load case in large rotations: {exc}"}
    peak = max((_member_stress(model, name, result.member_forces(name, [st.x for st in stations])).max_von_mises
                for name, stations in model.element_stations.items() if stations), default=0.0)
    tip = result.displacement("K")
    return {"converged": True, "tip_displacement_mm": [tip.ux, tip.uy], "max_rotation_rad": float(result.max_rotation),
            "string_forces_N": result.string_forces, "contact_forces_N": result.contact_forces,
            "max_von_mises_MPa": peak, "fos": allowable / peak if peak > 0 else float("inf"),
            "load_steps": len(result.load_factors)}
