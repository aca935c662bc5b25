"""The load case on the finger frame: stresses, safety factor, and the sweep over the range of motion."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from linkfinger.cad import kinematics
from linkfinger.fea.batch import solve_batch
from linkfinger.fea.errors import FrameError
from linkfinger.fea.materials import material as table_material
from linkfinger.fea.solver import solve
from linkfinger.fea.stress import max_von_mises
from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.frame import FingerFrame, build_finger_frame, tip_force_vectors
from linkfinger.pipeline.finger.sections import finger_sections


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
            "members": [vars(m) for m in self.members],
        }


def materials(config):
    part_material = config.material.resolve()
    string_material = table_material("nylon_monofilament", E=config.loads.string_modulus)
    return part_material, string_material


def analyse_pose(config, sections, cd: float, dg: float) -> PoseResult:
    """Solve the load case at string lengths (CD, DG) and recover stresses everywhere."""
    pose = kinematics.pose(config.design.linkage, cd, dg)
    part_material, string_material = materials(config)
    model = build_finger_frame(pose, sections, config.loads, part_material, string_material, config.fea.theory)
    try:
        result = solve(model.frame)
    except FrameError as exc:
        raise AnalysisError(f"the finger frame at CD = {cd:g}, DG = {dg:g} mm cannot carry the load case: "
                            f"{exc}") from None
    if len(result.slack_strings) == len(result.string_forces):
        raise AnalysisError(
            f"both strings go slack at CD = {cd:g}, DG = {dg:g} mm with loads.tip_angle = "
            f"{config.loads.tip_angle:g} deg: nothing holds the finger against the tip load "
            "(only the rubber loops); use a tip force that presses into the pad (tip_angle near -90)"
        )
    n_st = config.fea.stations_per_element
    members = []
    for name, section in model.element_section.items():
        length = model.frame.length(name)
        x = np.linspace(0.0, length, n_st)
        forces = result.member_forces(name, x)
        vm = max_von_mises(section, forces.N, forces.V, forces.M)
        k = vm.station
        members.append(
            MemberStress(name, model.element_part[name], vm.value, float(x[k]), vm.y, vm.fibre,
                         float(forces.N[k]), float(forces.V[k]), float(forces.M[k]))
        )
    worst = max(members, key=lambda m: m.max_von_mises)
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
        displacements={n: (d.ux, d.uy, d.rz) for n, d in result.displacements.items()},
    )


@dataclass
class SweepPose:
    """The headline numbers of the load case at one pose of a sweep."""

    CD: float
    DG: float
    pip_deg: float
    dip_deg: float
    max_von_mises: float
    fos: float
    member: str
    part: str
    max_displacement: float
    string_forces: dict
    slack_strings: list


@dataclass
class SweepResult:
    poses: list[SweepPose]
    worst: PoseResult  # the worst pose, analysed in full

    def to_dict(self) -> dict:
        return {
            "worst_fos": self.worst.fos,
            "worst_pose": {"CD": self.worst.CD, "DG": self.worst.DG,
                           "pip_deg": self.worst.pip_deg, "dip_deg": self.worst.dip_deg},
            "poses": [
                {"CD": p.CD, "DG": p.DG, "pip_deg": p.pip_deg, "dip_deg": p.dip_deg,
                 "max_von_mises_MPa": p.max_von_mises, "fos": p.fos, "member": p.member, "part": p.part,
                 "max_displacement_mm": p.max_displacement, "string_forces_N": p.string_forces,
                 "slack_strings": p.slack_strings}
                for p in self.poses
            ],
        }


def sweep(config, sections, n: int | None = None, progress=None) -> SweepResult:
    """The load case at n poses along the extension-to-flexion path (default fea.sweep_poses).

    All poses share one frame topology, so they are solved together (fea.batch) and their
    stresses recovered member by member for every pose at once; the worst pose is then analysed
    in full by :func:`analyse_pose`.
    """
    linkage = config.design.linkage
    path = kinematics.coupled_path(linkage, n or config.fea.sweep_poses)
    cds, dgs = np.array(path).T
    th1, th2 = kinematics.theta1(linkage, cds), kinematics.theta2(linkage, dgs)
    part_material, string_material = materials(config)
    model = build_finger_frame(kinematics.pose(linkage, *path[0]), sections, config.loads, part_material,
                               string_material, config.fea.theory)
    node_names = list(model.frame.nodes)
    forces = np.zeros((len(path), len(node_names), 3))
    forces[:, node_names.index("K"), :2] = tip_force_vectors(th1, th2, config.loads)
    try:
        batch = solve_batch(model.frame, model.node_xy(kinematics.points_many(linkage, th1, th2)), forces)
    except FrameError as exc:
        index = _pose_index(str(exc))
        where = f" at CD = {path[index][0]:g}, DG = {path[index][1]:g} mm" if index is not None else ""
        raise AnalysisError(f"the finger frame{where} cannot carry the load case: {exc}") from None
    string_names = [n for n in batch.axial_names if model.element_part[n] == "string"]
    slack = batch.slack[:, [batch.axial_names.index(n) for n in string_names]]
    if slack.all(axis=1).any():
        i = int(np.flatnonzero(slack.all(axis=1))[0])
        analyse_pose(config, sections, *path[i])  # raises the both-strings-slack error for that pose
    elements = list(model.element_section)
    stress = np.empty((len(elements), len(path)))
    for k, name in enumerate(elements):
        i = batch.beam_names.index(name)
        x = np.linspace(0.0, 1.0, config.fea.stations_per_element)[None, :] * batch.beam_length[:, [i]]
        f = batch.member_forces(name, x)
        vm = max_von_mises(model.element_section[name], f.N.ravel(), f.V.ravel(), f.M.ravel())
        stress[k] = vm.station_von_mises.reshape(x.shape).max(axis=1)
        if progress is not None and k % max(1, len(elements) // 10) == 0:
            progress()
    peak = stress.max(axis=0)
    member = stress.argmax(axis=0)
    moved = np.hypot(batch.displacements[..., 0], batch.displacements[..., 1]).max(axis=1)
    yield_strength = part_material.yield_strength
    pip, dip = 180.0 - np.degrees(th1), 180.0 - np.degrees(th2)
    results = [
        SweepPose(
            CD=float(cd), DG=float(dg), pip_deg=float(pip[p]), dip_deg=float(dip[p]),
            max_von_mises=float(peak[p]), fos=float(yield_strength / peak[p]) if peak[p] > 0 else float("inf"),
            member=elements[member[p]], part=model.element_part[elements[member[p]]],
            max_displacement=float(moved[p]),
            string_forces={n: float(batch.axial(n)[p]) for n in string_names},
            slack_strings=[n for n, s in zip(string_names, slack[p]) if s],
        )
        for p, (cd, dg) in enumerate(path)
    ]
    worst = min(range(len(results)), key=lambda p: results[p].fos)
    return SweepResult(results, analyse_pose(config, sections, *path[worst]))


def _pose_index(message: str) -> int | None:
    match = re.match(r"pose (\d+):", message)
    return int(match.group(1)) if match else None


def run_fea(config, pose=None, n_sweep=None, progress=None):
    """(the pose result, the sweep result); the pose defaults to the sweep's worst pose."""
    sections = finger_sections(config.design, config.fea.elements_per_bone, config.fea.elements_per_arm)
    result_sweep = sweep(config, sections, n_sweep, progress)
    detail = analyse_pose(config, sections, *pose) if pose is not None else result_sweep.worst
    return detail, result_sweep


def worst_pose(config) -> tuple[float, float]:
    """The pose (CD, DG) of the lowest safety factor over the configured sweep."""
    _, result_sweep = run_fea(config)
    return result_sweep.worst.CD, result_sweep.worst.DG
