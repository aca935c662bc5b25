"""The load case over every reachable pose: the (CD, DG) stroke box, gridded, then refined at its minima.

The finger is underactuated: when a grasped object stops one phalanx the other keeps closing, so
every pair of string lengths (CD, DG) in the stroke box is reachable, not only the coupled path
CD = DG. The sweep solves a ``fea.sweep_grid`` x ``fea.sweep_grid`` grid over the whole box in one
batch, then refines around the ``CANDIDATES`` lowest local minima of the grid's FoS: a 5 x 5
pattern around each, centred on the best pose found so far, its span halved ``REFINE_LEVELS`` times
from one grid spacing (every candidate in one batch per level). So the worst pose is located to
1/2^REFINE_LEVELS of a grid cell (0.1 % in FoS is checked against a dense brute-force grid in the
tests). Poses where parts would touch are not taken out: the box contains every reachable pose,
so the gate's FoS is never above the FoS at any pose inside it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from linkfinger.cad import kinematics
from linkfinger.fea.batch import solve_batch
from linkfinger.fea.errors import FrameError
from linkfinger.fea.stress import peak_von_mises_many
from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.frame import tip_force_vectors
from linkfinger.pipeline.finger.load_case import DEPTH_SAMPLES, PoseResult, analyse_pose, finger_model, materials
from linkfinger.pipeline.finger.loops import LOOPS, loop_forces_many
from linkfinger.pipeline.finger.sections import finger_sections
from linkfinger.pipeline.finger.stops import gaps as stop_gaps
from linkfinger.pipeline.modes.strength import printed_walls

CANDIDATES = 3  # local minima of the grid refined
REFINE_LEVELS = 10  # halvings of the pattern's span, from one grid spacing
PATTERN = np.linspace(-1.0, 1.0, 5)
SWEEP_STEPS = 1 + REFINE_LEVELS  # progress ticks of one sweep: the grid, then each refinement level
CHUNK = 2048  # poses solved and recovered at a time (memory stays ~ CHUNK x stations)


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
    kt: float = 1.0  # the stress concentration applied at the governing station (1: beam stress)
    corner: tuple | None = None  # its factors key (member, mm from its start), if it has a factor
    forces: dict = field(default_factory=dict)  # FORCES name -> N: the pin, string and loop forces

    def to_dict(self) -> dict:
        return {"CD": self.CD, "DG": self.DG, "pip_deg": self.pip_deg, "dip_deg": self.dip_deg,
                "max_von_mises_MPa": self.max_von_mises, "fos": self.fos, "member": self.member,
                "part": self.part, "kt": self.kt, "max_displacement_mm": self.max_displacement,
                "string_forces_N": self.string_forces, "slack_strings": self.slack_strings,
                "forces_N": self.forces}


# The forces the joints carry, per pose (N): the pin forces at A (the MCP's reaction), B and H (what
# the bone released at the pin passes on), the string tensions and the rubber-loop forces.
FORCES = ("A", "B", "H", "CD", "DG", "EF", "FI")


@dataclass
class SweepResult:
    grid: list[SweepPose]  # n x n over the stroke box, CD-major (grid[i * n + j]: CD_i, DG_j)
    shape: tuple[int, int]
    refined: list[SweepPose]  # every pose the refinement evaluated
    lowest: SweepPose  # the lowest FoS found (with the corner factors, if the sweep had any)
    worst: PoseResult | None  # that pose analysed in full (beam stresses); None: not asked for
    largest: dict = field(default_factory=dict)  # FORCES name -> the SweepPose where it is largest

    @property
    def poses(self) -> list[SweepPose]:
        return self.grid + self.refined

    def to_dict(self) -> dict:
        return {
            "worst_fos": self.lowest.fos,
            "worst_pose": {"CD": self.lowest.CD, "DG": self.lowest.DG,
                           "pip_deg": self.lowest.pip_deg, "dip_deg": self.lowest.dip_deg},
            "grid_shape": list(self.shape),
            "poses_evaluated": len(self.poses),
            "grid": [p.to_dict() for p in self.grid],
            "refined": [p.to_dict() for p in self.refined],
            "largest_forces": {k: {"force_N": p.forces[k], "CD": p.CD, "DG": p.DG, "pip_deg": p.pip_deg,
                                   "dip_deg": p.dip_deg} for k, p in self.largest.items()},
        }


class PoseEvaluator:
    """The load case at many poses of one frame topology: batched solve, stresses at every station."""

    def __init__(self, config, sections, factors=None):
        self.config, self.sections = config, sections
        linkage = config.design.linkage
        self.part_material, self.string_material = materials(config)
        string_material = self.string_material
        lo = (linkage.range_of("CD")[0], linkage.range_of("DG")[0])
        self.model = finger_model(config, sections, kinematics.pose(linkage, *lo), self.part_material,
                                  string_material)
        self.k_tip = list(self.model.frame.nodes).index("K")
        self.k_clamp = list(self.model.frame.nodes).index("A")
        self.elements = [n for n, st in self.model.element_stations.items() if st]
        self.station_sections = [st.section for n in self.elements for st in self.model.element_stations[n]]
        self.station_element = np.repeat(np.arange(len(self.elements)),
                                         [len(self.model.element_stations[n]) for n in self.elements])
        if not self.elements:
            raise AnalysisError("the finger frame has no stress station: every cut of its members lies in a hole")
        # loads at every pose besides the tip's, in global axes (the grasp's stop couples): the batch
        # solve takes these arrays, not the template frame's nodal loads
        self.nodal_loads = np.zeros((len(self.model.frame.nodes), 3))
        # the frame's springs are the loops: which of loop_forces_many's columns each takes
        springs = [name for name, member in self.model.frame.members.items() if member.kind == "spring"]
        self.loop_columns = [[f"{a}{b}" for a, b in LOOPS].index(name) for name in springs]
        self.factor = np.ones(len(self.station_sections))
        self.factor_key = [None] * len(self.station_sections)
        for key, kt in (factors or {}).items():
            k = self._station_index(*key)
            self.factor[k], self.factor_key[k] = kt, key

    def add_nodal_load(self, node: str, fx: float = 0.0, fy: float = 0.0, mz: float = 0.0) -> None:
        """A load at ``node`` at every pose (global axes), added to the tip's."""
        self.nodal_loads[list(self.model.frame.nodes).index(node)] += (fx, fy, mz)

    def _station_index(self, member: str, position: float) -> int:
        name, x = self.model.element_at(member, position)
        if name in self.elements:
            first = int(np.flatnonzero(self.station_element == self.elements.index(name))[0])
            for k, station in enumerate(self.model.element_stations[name]):
                if abs(station.x - x) < 1e-6:
                    return first + k
        raise AnalysisError(f"no stress station at {position:.4f} mm along {member}: a corner's station lies "
                            "in a hole (its Kt cannot be applied)")

    def __call__(self, cds: np.ndarray, dgs: np.ndarray) -> list[SweepPose]:
        out = []
        for start in range(0, len(cds), CHUNK):
            out += self._chunk(cds[start:start + CHUNK], dgs[start:start + CHUNK], start)
        return out

    def at_angles(self, th1: np.ndarray, th2: np.ndarray) -> list[SweepPose]:
        """The load case at joint angles (theta1, theta2) rad, which may lie beyond the stroke (a joint
        at its stop); CD and DG are then the lengths the strings would have there."""
        cds, dgs = kinematics.lengths_at_angles(self.config.design.linkage, th1, th2)
        return self._chunk(cds, dgs, 0, (np.asarray(th1, dtype=float), np.asarray(th2, dtype=float)))

    def solve(self, cds, dgs, th1, th2):
        """The BatchResult of the load case at the poses (CD, DG) (joint angles th1, th2)."""
        linkage, model = self.config.design.linkage, self.model
        forces = np.repeat(self.nodal_loads[None], len(cds), axis=0)
        forces[:, self.k_tip, :2] += tip_force_vectors(th1, th2, self.config.loads)
        gaps = {"contact_gaps": stop_gaps(model.stops, th1, th2)} if model.stops else {}
        points = kinematics.points_many(linkage, th1, th2)
        # each pose stretches the loops its own way
        preloads = loop_forces_many(linkage, self.config.loads, points)[:, self.loop_columns]
        try:
            return solve_batch(model.frame, model.node_xy(points), forces, spring_preloads=preloads, **gaps)
        except FrameError as exc:
            match = re.match(r"pose (\d+):", str(exc))
            where = ""
            if match:
                p = int(match.group(1))
                where = f" at CD = {cds[p]:g}, DG = {dgs[p]:g} mm"
            raise AnalysisError(f"the finger frame{where} cannot carry the load case: {exc}") from None

    def _chunk(self, cds, dgs, offset, angles=None) -> list[SweepPose]:
        linkage, model = self.config.design.linkage, self.model
        th1, th2 = angles or (kinematics.theta1(linkage, cds), kinematics.theta2(linkage, dgs))
        batch = self.solve(cds, dgs, th1, th2)
        strings = [n for n in batch.axial_names if model.element_part[n] == "string"]
        slack = batch.slack[:, [batch.axial_names.index(n) for n in strings]]
        loose = slack.all(axis=1)
        if model.stops:  # a stop in contact holds the finger when the strings cannot
            loose &= batch.slack[:, [batch.axial_names.index(c.name) for c in model.stops]].all(axis=1)
        if loose.any():
            p = int(np.flatnonzero(loose)[0])
            pose = kinematics.pose_at_angles(linkage, th1[p], th2[p])
            analyse_pose(self.config, self.sections, cds[p], dgs[p], pose)  # raises the both-strings-slack error
        N, V, M = [], [], []
        for name in self.elements:
            f = batch.member_forces(name, [st.x for st in model.element_stations[name]])
            N.append(f.N)
            V.append(f.V)
            M.append(f.M)
        f = self.factor  # von Mises is homogeneous in the forces: scaling them scales the stress
        peak, where = peak_von_mises_many(self.station_sections, np.hstack(N) * f, np.hstack(V) * f,
                                          np.hstack(M) * f, DEPTH_SAMPLES)
        element = self.station_element[where]
        moved = np.hypot(batch.displacements[..., 0], batch.displacements[..., 1]).max(axis=1)
        axial = {n: batch.axial(n) for n in strings}
        forces = {"A": np.hypot(batch.reactions[:, self.k_clamp, 0], batch.reactions[:, self.k_clamp, 1])}
        for pin, part in (("B", "proximal"), ("H", "intermediate")):  # the bone's last element ends at the pin
            end = batch.beam_end_local[:, batch.beam_names.index(model.bone_elements[part][-1]), 3:5]
            forces[pin] = np.hypot(end[:, 0], end[:, 1])
        for name in ("CD", "DG", "EF", "FI"):
            forces[name] = np.abs(batch.axial(name))
        yield_strength = self.part_material.yield_strength
        pip, dip = 180.0 - np.degrees(th1), 180.0 - np.degrees(th2)
        return [
            SweepPose(
                CD=float(cds[p]), DG=float(dgs[p]), pip_deg=float(pip[p]), dip_deg=float(dip[p]),
                max_von_mises=float(peak[p]),
                fos=float(yield_strength / peak[p]) if peak[p] > 0 else float("inf"),
                member=self.elements[element[p]], part=model.element_part[self.elements[element[p]]],
                max_displacement=float(moved[p]), string_forces={n: float(axial[n][p]) for n in strings},
                slack_strings=[n for n, s in zip(strings, slack[p]) if s], kt=float(f[where[p]]),
                corner=self.factor_key[where[p]], forces={k: float(v[p]) for k, v in forces.items()},
            )
            for p in range(len(cds))
        ]


def _local_minima(fos: np.ndarray, count: int) -> list[tuple[int, int]]:
    """(i, j) of the ``count`` lowest grid points that are no higher than any of their 8 neighbours."""
    n, m = fos.shape
    padded = np.pad(fos, 1, constant_values=np.inf)
    neighbours = np.stack([padded[1 + di:1 + di + n, 1 + dj:1 + dj + m]
                           for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)])
    minima = np.argwhere(fos <= neighbours.min(axis=0))
    minima = sorted(map(tuple, minima), key=lambda ij: fos[ij])
    return minima[:count] or [np.unravel_index(int(np.argmin(fos)), fos.shape)]


def sweep(config, sections, n: int | None = None, progress=None, factors=None, forces: bool = False,
          box=None, detail: bool = True, angles=None) -> SweepResult:
    """The load case over the (CD, DG) stroke box: an n x n grid (default ``fea.sweep_grid``),
    refined around its lowest minima; the worst pose analysed in full by :func:`analyse_pose`.

    ``factors`` {(member, mm from its start): Kt} multiplies the stress at those stations (the corner
    stress concentrations) at every pose; the poses' FoS then include them. With ``forces`` the
    largest of each joint force (FORCES) is refined the same way, from its largest grid pose.
    ``box`` ((CD low, high), (DG low, high)) narrows the poses (default: the stroke box); a box of one
    pose is solved once; so is the one pose at the joint ``angles`` (theta1, theta2) rad, which may lie
    beyond the stroke (the joints at their stops). ``detail`` False leaves ``worst`` None (no full
    analysis of the worst pose)."""
    n = n or config.fea.sweep_grid
    linkage = config.design.linkage
    (cd_lo, cd_hi), (dg_lo, dg_hi) = box or (linkage.range_of("CD"), linkage.range_of("DG"))
    evaluate = PoseEvaluator(config, sections, factors)
    if angles is not None or (cd_lo == cd_hi and dg_lo == dg_hi):
        if angles is not None:
            (only,) = evaluate.at_angles(np.array([angles[0]]), np.array([angles[1]]))
        else:
            (only,) = evaluate(np.array([cd_lo]), np.array([dg_lo]))
        if progress is not None:
            for _ in range(SWEEP_STEPS):
                progress()
        at = kinematics.pose_at_angles(linkage, *angles) if angles is not None else None
        worst = analyse_pose(config, sections, only.CD, only.DG, at) if detail else None
        return SweepResult([only], (1, 1), [], only, worst, dict.fromkeys(FORCES, only) if forces else {})
    cd_axis, dg_axis = np.linspace(cd_lo, cd_hi, n), np.linspace(dg_lo, dg_hi, n)
    cds, dgs = (a.ravel() for a in np.meshgrid(cd_axis, dg_axis, indexing="ij"))
    grid = evaluate(cds, dgs)
    if progress is not None:
        progress()
    fos = np.array([p.fos for p in grid]).reshape(n, n)
    # each track: what it minimises, and the poses it refines
    tracks = {"fos": (lambda p: p.fos, [grid[i * n + j] for i, j in _local_minima(fos, CANDIDATES)])}
    if forces:
        for name in FORCES:
            tracks[name] = ((lambda p, name=name: -p.forces[name]), [max(grid, key=lambda p: p.forces[name])])
    span = np.array([(cd_hi - cd_lo) / (n - 1), (dg_hi - dg_lo) / (n - 1)])
    refined, per = [], len(PATTERN) ** 2
    for _ in range(REFINE_LEVELS):
        points = [(min(max(pose.CD + a * span[0], cd_lo), cd_hi), min(max(pose.DG + b * span[1], dg_lo), dg_hi))
                  for _, best in tracks.values() for pose in best for a in PATTERN for b in PATTERN]
        level = evaluate(*(np.array(v) for v in zip(*points)))
        refined += level
        k = 0
        for objective, best in tracks.values():
            for i, pose in enumerate(best):
                best[i] = min([pose] + level[k * per:(k + 1) * per], key=objective)
                k += 1
        span = span / 2.0
        if progress is not None:
            progress()
    worst = min(tracks["fos"][1], key=lambda p: p.fos)
    largest = {name: best[0] for name, (_, best) in tracks.items() if name != "fos"}
    detailed = analyse_pose(config, sections, worst.CD, worst.DG) if detail else None
    return SweepResult(grid, (n, n), refined, worst, detailed, largest)


def model_sections(config, as_printed: bool | None = None):
    """The finger's sections and stress stations as the configuration meshes them: as printed
    (``material.as_printed``, unless ``as_printed`` says otherwise) or solid. The continuum models are
    solid, so what is compared with them (their Kt, their verification) takes the solid sections."""
    fea = config.fea
    printed = printed_walls(config) if (config.material.as_printed if as_printed is None else as_printed) else None
    return finger_sections(config.design, fea.elements_per_bone, fea.elements_per_arm, fea.stations_per_element,
                           printed)


def run_fea(config, pose=None, n_sweep=None, progress=None, box=None, angles=None):
    """(the pose result, the sweep result over ``box``, default the stroke box, or at the one pose of
    joint ``angles``); the pose defaults to the sweep's worst."""
    sections = model_sections(config)
    result_sweep = sweep(config, sections, n_sweep, progress, box=box, angles=angles)
    detail = analyse_pose(config, sections, *pose) if pose is not None else result_sweep.worst
    return detail, result_sweep


@lru_cache(maxsize=8)
def worst_pose(config) -> tuple[float, float]:
    """The pose (CD, DG) of the lowest safety factor over the stroke box (cached per configuration)."""
    _, result_sweep = run_fea(config)
    return result_sweep.worst.CD, result_sweep.worst.DG
