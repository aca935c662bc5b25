"""What a batched solve returns: every pose's displacements, reactions and member forces."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from linkfinger.fea import elements as el
from linkfinger.fea.errors import FrameInputError
from linkfinger.fea.results import Conditioning, Equilibrium, FrameResult, MemberForces


@dataclass(repr=False)
class BatchResult:
    """Results of P poses; arrays lead with the pose axis and follow :class:`FrameResult`'s
    conventions (global displacements/reactions, local beam end forces, tension positive)."""

    node_names: list[str]
    supported: np.ndarray           # (n,) bool
    beam_names: list[str]
    axial_names: list[str]
    axial_kind: list[str]
    xy: np.ndarray                  # (P, n, 2) the geometry solved
    nodal_forces: np.ndarray        # (P, n, 3) the loads applied
    displacements: np.ndarray       # (P, n, 3) ux, uy, rz
    reactions: np.ndarray           # (P, n, 3) fx, fy, mz (zero where free)
    beam_end_local: np.ndarray      # (P, nb, 6) [F1x, F1y, M1, F2x, F2y, M2], local axes
    beam_length: np.ndarray         # (P, nb)
    axial_force: np.ndarray         # (P, na) tension positive, 0 for slack strings
    axial_elongation: np.ndarray    # (P, na)
    axial_length: np.ndarray        # (P, na)
    slack: np.ndarray               # (P, na) bool
    equilibrium_sums: np.ndarray    # (P, 3) sum fx, fy and mz about the origin
    equilibrium_residual: np.ndarray  # (P,) relative, as FrameResult.equilibrium.relative
    iterations: np.ndarray          # (P,) active-set solves per pose
    reactivated: np.ndarray         # (P, na) bool: went slack, then taut again
    inactive_rotations: list[str]
    condensed_chains: int
    load_beam: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))   # (nl,) member point loads
    load_at: np.ndarray = field(default_factory=lambda: np.zeros(0))                 # (nl,) mm from the start
    load_local: np.ndarray = None    # (P, nl, 3) px, py, mz in the beam's axes at each pose

    def __repr__(self):
        return (f"BatchResult({self.poses} poses, {len(self.node_names)} nodes, {len(self.beam_names)} beams, "
                f"{len(self.axial_names)} axial members, {int(self.slack.any(axis=1).sum())} poses with slack strings, "
                f"max equilibrium residual {self.equilibrium_residual.max(initial=0):.2g})")

    @property
    def poses(self) -> int:
        return self.displacements.shape[0]

    @cached_property
    def end_forces(self) -> np.ndarray:
        """(P, nb, 6) internal [N0, V0, M0, NL, VL, ML] of every beam (see fea.elements)."""
        return el.end_internal_forces(self.beam_end_local.reshape(-1, 6)).reshape(self.beam_end_local.shape)

    def axial(self, name: str) -> np.ndarray:
        """(P,) force of the string, spring or truss ``name``, tension positive."""
        if name not in self.axial_names:
            raise FrameInputError(f"unknown axial member '{name}' (have: {', '.join(self.axial_names)})")
        return self.axial_force[:, self.axial_names.index(name)]

    def member_forces(self, element, stations) -> MemberForces:
        """N, V, M (P, k) at ``stations`` of one element: a beam index, or a beam/axial name.

        stations: (k,) mm from the start node, the same at every pose, or (P, k); each within
        [0, length] of its pose.
        """
        if isinstance(element, str) and element in self.axial_names:
            i, length = self.axial_names.index(element), self.axial_length[:, self.axial_names.index(element)]
            x = self._stations(element, stations, length)
            n = np.broadcast_to(self.axial_force[:, i, None], x.shape).copy()
            return MemberForces(x, n, np.zeros_like(x), np.zeros_like(x))
        if isinstance(element, str):
            if element not in self.beam_names:
                raise FrameInputError(f"unknown element '{element}'")
            i = self.beam_names.index(element)
        elif isinstance(element, (int, np.integer)) and 0 <= element < len(self.beam_names):
            i = int(element)
        else:
            raise FrameInputError(f"element = {element!r} must be a beam index in [0, {len(self.beam_names) - 1}] "
                                  "or an element name")
        x = self._stations(self.beam_names[i], stations, self.beam_length[:, i])
        end = self.beam_end_local[:, i].T[:, :, None]       # (6, P, 1): each end force broadcasts over stations
        n, v, m = el.internal_forces_along(end, x, np.zeros(0), np.zeros((0, 3)))
        for q in np.flatnonzero(self.load_beam == i):        # member point loads: jumps past each load
            passed = (self.load_at[q] <= x).astype(float)
            px, py, mz = (self.load_local[:, q, k, None] for k in range(3))
            n -= passed * px
            v += passed * py
            m += passed * ((x - self.load_at[q]) * py - mz)
        return MemberForces(x, n, v, m)

    def _stations(self, element, stations, length):
        x = np.atleast_1d(np.asarray(stations, dtype=float))
        if x.ndim > 2 or (x.ndim == 2 and x.shape[0] != self.poses):
            raise FrameInputError(f"stations have shape {x.shape}: expected (k,) or ({self.poses}, k)")
        x = np.broadcast_to(x, (self.poses, x.shape[-1]))
        bad = np.argwhere((x < -1e-9 * length[:, None]) | (x > length[:, None] * (1 + 1e-9)) | ~np.isfinite(x))
        if bad.size:
            p, j = bad[0]
            raise FrameInputError(f"station {x[p, j]:g} on '{element}' at pose {p} must be in [0, {length[p]:g}] mm")
        return np.array(x)

    def pose(self, p: int) -> FrameResult:
        """Pose ``p`` as a FrameResult (conditioning not estimated: NaN)."""
        if not isinstance(p, (int, np.integer)) or not -self.poses <= p < self.poses:
            raise FrameInputError(f"pose = {p!r} must be an integer in [0, {self.poses - 1}]")
        fx, fy, mz = map(float, self.equilibrium_sums[p])
        beam_loads = {int(i): (self.load_at[self.load_beam == i], self.load_local[p][self.load_beam == i])
                      for i in np.unique(self.load_beam)}
        return FrameResult(
            node_names=self.node_names, displacement_array=self.displacements[p], reaction_array=self.reactions[p],
            supported=self.supported, beam_names=self.beam_names, beam_end_local=self.beam_end_local[p],
            beam_length=self.beam_length[p], beam_loads=beam_loads, axial_names=self.axial_names,
            axial_kind=self.axial_kind, axial_force=self.axial_force[p], axial_elongation=self.axial_elongation[p],
            axial_length=self.axial_length[p], slack=self.slack[p],
            equilibrium=Equilibrium(fx, fy, mz, float(self.equilibrium_residual[p])),
            conditioning=Conditioning(np.nan, np.nan, []), iterations=int(self.iterations[p]),
            inactive_rotations=self.inactive_rotations, condensed_chains=self.condensed_chains,
            reactivated_strings=[n for n, r in zip(self.axial_names, self.reactivated[p]) if r])


def stack_poses(frames) -> tuple[np.ndarray, np.ndarray]:
    """(xy (P, n, 2), nodal_forces (P, n, 3)) of frames that share one topology (same node and
    element names in the same order, same member point loads, same pretensions and preloads), ready
    for ``solve_batch(frames[0], *stack_poses(frames))``; frames whose springs' preloads differ (a
    spring the pose stretches) need ``solve_batch(frames[0], **pose_inputs(frames))``."""
    inputs = pose_inputs(frames)
    preloads = inputs["spring_preloads"]
    differ = np.flatnonzero((preloads != preloads[:1]).any(axis=0)) if preloads.size else []
    if len(differ):
        springs = [name for name, m in frames[0].members.items() if m.kind == "spring"]
        p = int(np.flatnonzero(preloads[:, differ[0]] != preloads[0, differ[0]])[0])
        raise FrameInputError(f"frames[{p}] has another preload of spring '{springs[differ[0]]}' than frames[0]: "
                              "solve_batch(frames[0], **pose_inputs(frames)) gives each pose its own")
    return inputs["xy"], inputs["nodal_forces"]


def pose_inputs(frames) -> dict:
    """``solve_batch``'s xy, nodal_forces and spring_preloads (P, springs) of frames that share one
    topology (as :func:`stack_poses`) but whose springs' preloads may differ per pose:
    ``solve_batch(frames[0], **pose_inputs(frames))``."""
    frames = list(frames)
    if not frames:
        raise FrameInputError("frames is empty: need at least one Frame")
    nodes, members, member_loads = list(frames[0].nodes), list(frames[0].members), frames[0].member_loads
    springs = [name for name, m in frames[0].members.items() if m.kind == "spring"]
    index = {name: i for i, name in enumerate(nodes)}
    xy = np.empty((len(frames), len(nodes), 2))
    forces = np.zeros((len(frames), len(nodes), 3))
    preloads = np.empty((len(frames), len(springs)))
    for p, frame in enumerate(frames):
        if list(frame.nodes) != nodes or list(frame.members) != members:
            raise FrameInputError(f"frames[{p}] has other nodes or elements than frames[0]: one topology is needed")
        if frame.member_loads != member_loads:
            raise FrameInputError(f"frames[{p}] has other member point loads than frames[0]: solve_batch applies "
                                  "the template's member loads at every pose")
        other = [name for name, m in frame.members.items()
                 if m.kind != "spring" and m.initial_force != frames[0].members[name].initial_force]
        if other:
            raise FrameInputError(f"frames[{p}] has another pretension of '{other[0]}' than frames[0]: solve_batch "
                                  "applies the template's at every pose (only a spring's preload may differ)")
        xy[p] = [(node.x, node.y) for node in frame.nodes.values()]
        for load in frame.nodal_loads:
            forces[p, index[load.node]] += (load.fx, load.fy, load.mz)
        preloads[p] = [frame.members[name].initial_force for name in springs]
    return {"xy": xy, "nodal_forces": forces, "spring_preloads": preloads}


def batch_of(results, xy, nodal_forces) -> BatchResult:
    """P FrameResults of one topology (same node, beam and axial names, no member point loads) as one
    BatchResult, e.g. nonlinear solves (``fea.nonlinear``) of the poses of a sweep; ``xy`` and
    ``nodal_forces`` (P, n, 2) and (P, n, 3) are the geometries and loads they were solved for."""
    results = list(results)
    if not results:
        raise FrameInputError("results is empty: need at least one FrameResult")
    first = results[0]
    for p, r in enumerate(results):
        if r.node_names != first.node_names or r.beam_names != first.beam_names or r.axial_names != first.axial_names:
            raise FrameInputError(f"results[{p}] has other nodes or elements than results[0]: one topology is needed")
        if r.beam_loads:
            raise FrameInputError(f"results[{p}] has member point loads: batch_of takes nodal loads only")

    def stack(attribute):
        return np.stack([np.asarray(getattr(r, attribute), dtype=float) for r in results])

    return BatchResult(
        node_names=first.node_names, supported=first.supported, beam_names=first.beam_names,
        axial_names=first.axial_names, axial_kind=first.axial_kind, xy=np.asarray(xy, dtype=float),
        nodal_forces=np.asarray(nodal_forces, dtype=float), displacements=stack("displacement_array"),
        reactions=stack("reaction_array"), beam_end_local=stack("beam_end_local"), beam_length=stack("beam_length"),
        axial_force=stack("axial_force"), axial_elongation=stack("axial_elongation"),
        axial_length=stack("axial_length"), slack=np.stack([np.asarray(r.slack, dtype=bool) for r in results]),
        equilibrium_sums=np.array([[r.equilibrium.fx, r.equilibrium.fy, r.equilibrium.mz] for r in results]),
        equilibrium_residual=np.array([r.equilibrium.relative for r in results]),
        iterations=np.array([r.iterations for r in results]),
        reactivated=np.stack([np.isin(first.axial_names, r.reactivated_strings) for r in results]),
        inactive_rotations=first.inactive_rotations, condensed_chains=first.condensed_chains,
        load_local=np.zeros((len(results), 0, 3)))
