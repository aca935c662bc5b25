"""ONE linear static solve of P poses of one frame topology (a single solve is P = 1).

The steps, each a function or class of this package:

1. validate            options, geometry of every pose, member-load positions  (``validate``)
2. element matrices    beams in deformation form with member point loads and releases, axial
                       members                                                 (members.py)
3. chain condensation  runs of beams become one exact element each             (chains.py)
4. DOF numbering       free DOFs, rotations no element holds, loaded pins      (linalg.System)
5. assembly            dense stacked or sparse block-diagonal                  (linalg.System)
6. factorisation       Jacobi-scaled LU as preconditioner; mechanism check on the kinematics
                       (mechanism.py); refinement / CG on the exact element equations
7. active set          tension-only strings and compression-only contacts, per pose, re-solving
                       only the poses that changed
8. recovery            reactions, element end forces, chain interiors          (``recover``)
9. equilibrium         resultant of reactions and loads per pose               (``equilibrium``)

Why the answer is exact however a member is meshed: see fea.frame.chains (condensation in
flexibility form) and fea.frame.linalg (iteration on the element equations).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linkfinger.fea.errors import EquilibriumError, FrameInputError, MechanismError, StringIterationError
from linkfinger.fea.frame.chains import ChainTopology
from linkfinger.fea.frame.linalg import System
from linkfinger.fea.frame.mechanism import DIRECTION_WORDS, Kinematics
from linkfinger.fea.frame.members import AxialElements, FlexuralElements
from linkfinger.fea.model import DOF_NAMES
from linkfinger.fea.results import Conditioning


def _any(x):
    """x.any() through the ufunc, without numpy's Python wrapper."""
    return bool(np.logical_or.reduce(x, axis=None))


@dataclass
class Options:
    condense_chains: bool = True
    refinement_steps: int = 2
    max_string_iterations: int | None = None
    equilibrium_tol: float = 1e-9
    estimate_condition: bool = False


def check_options(refinement_steps, max_string_iterations, equilibrium_tol) -> None:
    """The options every frame solve takes, each refused with a one-line message when out of range."""
    if not isinstance(refinement_steps, int) or not 0 <= refinement_steps <= 10:
        raise FrameInputError(f"refinement_steps = {refinement_steps!r} must be an integer in [0, 10]")
    if max_string_iterations is not None and (not isinstance(max_string_iterations, int) or max_string_iterations < 1):
        raise FrameInputError(f"max_string_iterations = {max_string_iterations!r} must be an integer >= 1")
    if not (isinstance(equilibrium_tol, (int, float)) and equilibrium_tol > 0):
        raise FrameInputError(f"equilibrium_tol = {equilibrium_tol!r} must be a number > 0")


@dataclass
class Solution:
    """Every pose's results; arrays lead with the pose axis (conventions of fea.results)."""

    displacements: np.ndarray       # (P, n, 3)
    reactions: np.ndarray           # (P, n, 3)
    beam_end_local: np.ndarray      # (P, nb, 6)
    beam_length: np.ndarray         # (P, nb)
    axial_force: np.ndarray         # (P, na)
    axial_elongation: np.ndarray
    axial_length: np.ndarray
    slack: np.ndarray               # (P, na) bool
    equilibrium_sums: np.ndarray    # (P, 3) fx, fy, mz about the origin
    equilibrium_residual: np.ndarray  # (P,)
    iterations: np.ndarray          # (P,)
    reactivated: np.ndarray         # (P, na)
    inactive_rotations: list
    condensed_chains: int
    conditioning: Conditioning | None
    load_local: np.ndarray          # (P, nl, 3) member loads in their beam's axes


def validate(cf, xy, where):
    """Geometry of every element at every pose ((length, cos, sin) of the beams and of the axial
    members), refusing zero-length elements and member loads off their beam."""
    nb = len(cf.beam_names)
    if nb + len(cf.axial_names) == 0:
        raise FrameInputError("frame has no elements: add at least one [[element]] (beam, truss, string, spring "
                              "or contact)")
    nodes = np.concatenate([cf.beam_nodes, cf.axial_nodes]) if len(cf.axial_names) else cf.beam_nodes
    d = xy[:, nodes[:, 1]] - xy[:, nodes[:, 0]]
    length = np.hypot(d[..., 0], d[..., 1])
    if not np.logical_and.reduce(length > 1e-12 * max(1.0, float(np.maximum.reduce(np.abs(d), axis=None))), axis=None):
        limit = 1e-12 * np.maximum(1.0, np.abs(xy[:, nodes[:, 0]]).max(axis=-1))
        short = np.argwhere(length <= limit)
        if short.size:
            p, e = short[0]
            names = cf.beam_names + cf.axial_names
            raise FrameInputError(f"{where(p)}element '{names[e]}' has zero length (its nodes coincide)")
    if cf.load_beam.size:
        beam_length = length[:, cf.load_beam]
        off = np.argwhere(cf.load_at[None] > beam_length * (1 + 1e-12))
        if off.size:
            p, q = off[0]
            raise FrameInputError(f"{where(p)}at = {cf.load_at[q]:g} of load on '{cf.beam_names[cf.load_beam[q]]}' "
                                  f"must be in [0, {beam_length[p, q]:g}] mm")
    unit = d / length[..., None]
    beams, axial = unit[:, :nb], unit[:, nb:]
    return (length[:, :nb], beams[..., 0], beams[..., 1]), (length[:, nb:], axial)


def _zero_stiffness_message(cf, dof, slack):
    note = f"; slack strings: {', '.join(slack)}" if slack else ""
    return (f"mechanism: node '{cf.node_names[dof // 3]}' is free to move in "
            f"{DIRECTION_WORDS[DOF_NAMES[dof % 3]]} (no element or support restrains it{note})")


def solve_poses(cf, xy, nodal, options: Options, where=lambda p: "", contact_gaps=None,
                spring_preloads=None) -> Solution:
    """Solve the template ``cf`` (a CompiledFrame) at P poses: xy (P, n, 2), nodal (P, n, 3);
    contact_gaps (P, contacts): each contact's gap per pose (None: its own); spring_preloads
    (P, springs): each spring's preload per pose (None: its own).

    ``where(p)`` prefixes error messages about pose p ("" for a single solve)."""
    check_options(options.refinement_steps, options.max_string_iterations, options.equilibrium_tol)
    n, nb, na = len(cf.node_names), len(cf.beam_names), len(cf.axial_names)
    if n == 0:
        raise MechanismError("frame has no nodes")
    P = xy.shape[0]
    beam_geometry, axial_geometry = validate(cf, xy, where)                       # 1
    loaded_node = (nodal[0] != 0).any(axis=1) if P == 1 else (nodal != 0).any(axis=(0, 2))
    loaded_beam = np.bincount(cf.load_beam, minlength=nb) > 0
    topo = ChainTopology(n, cf.beam_nodes, cf.axial_nodes, cf.fixed, loaded_node, loaded_beam, cf.beam_release,
                         options.condense_chains)                                 # 3
    flex = FlexuralElements(cf, xy, topo, beam_geometry)                          # 2 (+3)
    axial = AxialElements(cf, axial_geometry, contact_gaps, spring_preloads)
    system = System((~topo.interior).nonzero()[0], cf.fixed, flex, axial, P)    # 4
    f_eq = flex.equivalent_loads() if flex.has_loads else None
    nodal_c = system.compress(nodal)

    def dof_name(i):            # a system DOF as a frame DOF index
        return 3 * int(system.nodes[i // 3]) + i % 3

    pins = system.unrestrained & ~system.fixed
    if _any(pins):
        loaded_pin = np.argwhere(pins[None] & (system.loads(nodal_c, f_eq, np.arange(P),
                                                            np.zeros((P, na), dtype=bool)) != 0))
        if loaded_pin.size:
            p, dof = loaded_pin[0]
            raise MechanismError(f"{where(p)}{_zero_stiffness_message(cf, dof_name(dof), [])}")
    kinematics = None
    constrains = axial.k > 0

    active = np.ones((P, na), dtype=bool)
    if na and _any(axial.is_contact):  # a contact starts as its gap says: open when the gap is > 0
        active[:, axial.is_contact] = (np.broadcast_to(axial.n0, (P, na))[:, axial.is_contact] <= 0.0)
    reactivated = np.zeros((P, na), dtype=bool)
    u = np.zeros((P, system.size), dtype=np.longdouble)
    trial = np.zeros((P, na))
    iterations = np.zeros(P, dtype=int)
    is_string, is_contact = axial.is_string, axial.is_contact
    has_contacts = _any(is_contact)
    limit = options.max_string_iterations if options.max_string_iterations is not None else 2 * int(
        is_string.sum() + is_contact.sum()) + 10
    tolerance = 1e-10 * np.maximum(np.maximum(1.0, np.abs(nodal_c).max(axis=1, initial=0)),
                                   np.abs(axial.preloads).max(initial=0))
    history = []
    conditioning = None
    todo = np.arange(P)
    elongation = np.zeros((P, na))
    while todo.size:                                                              # 7
        sel = slice(None) if todo.size == P else todo       # a view when every pose is solved
        iterations[sel] += 1
        on = active[sel]

        def slack_names(j, todo=todo):
            return [cf.axial_names[i] for i in (~active[todo[j]]).nonzero()[0]]

        def where_sub(j, todo=todo):
            return where(todo[j])

        data, diagonal = system.assemble(todo, on)                                # 5
        zero = diagonal <= 0
        if _any(zero):
            j, i = np.argwhere(zero)[0]
            raise MechanismError(f"{where_sub(j)}"
                                 f"{_zero_stiffness_message(cf, dof_name(system.free_index[i]), slack_names(j))}")
        M = system.factor(data, diagonal) if system.m else None                   # 6
        # a mechanism makes K singular; a pose whose factorised K is certifiably well conditioned
        # cannot be one, the others are judged on their kinematics (independent of conditioning)
        doubt = M.uncertain() if M is not None else np.zeros(todo.size, dtype=bool)
        if _any(doubt):
            if kinematics is None:
                kinematics = Kinematics(cf.node_names, ~topo.interior, cf.fixed, system.held_rotation, flex.a,
                                        flex.b, flex.release, axial.a, axial.b)
            d = doubt.nonzero()[0]
            kinematics.check(xy[todo[d]], (on & constrains[todo])[d], flex.dx[todo[d]], flex.dy[todo[d]],
                             axial.e[todo[d]], lambda j, d=d: where_sub(d[j]), lambda j, d=d: slack_names(d[j]))
            if M.inverse_failed:         # singular in floating point, yet kinematically sound
                M = M.shifted(1e-14)
        load = system.loads(nodal_c, None, todo, on)
        first = system.loads(nodal_c, f_eq, todo, on) if flex.has_loads else load
        u_todo, steps, final = system.solve(todo, on, load, first, options.refinement_steps, M)
        u[sel] = u_todo
        if P == 1 and options.estimate_condition and M is not None:
            conditioning = M.conditioning(steps[0])
        elif P == 1:
            conditioning = Conditioning(np.nan, np.nan, steps[0])
        if na:
            elongation[sel] = system.elongation(u_todo, todo)
            trial[sel] = axial.initial(sel) + axial.k[sel] * elongation[sel]
        t = tolerance[sel, None]
        wanted = np.where(on, trial[sel] >= -t, trial[sel] > t) | ~is_string
        if has_contacts:        # compression only: the mirror image of a string
            wanted = np.where(is_contact, np.where(on, trial[sel] <= t, trial[sel] < -t), wanted)
        changed = (wanted != on).any(axis=1)
        if not _any(changed):
            break
        history.append(active.copy())
        seen = np.zeros(todo.size, dtype=bool)
        for earlier in history:
            seen |= (earlier[todo] == wanted).all(axis=1)
        stuck = changed & (seen | (iterations[todo] >= limit))
        if stuck.any():
            j = int(stuck.nonzero()[0][0])
            switching = [cf.axial_names[i] for i in (wanted[j] != on[j]).nonzero()[0]]
            raise StringIterationError(
                f"{where_sub(j)}tension-only strings{' / contacts' if has_contacts else ''} did not settle after "
                f"{iterations[todo[j]]} iterations "
                f"(max_string_iterations = {limit}); still switching: {', '.join(switching)}")
        reactivated[todo] |= wanted & ~on
        active[todo] = wanted
        todo = todo[changed]

    # element forces and loads of the last solve, if it was of every pose
    final = (final, load) if todo.size == P and final is not None else None
    solution = recover(cf, system, flex, axial, topo, u, nodal_c, active, trial, P, final, elongation)   # 8
    solution.iterations, solution.reactivated, solution.conditioning = iterations, reactivated, conditioning
    preloads = axial.preloads
    scale = 2.0 * np.abs(preloads).sum(axis=-1) if preloads.ndim == 2 else None  # per pose
    solution.equilibrium_sums, solution.equilibrium_residual = equilibrium(cf, xy, nodal, solution, flex,
                                                                           scale)  # 9
    failing = (~(solution.equilibrium_residual <= options.equilibrium_tol)).nonzero()[0]
    if failing.size:
        p = int(failing[0])
        sums = solution.equilibrium_sums[p]
        extra = f"scaled condition estimate {conditioning.scaled:.3g}; " if conditioning is not None and P == 1 else ""
        raise EquilibriumError(
            f"{where(p)}equilibrium residual {solution.equilibrium_residual[p]:.3g} (relative) exceeds "
            f"equilibrium_tol = {options.equilibrium_tol:g}: sum fx = {sums[0]:.3g} N, fy = {sums[1]:.3g} N, "
            f"mz = {sums[2]:.3g} N mm ({extra}condense_chains={options.condense_chains})")
    return solution


def recover(cf, system, flex, axial, topo, u, nodal_c, active, trial, P, final=None, elongation=None) -> Solution:
    """Reactions from the element forces, element end forces, chain interiors, axial forces.
    ``final``: the element forces and wrenches at u, if the solve already formed them."""
    n, nb = len(cf.node_names), len(cf.beam_names)
    everything = slice(None)
    if final is not None:
        (internal, wrenches), load = final
    else:
        internal, wrenches = system.internal(u, everything, active, wrenches=True)
        load = system.loads(nodal_c, None, np.arange(P), active)
    nodes = system.nodes
    reactions = np.zeros((P, n, 3))
    reactions[:, nodes] = np.where(system.fixed, internal - load, 0.0).reshape(P, -1, 3)
    displacements = np.zeros((P, n, 3))
    displacements[:, nodes] = u.astype(float).reshape(P, -1, 3)
    beam_end = np.zeros((P, nb, 6))
    if flex.a.size:
        wa, wb, d0 = wrenches
        keep, k = flex.keep, flex.n_keep
        parts, cos, sin = [], [], []
        if k:
            parts, cos, sin = [wa[:, :k], wb[:, :k]], [flex.cos[:, keep]] * 2, [flex.sin[:, keep]] * 2
        if flex.chains is not None:
            start, end = flex.chains.recover(displacements, wb[:, k:], d0[:, k:])
            order = topo.sel
            if _any(topo.flip):
                flip = topo.flip[None, :, None]
                parts += [np.where(flip, end, start), np.where(flip, start, end)]
            else:
                parts += [start, end]
            cos += [flex.cos[:, order]] * 2
            sin += [flex.sin[:, order]] * 2
        W, c, s = (parts[0], cos[0], sin[0]) if len(parts) == 1 else (
            np.concatenate(parts, axis=1), np.concatenate(cos, axis=1), np.concatenate(sin, axis=1))
        local = np.empty_like(W)
        local[..., 0] = c * W[..., 0] + s * W[..., 1]
        local[..., 1] = c * W[..., 1] - s * W[..., 0]
        local[..., 2] = W[..., 2]
        if k:
            beam_end[:, keep, :3], beam_end[:, keep, 3:] = local[:, :k], local[:, k:2 * k]
        if flex.chains is not None:
            nce = topo.order.size
            beam_end[:, order, :3], beam_end[:, order, 3:] = local[:, 2 * k:2 * k + nce], local[:, 2 * k + nce:]
    axial_force = np.where(active, trial, 0.0)
    if elongation is None:
        elongation = system.elongation(u, everything) if axial.a.size else np.zeros((P, 0))
    load_local = flex.loads.local if flex.loads is not None else np.zeros((P, 0, 3))
    unrestrained = (system.unrestrained & ~system.fixed).nonzero()[0]
    return Solution(
        displacements=displacements, reactions=reactions, beam_end_local=beam_end, beam_length=flex.length,
        axial_force=axial_force, axial_elongation=elongation, axial_length=axial.length, slack=~active,
        equilibrium_sums=None, equilibrium_residual=None, iterations=None, reactivated=None,
        inactive_rotations=[cf.node_names[i] for i in nodes[unrestrained // 3]],
        condensed_chains=topo.count, conditioning=None, load_local=load_local)


def equilibrium(cf, xy, nodal, solution, flex, pretension_scale=None):
    """Resultant of reactions and applied loads per pose: (P, 3) sums (fx, fy, moment about the
    origin) and (P,) the relative measure of fea.results.equilibrium_of (moments about the centre
    of the nodes' bounding box, couples counted as force times the frame size ell).
    ``pretension_scale``: (P,) 2 sum |N0| per pose, where the preloads differ per pose (None: the
    template's)."""
    load = solution.reactions + nodal
    at = xy
    if cf.load_beam.size:
        lb = cf.load_beam
        c, s = flex.cos[:, lb], flex.sin[:, lb]
        point = xy[:, cf.beam_nodes[lb, 0]] + cf.load_at[None, :, None] * np.stack([c, s], axis=-1)
        load = np.concatenate([load, flex.loads.global_], axis=1)
        at = np.concatenate([xy, point], axis=1)
    low, high = np.minimum.reduce(xy, axis=1), np.maximum.reduce(xy, axis=1)
    centre = (low + high) * 0.5
    extent = high - low
    ell = np.maximum(np.sqrt(np.add.reduce(extent * extent, axis=1)), 1e-300)
    r = at - centre[:, None, :]
    sums = np.add.reduce(load, axis=1)
    centred = np.add.reduce(r[..., 0] * load[..., 1] - r[..., 1] * load[..., 0], axis=1) + sums[:, 2]
    sizes = np.add.reduce(np.abs(load), axis=1)
    # preloads and pretensions are self-equilibrated pairs: they count towards the scale, so a
    # structure loaded only by them is judged against their size, not against ~0
    total = sizes[:, 0] + sizes[:, 1] + sizes[:, 2] / ell + (cf.pretension_scale if pretension_scale is None
                                                             else pretension_scale)
    worst = np.maximum(np.maximum(np.abs(sums[:, 0]), np.abs(sums[:, 1])), np.abs(centred / ell))
    relative = worst / np.maximum(total, 1e-300)         # 0 when nothing is loaded (worst = 0 too)
    sums[:, 2] = centred + centre[:, 0] * sums[:, 1] - centre[:, 1] * sums[:, 0]     # about the origin
    return sums, relative
