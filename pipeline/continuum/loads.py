"""The loads on each phalanx, taken from the frame solution, in the phalanx's own frame.

A phalanx is the set of frame elements of one part (bone, arms, tip offset). What the rest of
the finger does to it acts only at its named points (pins A/B/H, string channels C/D/G, loop
holes E/F/I, the tip K): the load at a point is the sum, over the part's elements meeting
there, of the force and moment the node exerts on the element (beam end forces rotated to
global axes). Interior nodes carry no load, so the part's loads balance to the frame solve's
residual (~1e-12 relative), which `PartLoads.imbalance` reports. At A the frame is clamped
(the MCP drive), so A also carries the clamp moment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from linkfinger.cad import kinematics
from linkfinger.cad.solids_profiles import PART_FRAME, PART_NAMES
from linkfinger.fea.continuum import IsotropicMaterial
from linkfinger.fea.solver import solve
from linkfinger.pipeline import cache
from linkfinger.pipeline.finger.load_case import analyse_pose, materials
from linkfinger.pipeline.finger.sections import part_points
from linkfinger.pipeline.finger.sweep import model_sections

# The part loads balance to ~1e-12 of the largest, but a point inside a part (J, where the distal
# bone meets the tip member) collects the frame solve's round-off, which grows with the link
# lengths' spread: linkage.BH = 1000 mm leaves 1.2e-7 N at J, 2e-9 of the distal's largest load.
# And a load case that leaves the finger unloaded at a pose (no tip load, no rubber loops: the
# strings go slack) leaves nothing but round-off (~1e-11 N) on every part. So a force counts as
# round-off below ROUND_OFF of the finger's force scale (PartLoads.reference).
ROUND_OFF = 1e-6


@dataclass(frozen=True)
class PointLoad:
    """Force (N) and moment (N mm) on a part at one of its named points, in the part frame (mm)."""

    name: str
    point: tuple[float, float]
    force: tuple[float, float]
    moment: float

    @property
    def magnitude(self) -> float:
        return math.hypot(*self.force)

    @property
    def direction_deg(self) -> float:
        return math.degrees(math.atan2(self.force[1], self.force[0]))


@dataclass(frozen=True)
class PartLoads:
    part: str
    loads: tuple[PointLoad, ...]
    reference: float | None = None  # N: the finger's force scale (None: this part's largest force)

    def __getitem__(self, name: str) -> PointLoad:
        for load in self.loads:
            if load.name == name:
                return load
        raise KeyError(f"point {name!r} is not loaded on the {self.part}; loaded: {[p.name for p in self.loads]}")

    @property
    def resultant(self) -> tuple[float, float, float]:
        """(sum fx, sum fy, sum of moments about the part origin)."""
        fx = sum(p.force[0] for p in self.loads)
        fy = sum(p.force[1] for p in self.loads)
        mz = sum(p.moment + p.point[0] * p.force[1] - p.point[1] * p.force[0] for p in self.loads)
        return fx, fy, mz

    @property
    def scale(self) -> tuple[float, float]:
        """(largest force N, largest moment about the origin N mm) for relative measures."""
        f = max((p.magnitude for p in self.loads), default=0.0)
        m = max((abs(p.moment) + math.hypot(*p.point) * p.magnitude for p in self.loads), default=0.0)
        return f, m

    @property
    def reference_force(self) -> float:
        """N: what "small" is measured against (the finger's force scale, else this part's largest)."""
        return self.scale[0] if self.reference is None else self.reference

    def negligible(self, value: float, length: float = 1.0) -> bool:
        """Whether a force (N), or a moment (N mm) over ``length`` (mm), is frame round-off: at most
        ROUND_OFF of the reference force (times length). The models leave such loads out."""
        return abs(value) <= ROUND_OFF * self.reference_force * length

    @property
    def unloaded(self) -> bool:
        """Whether every force and moment on the part is round-off (the moment over the part's reach)."""
        reach = max((math.hypot(*p.point) for p in self.loads), default=0.0) or 1.0
        return all(self.negligible(p.magnitude) and self.negligible(p.moment, reach) for p in self.loads)

    @property
    def imbalance(self) -> float:
        """max(|sum F| / largest force, |sum M| / largest moment): 0 for a balanced part."""
        fx, fy, mz = self.resultant
        f, m = self.scale
        return max(math.hypot(fx, fy) / max(f, 1e-300), abs(mz) / max(m, 1e-300))

    def to_dict(self) -> dict:
        fx, fy, mz = self.resultant
        return {
            "part": self.part,
            "loads": [{"point": p.name, "at_mm": list(p.point), "force_N": list(p.force),
                       "magnitude_N": p.magnitude, "direction_deg": p.direction_deg, "moment_Nmm": p.moment}
                      for p in self.loads],
            "resultant": {"fx_N": fx, "fy_N": fy, "mz_Nmm": mz}, "imbalance": self.imbalance,
        }


def part_transforms(linkage, pose) -> dict[str, np.ndarray]:
    """part -> 3x3 homogeneous 2D transform from the part frame to the global (finger) frame."""
    frames = kinematics.frames(linkage, pose.theta1, pose.theta2)
    out = {}
    for part in PART_NAMES:
        T = np.asarray(frames[PART_FRAME[part]], dtype=float)
        out[part] = np.array([[T[0, 0], T[0, 1], T[0, 3]], [T[1, 0], T[1, 1], T[1, 3]], [0.0, 0.0, 1.0]])
    return out


def _global_end_forces(frame, result) -> dict[str, tuple[str, str, np.ndarray]]:
    """beam -> (start, end, (2, 3) global [fx, fy, mz] the start/end node exerts on the beam)."""
    out = {}
    for name, f in zip(result.beam_names, result.beam_end_local):
        member = frame.members[name]
        a, b = frame.nodes[member.start], frame.nodes[member.end]
        dx, dy = b.x - a.x, b.y - a.y
        c, s = np.array([dx, dy]) / math.hypot(dx, dy)
        R = np.array([[c, -s], [s, c]])
        start = np.r_[R @ f[0:2], f[2]]
        end = np.r_[R @ f[3:5], f[5]]
        out[name] = (member.start, member.end, np.vstack([start, end]))
    return out


def part_loads(model, linkage, result=None, load_case=None) -> dict[str, PartLoads]:
    """Loads on every phalanx of a FingerFrame ``model`` (re-solved if ``result`` is None).

    Points are the part-frame points of ``linkage`` (the frame's pose must be of that linkage). Each
    part's ``reference`` is the finger's force scale: the largest force on any part, or of the
    ``load_case`` (tip, string and rubber-loop forces) if that is larger.
    """
    result = result if result is not None else solve(model.frame)
    ends = _global_end_forces(model.frame, result)
    transforms = part_transforms(linkage, model.pose)
    out = {}
    for part, points in part_points(linkage).items():
        R = transforms[part][:2, :2]
        loads = []
        for point, local in points.items():
            total = np.zeros(3)
            for element, (start, end, forces) in ends.items():
                if model.element_part.get(element) != part:
                    continue
                if start == point:
                    total += forces[0]
                if end == point:
                    total += forces[1]
            force = R.T @ total[:2]
            loads.append(PointLoad(point, (float(local[0]), float(local[1])), (float(force[0]), float(force[1])),
                                   float(total[2])))
        out[part] = PartLoads(part, tuple(loads))
    reference = max(pl.scale[0] for pl in out.values())
    if load_case is not None:
        reference = max(reference, load_case.tip_N, load_case.string_N, load_case.rubber_N)
    return {part: PartLoads(part, pl.loads, reference) for part, pl in out.items()}


def part_material(config) -> IsotropicMaterial:
    """The phalanx material as the continuum models take it."""
    m, _ = materials(config)
    return IsotropicMaterial(m.E, m.nu)


def frame_state(config, pose):
    """(PoseResult, FrameResult, part -> PartLoads) at pose (CD, DG), on solid sections: what the
    solid continuum models are compared with (their Kt are ratios to this frame's stress)."""
    return _frame_state(config, (float(pose[0]), float(pose[1])))


# on disk: the report's main process needs it first (the gate's plane models at the pose), and its
# worker then reads it instead of analysing the pose again (~0.5-1 s)
@cache.persistent("frame-state", maxsize=8)
def _frame_state(config, pose: tuple[float, float]):
    sections = model_sections(config, as_printed=False)
    result = analyse_pose(config, sections, *pose)
    frame_result = solve(result.model.frame)
    return result, frame_result, part_loads(result.model, config.design.linkage, frame_result, config.loads)
