"""One frame topology solved at many geometries at once (pose sweeps).

A template :class:`~fea.model.Frame` gives the topology, sections, materials, releases, strings,
springs, supports and member point loads; every pose p has its own node coordinates ``xy[p]`` and
nodal loads.  The solve is :func:`fea.frame.core.solve_poses` (the same core as ``fea.solve``, which
is the case P = 1), so each pose equals ``solve(frame)`` of that pose to round-off: chains are
condensed per pose (straight or bent), small systems are solved as stacked dense matrices, large
ones as one block-diagonal sparse matrix factorised by one SuperLU call, and the tension-only
active set iterates on all poses together, each pose with its own set, re-solving only the poses
whose set changed.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from linkfinger.fea.batch_result import BatchResult, pose_inputs, stack_poses  # noqa: F401  (re-exported)
from linkfinger.fea.errors import FrameInputError, MechanismError
from linkfinger.fea.frame.core import Options, Solution, check_options, solve_poses
from linkfinger.fea.model import Frame

# poses solved at once: the work arrays grow like poses x elements x 36 extended-precision numbers
# (the 80-element finger: 47 MB per 1024 poses; 100,000 poses at once peaked at 5.6 GB)
POSE_CHUNK = 1024


def _pose_array(name, value, n, width):
    array = np.asarray(value, dtype=float)
    if array.ndim != 3 or array.shape[0] < 1 or array.shape[1:] != (n, width):
        raise FrameInputError(f"{name} has shape {array.shape}: expected (P >= 1, {n}, {width}) "
                              f"(poses, nodes in the frame's order, {'x, y' if width == 2 else 'fx, fy, mz'})")
    bad = np.argwhere(~np.isfinite(array))
    if bad.size:
        p, i, j = bad[0]
        raise FrameInputError(f"{name}[{p}, {i}, {j}] = {float(array[p, i, j])!r} must be finite")
    return array


def _per_member(name, value, cf, P, kind, at_least=None, unit=""):
    """``name`` as a (P, members of ``kind``) array of finite values (each >= ``at_least``), or None."""
    if value is None:
        return None
    members = [n for n, k in zip(cf.axial_names, cf.axial_kind) if k == kind]
    array = np.asarray(value, dtype=float)
    if array.shape != (P, len(members)):
        raise FrameInputError(f"{name} has shape {array.shape}: expected ({P}, {len(members)}) "
                              f"(poses, {kind} members in the frame's order)")
    bad = np.argwhere(~np.isfinite(array) | ((array < at_least) if at_least is not None else False))
    if bad.size:
        p, k = bad[0]
        rule = "finite" if at_least is None else f"finite and >= {at_least:g}"
        raise FrameInputError(f"{name}[{p}, {k}] = {float(array[p, k])!r} ({kind} '{members[k]}') must be "
                              f"{rule} {unit}")
    return array


def _check_lengths(xy, nodes, names):
    d = xy[:, nodes[:, 1]] - xy[:, nodes[:, 0]]
    length = np.hypot(d[..., 0], d[..., 1])
    limit = 1e-12 * np.maximum(1.0, np.abs(xy[:, nodes[:, 0]]).max(axis=-1))
    short = np.argwhere(length <= limit)
    if short.size:
        p, e = short[0]
        raise FrameInputError(f"xy: element '{names[e]}' has zero length at pose {p} (its nodes coincide)")


def solve_batch(frame: Frame, xy, nodal_forces=None, *, condense_chains: bool = True, refinement_steps: int = 2,
                max_string_iterations: int | None = None, equilibrium_tol: float = 1e-9,
                contact_gaps=None, spring_preloads=None) -> BatchResult:
    """Linear static solution of ``frame``'s topology at P poses.

    xy: (P, n_nodes, 2) node coordinates in the order of ``frame.nodes``; nodal_forces:
    (P, n_nodes, 3) fx, fy, mz per node (None: the template's nodal loads at every pose).  The
    template's member point loads act at every pose (global-axis loads keep their direction,
    local-axis loads turn with their beam).  contact_gaps: (P, contacts) the gap (mm, >= 0) of each
    contact member (in the frame's order) at each pose, in place of its own (a stop whose opening
    depends on the pose).  spring_preloads: (P, springs) the preload (N) of each spring member (in
    the frame's order) at each pose, in place of its own (a spring the pose stretches).  Options as
    in :func:`fea.solver.solve`; errors name the first failing pose.
    """
    if not isinstance(frame, Frame):
        raise FrameInputError(f"frame = {type(frame).__name__} must be a fea.Frame (the template topology)")
    check_options(refinement_steps, max_string_iterations, equilibrium_tol)
    cf = frame.compile()
    n = len(cf.node_names)
    if n == 0:
        raise MechanismError("frame has no nodes")
    xy = _pose_array("xy", xy, n, 2)
    P = xy.shape[0]
    forces = np.broadcast_to(cf.nodal_force, (P, n, 3)) if nodal_forces is None else _pose_array(
        "nodal_forces", nodal_forces, n, 3)
    if forces.shape[0] != P:
        raise FrameInputError(f"nodal_forces has {forces.shape[0]} poses but xy has {P}: they must match")
    _check_lengths(xy, np.concatenate([cf.beam_nodes, cf.axial_nodes]), cf.beam_names + cf.axial_names)
    options = Options(condense_chains, refinement_steps, max_string_iterations, equilibrium_tol, False)
    gaps = _per_member("contact_gaps", contact_gaps, cf, P, "contact", at_least=0.0, unit="mm")
    preloads = _per_member("spring_preloads", spring_preloads, cf, P, "spring", unit="(N)")
    s = _joined([solve_poses(cf, xy[start:start + POSE_CHUNK], forces[start:start + POSE_CHUNK], options,
                             where=lambda p, start=start: f"pose {start + p}: ",
                             contact_gaps=None if gaps is None else gaps[start:start + POSE_CHUNK],
                             spring_preloads=None if preloads is None else preloads[start:start + POSE_CHUNK])
                 for start in range(0, P, POSE_CHUNK)])
    return BatchResult(
        node_names=cf.node_names, supported=cf.fixed.any(axis=1), beam_names=cf.beam_names,
        axial_names=cf.axial_names, axial_kind=cf.axial_kind, xy=xy, nodal_forces=np.array(forces),
        displacements=s.displacements, reactions=s.reactions, beam_end_local=s.beam_end_local,
        beam_length=s.beam_length, axial_force=s.axial_force, axial_elongation=s.axial_elongation,
        axial_length=s.axial_length, slack=s.slack, equilibrium_sums=s.equilibrium_sums,
        equilibrium_residual=s.equilibrium_residual, iterations=s.iterations, reactivated=s.reactivated,
        inactive_rotations=s.inactive_rotations, condensed_chains=s.condensed_chains,
        load_beam=cf.load_beam, load_at=cf.load_at, load_local=s.load_local,
    )


def _joined(parts: list[Solution]) -> Solution:
    """The chunks' solutions as one: pose arrays concatenated. Which chains are condensed depends
    on which nodes a chunk's poses load, so the count is the fewest any chunk condensed and the
    rotations no element holds are those of any chunk (each chunk's results are exact either way)."""
    if len(parts) == 1:
        return parts[0]
    joined = {}
    for field in fields(Solution):
        values = [getattr(s, field.name) for s in parts]
        joined[field.name] = np.concatenate(values) if isinstance(values[0], np.ndarray) else values[0]
    joined["condensed_chains"] = min(s.condensed_chains for s in parts)
    joined["inactive_rotations"] = list(dict.fromkeys(n for s in parts for n in s.inactive_rotations))
    return Solution(**joined)
