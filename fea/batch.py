"""One frame topology solved at many geometries at once (pose sweeps).

A template :class:`~fea.model.Frame` gives the topology, sections, materials, releases, strings,
springs and supports; every pose p has its own node coordinates ``xy[p]`` and nodal loads.  All
P systems are assembled as ONE block-diagonal sparse matrix, each block in the same fill-reducing
order, and factorised by one SuperLU call: on the 80-element finger frame (~210 free DOFs per
pose, this 2-core machine) 1000 poses factorised in about 0.1 s, against 4.5 s for numpy's
stacked dense ``linalg.solve`` on (1000, m, m) and 0.3-0.4 s for SuperLU ordering the whole
matrix itself (COLAMD).  The tension-only active set
iterates on all poses together, each pose with its own set, re-solving only the poses whose set
changed.  The mathematics is :mod:`fea.solver`'s (same elements, chain condensation, Jacobi
scaling, extended-precision refinement, mechanism test), so each pose equals ``solve(frame)``
of that pose to round-off.
"""

from __future__ import annotations

import copy

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from linkfinger.fea import elements as el
from linkfinger.fea import solver as fs
from linkfinger.fea.batch_result import BatchResult, stack_poses  # noqa: F401  (stack_poses re-exported)
from linkfinger.fea.errors import (
    EquilibriumError,
    FrameInputError,
    MechanismError,
    StringIterationError,
)
from linkfinger.fea.model import DOF_NAMES, Frame, material_moduli


# ---------------------------------------------------------------------------------------
# geometry of all poses
# ---------------------------------------------------------------------------------------
def _geometry(xy, nodes):
    """Length, cos, sin (P, n_el) of two-node elements at every pose."""
    d = xy[:, nodes[:, 1]] - xy[:, nodes[:, 0]]
    length = np.hypot(d[..., 0], d[..., 1])
    return length, d[..., 0] / length, d[..., 1] / length


def _pose_dofs(dofs, poses, block):
    """Element DOF numbers (len(poses), n_el, 6) in a block system of ``block`` DOFs per pose."""
    return dofs[None] + (np.arange(len(poses)) * block)[:, None, None]


def _batched_chains(chains, beam_nodes, xy):
    """The template's chains at every pose, flattened to P * count chains.

    ``fs.Chains``' recovery methods read only the arrays replaced here, so the flattened copy
    reuses them unchanged.  Returns None when some pose bends a chain (then nothing is condensed,
    which keeps one topology for all poses; the results differ only by round-off).
    """
    P, count = xy.shape[0], chains.count
    length, cos, sin = _geometry(xy, chains.nodes)
    unit = np.stack([cos, sin], axis=-1)
    member_nodes = beam_nodes[chains.members]
    m_len, m_cos, m_sin = _geometry(xy, member_nodes)
    owner = chains.beam_chain[chains.members]
    cross = m_cos * unit[:, owner, 1] - m_sin * unit[:, owner, 0]
    total = np.zeros((P, count))
    np.add.at(total, (slice(None), owner), m_len)
    if np.abs(cross).max() >= fs.COLLINEAR_TOL or np.abs(total - length).max() > 1e-9 * length.max():
        return None
    origin = xy[:, chains.nodes[:, 0]]

    def station(nodes, chain):
        return np.einsum("pij,pij->pi", xy[:, nodes] - origin[:, chain], unit[:, chain])

    flat = copy.copy(chains)
    offset = (np.arange(P) * count)[:, None]
    flat.release = np.tile(chains.release, (P, 1))
    flat.length, flat.unit = length.ravel(), unit.reshape(-1, 2)
    flat.EA, flat.EI, flat.kGA = (np.tile(a, P) for a in (chains.EA, chains.EI, chains.kGA))
    flat.interior_chain = (chains.interior_chain[None] + offset).ravel()
    flat.interior_s = station(chains.interior_nodes, chains.interior_chain).ravel()
    flat.members = np.arange(P * owner.size)
    flat.beam_chain = (owner[None] + offset).ravel()
    flat.member_s = np.stack([station(member_nodes[:, j], owner) for j in (0, 1)], axis=-1).reshape(-1, 2)
    return flat


# ---------------------------------------------------------------------------------------
# linear algebra on the block-diagonal system
# ---------------------------------------------------------------------------------------
def _solve_blocks(scaled, scale, rhs, m, label, refinement_steps, residual):
    """``fs.solve_linear`` for a block-diagonal system (blocks of m DOFs): SuperLU solve of the
    Jacobi-scaled matrix ``scaled`` (CSC, = D K D with D = diag(scale)), refined with
    ``residual(x)`` (extended precision; x is accumulated as np.longdouble).

    Raises MechanismError naming the first block (pose) whose scaled matrix is singular.
    """
    blocks = rhs.size // m
    probe_rhs = np.tile(np.random.default_rng(0).standard_normal(m), blocks)

    def rayleigh(probe):
        num = (probe * (scaled @ probe)).reshape(blocks, m).sum(axis=1)
        return num / (probe * probe).reshape(blocks, m).sum(axis=1)

    def mechanism(probe, quotient):
        bad = ~np.isfinite(quotient) | (quotient < fs.MECHANISM_TOL)
        block = int(np.flatnonzero(bad)[0]) if bad.any() else int(np.argmin(quotient))
        p, mode = label.poses[block], probe.reshape(blocks, m)[block]
        slack = f" [slack strings: {', '.join(label.slack(p))}]" if label.slack(p) else ""
        return MechanismError(f"pose {p}: {fs._mechanism_message(mode, label)}{slack}")

    try:
        # already in each block's fill-reducing order (_block_ordering); diagonal pivots suit
        # the scaled positive definite matrix, and a singular one is caught below
        lu = spla.splu(scaled, permc_spec="NATURAL", diag_pivot_thresh=0.01, relax=4, panel_size=8,
                       options=dict(SymmetricMode=True))
    except RuntimeError:
        shifted = spla.splu((scaled + 1e-10 * sp.identity(scaled.shape[0], format="csc")).tocsc())
        mode = shifted.solve(shifted.solve(probe_rhs))
        raise mechanism(mode, rayleigh(mode)) from None
    probe, first = lu.solve(np.stack([probe_rhs, scale * rhs], axis=1)).T   # one pass for both
    quotient = rayleigh(probe)
    if not np.all(np.isfinite(quotient) & (quotient >= fs.MECHANISM_TOL)):
        raise mechanism(probe, quotient)
    x = (scale * first).astype(np.longdouble)
    for _ in range(refinement_steps):
        x = x + scale * lu.solve(scale * np.asarray(residual(x), dtype=float))
    broken = np.flatnonzero(~np.isfinite(x).reshape(blocks, m).all(axis=1))
    if broken.size:
        raise MechanismError(f"pose {label.poses[broken[0]]}: mechanism: the solve produced non-finite displacements")
    return x


class _Labels:
    """Names a free DOF of a block as (node, dof), and the poses and slack strings of the blocks."""

    def __init__(self, names, free_index, poses, slack):
        self.names, self.free_index, self.poses, self.slack = names, free_index, poses, slack

    def __call__(self, i):
        dof = self.free_index[i]
        return self.names[dof // 3], DOF_NAMES[dof % 3]


# ---------------------------------------------------------------------------------------
# beams of all poses
# ---------------------------------------------------------------------------------------
class _BatchBeams:
    """``fs._BeamSystem`` for P poses: arrays (P, n_el, ...) of kept beams, then super-elements."""

    def __init__(self, cf, xy, loaded_nodes, condense_chains):
        P, nb = xy.shape[0], len(cf.beam_names)
        self.P, self.nb = P, nb
        self.length, self.cos, self.sin = _geometry(xy, cf.beam_nodes)
        phi = el.shear_parameter(np.tile(cf.beam_EI, P), np.tile(cf.beam_kGA, P), self.length.ravel())
        k = el.beam_local_stiffness(np.tile(cf.beam_EA, P), np.tile(cf.beam_EI, P), self.length.ravel(), phi)
        unused_loads = np.zeros((P * nb, 6))
        release = np.tile(cf.beam_release, (P, 1))
        el.condense_dof(k, unused_loads, release[:, 0], el.START_ROTATION)
        el.condense_dof(k, unused_loads, release[:, 1], el.END_ROTATION)
        _, template_cos, template_sin = cf.geometry(cf.xy, cf.beam_nodes)
        unit = np.stack([template_cos, template_sin], axis=1)
        loaded_cf = copy.copy(cf)
        loaded_cf.nodal_force = loaded_nodes.astype(float)   # a node loaded at any pose ends a chain
        chains = fs.Chains(loaded_cf, np.zeros(nb, dtype=bool), unit, enabled=condense_chains)
        self.flat = _batched_chains(chains, cf.beam_nodes, xy) if chains.count else None
        if chains.count and self.flat is None:
            chains = fs.Chains(loaded_cf, np.zeros(nb, dtype=bool), unit, enabled=False)
        self.chains = chains
        self.keep = ~chains.in_chain
        self.n_keep = int(self.keep.sum())
        k = k.reshape(P, nb, 6, 6)[:, self.keep]
        nodes, cos, sin = cf.beam_nodes[self.keep], self.cos[:, self.keep], self.sin[:, self.keep]
        if chains.count:
            flat = self.flat
            self.chain_phi = el.shear_parameter(flat.EI, flat.kGA, flat.length)
            self.chain_full = el.beam_local_stiffness(flat.EA, flat.EI, flat.length, self.chain_phi)
            chain_k = self.chain_full.copy()
            el.condense_dof(chain_k, np.zeros((chain_k.shape[0], 6)), flat.release[:, 0], el.START_ROTATION)
            el.condense_dof(chain_k, np.zeros((chain_k.shape[0], 6)), flat.release[:, 1], el.END_ROTATION)
            k = np.concatenate([k, chain_k.reshape(P, chains.count, 6, 6)], axis=1)
            nodes = np.concatenate([nodes, chains.nodes])
            cos = np.concatenate([cos, flat.unit[:, 0].reshape(P, -1)], axis=1)
            sin = np.concatenate([sin, flat.unit[:, 1].reshape(P, -1)], axis=1)
        self.k = k
        self.t = el.rotation_blocks(cos.ravel(), sin.ravel()).reshape(k.shape)
        self.k_global = np.swapaxes(self.t, -1, -2) @ k @ self.t   # fs._transform, as matmul: 10x faster
        self.dofs = fs.element_dofs(nodes)

    def end_forces(self, u):
        """Local end forces (P, nb, 6); writes the chains' interior nodes into u (P, 3n)."""
        local = np.einsum("peij,pej->pei", self.t, u[:, self.dofs])
        ends = np.einsum("peij,pej->pei", self.k, local)
        result = np.zeros((self.P, self.nb, 6))
        result[:, self.keep] = ends[:, :self.n_keep]
        chains, flat = self.chains, self.flat
        if chains.count:
            super_local = flat.end_rotations(self.chain_full, local[:, self.n_keep:].reshape(-1, 6))
            nodes = u.reshape(self.P, -1, 3)
            nodes[:, chains.interior_nodes] = flat.recover_nodes(super_local, self.chain_phi).reshape(self.P, -1, 3)
            result[:, chains.members] = flat.member_end_forces(ends[:, self.n_keep:].reshape(-1, 6)).reshape(
                self.P, -1, 6)
        return result


# ---------------------------------------------------------------------------------------
# the batched solve
# ---------------------------------------------------------------------------------------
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


def _check_lengths(xy, nodes, names):
    d = xy[:, nodes[:, 1]] - xy[:, nodes[:, 0]]
    length = np.hypot(d[..., 0], d[..., 1])
    limit = 1e-12 * np.maximum(1.0, np.abs(xy[:, nodes[:, 0]]).max(axis=-1))
    short = np.argwhere(length <= limit)
    if short.size:
        p, e = short[0]
        raise FrameInputError(f"xy: element '{names[e]}' has zero length at pose {p} (its nodes coincide)")


def _scatter(dofs, values, size):
    """Sum per-pose element vectors (P, n_el, 6) into (P, size)."""
    P = values.shape[0]
    index = _pose_dofs(dofs, range(P), size)
    return np.bincount(index.ravel(), weights=values.ravel(), minlength=P * size).reshape(P, size)


def _internal_forces(groups, u):
    """Sum of K_e u_e per pose in extended precision, as ``fs.internal_forces`` does for one pose.

    groups are (dofs (n_el, 6), K_e (P, n_el, 6, 6) as np.longdouble); u is (P, size).  The sum
    runs over the DOFs sorted once (``np.add.at`` on 10^6 extended values was the slow part).
    """
    P, size = u.shape
    index = np.concatenate([dofs.ravel() for dofs, _ in groups])
    forces = np.concatenate([np.einsum("peij,pej->pei", k, u[:, dofs]).reshape(P, -1) for dofs, k in groups], axis=1)
    order = np.argsort(index, kind="stable")
    ordered = index[order]
    starts = np.flatnonzero(np.r_[True, ordered[1:] != ordered[:-1]])
    out = np.zeros((P, size), dtype=np.longdouble)
    if index.size:
        out[:, ordered[starts]] = np.add.reduceat(forces[:, order], starts, axis=1)
    return out


def _block_ordering(reduced, beam_dofs, axial_dofs, m):
    """A fill-reducing order of one pose's free DOFs (minimum degree on the structure), reused for
    every block so that SuperLU need not order the whole block-diagonal matrix."""
    if m < 2:
        return np.arange(m)
    entries = [_reduced_pattern(dofs, reduced)[1:] for dofs in (beam_dofs, axial_dofs)]
    rows, cols = (np.concatenate([e[i] for e in entries] + [np.arange(m)]) for i in (0, 1))
    pattern = sp.csc_matrix((np.ones(rows.size), (rows, cols)), shape=(m, m))
    pattern.data[:] = 1.0
    pattern.setdiag(m)      # strictly diagonally dominant: factorisable whatever the stiffness
    position = spla.splu(pattern, permc_spec="MMD_AT_PLUS_A").perm_c    # new position of each DOF
    return np.argsort(position)


class _BlockPattern:
    """Where each element-matrix entry lands in one pose's block of free DOFs (CSC order).  All
    blocks share it, so the block-diagonal matrix is assembled by one sparse summation, with
    no sorting or duplicate merging of 10^6 entries."""

    def __init__(self, rows, cols, m):
        unique, slot = np.unique(cols * m + rows, return_inverse=True)
        self.m, self.nnz = m, unique.size
        self.rows, self.cols = unique % m, unique // m
        self.indptr = np.searchsorted(self.cols, np.arange(m + 1))
        self.summation = sp.csr_matrix((np.ones(slot.size), (slot.ravel(), np.arange(slot.size))),
                                       shape=(unique.size, slot.size))
        self.diagonal_slots = np.flatnonzero(self.rows == self.cols)

    def assemble(self, entries):
        """(s, n_entries) element-matrix entries -> (s, nnz) block values."""
        return (self.summation @ entries.T).T

    def diagonal(self, data):
        out = np.zeros((data.shape[0], self.m))       # a DOF no element touches stays 0
        out[:, self.rows[self.diagonal_slots]] = data[:, self.diagonal_slots]
        return out

    def matrix(self, data):
        """Block-diagonal CSC matrix of the (s, nnz) block values."""
        s = data.shape[0]
        indices = (self.rows[None] + (np.arange(s) * self.m)[:, None]).ravel()
        indptr = np.append((self.indptr[:-1][None] + (np.arange(s) * self.nnz)[:, None]).ravel(), s * self.nnz)
        return sp.csc_matrix((data.ravel(), indices, indptr), shape=(s * self.m, s * self.m))


def _reduced_pattern(dofs, reduced):
    """Which (i, j) entries of each element matrix land on free DOFs, and their reduced row/col."""
    r = reduced[dofs]
    valid = (r[:, :, None] >= 0) & (r[:, None, :] >= 0)
    rows = np.broadcast_to(r[:, :, None], valid.shape)[valid]
    cols = np.broadcast_to(r[:, None, :], valid.shape)[valid]
    return valid, rows, cols


def _equilibrium(xy, forces, reactions, internal_scale=0.0):
    """``fea.results.equilibrium_of`` (nodal loads only) for every pose: (P, 3) sums, (P,) relative."""
    load = np.concatenate([reactions, forces], axis=1)
    where = np.concatenate([xy, xy], axis=1)
    low, high = xy.min(axis=1), xy.max(axis=1)
    ell = np.maximum(np.hypot(*(high - low).T), 1e-300)

    def moment_about(origin):
        r = where - origin[:, None, :]
        return (r[..., 0] * load[..., 1] - r[..., 1] * load[..., 0] + load[..., 2]).sum(axis=1)

    fx, fy = load[..., 0].sum(axis=1), load[..., 1].sum(axis=1)
    total = np.abs(load[..., :2]).sum(axis=(1, 2)) + np.abs(load[..., 2]).sum(axis=1) / ell + internal_scale
    centred = moment_about((low + high) / 2) / ell
    worst = np.maximum(np.maximum(np.abs(fx), np.abs(fy)), np.abs(centred))
    relative = np.divide(worst, total, out=np.zeros_like(total), where=total > 0)
    return np.stack([fx, fy, moment_about(np.zeros_like(low))], axis=1), relative


def solve_batch(frame: Frame, xy, nodal_forces=None, *, condense_chains: bool = True, refinement_steps: int = 2,
                max_string_iterations: int | None = None, equilibrium_tol: float = 1e-9) -> BatchResult:
    """Linear static solution of ``frame``'s topology at P poses.

    xy: (P, n_nodes, 2) node coordinates in the order of ``frame.nodes``; nodal_forces:
    (P, n_nodes, 3) fx, fy, mz per node (None: the template's nodal loads at every pose).
    The template's own coordinates only seed the chain detection.  Options as in
    :func:`fea.solver.solve`; errors name the first failing pose.  Member point loads are not
    supported (NotImplementedError).
    """
    if not isinstance(frame, Frame):
        raise FrameInputError(f"frame = {type(frame).__name__} must be a fea.Frame (the template topology)")
    fs.check_solve_options(refinement_steps, max_string_iterations, equilibrium_tol)
    cf = frame.compile()
    if cf.load_beam.size:
        raise NotImplementedError(
            f"solve_batch takes nodal loads only, but the template has {cf.load_beam.size} member point load(s) "
            f"(first on '{frame.member_loads[0].element}'): split the beam at the load or use solve(frame)")
    n, na = len(cf.node_names), len(cf.axial_names)
    if n == 0:
        raise MechanismError("frame has no nodes")
    xy = _pose_array("xy", xy, n, 2)
    P, size = xy.shape[0], 3 * n
    forces = np.broadcast_to(cf.nodal_force, (P, n, 3)) if nodal_forces is None else _pose_array(
        "nodal_forces", nodal_forces, n, 3)
    if forces.shape[0] != P:
        raise FrameInputError(f"nodal_forces has {forces.shape[0]} poses but xy has {P}: they must match")
    _check_lengths(xy, np.concatenate([cf.beam_nodes, cf.axial_nodes]), cf.beam_names + cf.axial_names)
    beams = _BatchBeams(cf, xy, (forces != 0).any(axis=(0, 2))[:, None], condense_chains)
    f_external = forces.reshape(P, size)

    a_len, a_cos, a_sin = _geometry(xy, cf.axial_nodes)
    axial_members = [frame.members[name] for name in cf.axial_names]
    is_string = np.array([k == "string" for k in cf.axial_kind], dtype=bool)
    is_spring = np.array([k == "spring" for k in cf.axial_kind], dtype=bool)
    axial_EA = np.array([np.nan if m.kind == "spring" else
                         material_moduli(m.material, m.name)[0] * Frame._area(m.section, m.name)
                         for m in axial_members])
    axial_k = np.where(is_spring, cf.axial_k, axial_EA / a_len) if na else np.zeros((P, 0))
    k_axial = el.axial_global_stiffness(axial_k.ravel(), a_cos.ravel(), a_sin.ravel()).reshape(P, na, 6, 6)
    zeros = np.zeros_like(a_cos)
    f_initial = cf.axial_n0[:, None] * np.stack([a_cos, a_sin, zeros, -a_cos, -a_sin, zeros], axis=-1)
    axial_dofs = fs.element_dofs(cf.axial_nodes)

    beam_diagonal = _scatter(beams.dofs, np.diagonal(beams.k_global, axis1=2, axis2=3), size)
    interior = np.repeat(beams.chains.interior, 3)
    rotation = np.zeros(size, dtype=bool)
    rotation[2::3] = True
    unrestrained_rotation = rotation & (beam_diagonal == 0).all(axis=0) & ~interior
    loaded_pin = np.argwhere(unrestrained_rotation & ~cf.fixed.ravel() & (f_external != 0))
    if loaded_pin.size:
        raise MechanismError(f"pose {loaded_pin[0, 0]}: {fs._zero_stiffness_message(cf, int(loaded_pin[0, 1]), [])}")
    free_index = np.flatnonzero(~cf.fixed.ravel() & ~interior & ~unrestrained_rotation)
    m = free_index.size
    reduced = np.full(size, -1)
    reduced[free_index] = np.arange(m)
    free_index = free_index[_block_ordering(reduced, beams.dofs, axial_dofs, m)]
    reduced[free_index] = np.arange(m)
    beam_valid, beam_rows, beam_cols = _reduced_pattern(beams.dofs, reduced)
    axial_valid, axial_rows, axial_cols = _reduced_pattern(axial_dofs, reduced)
    beam_data = beams.k_global[:, beam_valid]
    pattern = _BlockPattern(np.concatenate([beam_rows, axial_rows]), np.concatenate([beam_cols, axial_cols]), m)

    def element_groups(poses, on):
        return ((beams.dofs, beams.k_global[poses].astype(np.longdouble)),
                (axial_dofs, (k_axial[poses] * on[:, :, None, None]).astype(np.longdouble)))

    def slack_names(p):
        return [cf.axial_names[i] for i in np.flatnonzero(~active[p])]

    def solve_poses(poses):
        on = active[poses]
        k_on = k_axial[poses] * on[:, :, None, None]
        data = pattern.assemble(np.concatenate([beam_data[poses], k_on[:, axial_valid]], axis=1))
        diagonal = pattern.diagonal(data)
        zero = np.argwhere(diagonal <= 0)
        if zero.size:
            p = int(poses[zero[0, 0]])
            message = fs._zero_stiffness_message(cf, int(free_index[zero[0, 1]]), slack_names(p))
            raise MechanismError(f"pose {p}: {message}")
        scale = 1.0 / np.sqrt(diagonal)
        data *= scale[:, pattern.rows] * scale[:, pattern.cols]    # Jacobi scaling D K D
        scaled = pattern.matrix(data)
        load = f_external[poses] + _scatter(axial_dofs, f_initial[poses] * on[:, :, None], size)
        groups = element_groups(poses, on)

        def free_residual(x):
            full = np.zeros((poses.size, size), dtype=np.longdouble)
            full[:, free_index] = x.reshape(poses.size, m)
            return (load.astype(np.longdouble) - _internal_forces(groups, full))[:, free_index].ravel()

        labels = _Labels(cf.node_names, free_index, poses, slack_names)
        x = _solve_blocks(scaled, scale.ravel(), load[:, free_index].ravel(), m, labels, refinement_steps,
                          free_residual) if m else np.zeros(0, dtype=np.longdouble)
        u[poses] = 0.0
        u[np.ix_(poses, free_index)] = x.reshape(poses.size, m)
        # reactions from element forces in extended precision (see fs.solve): they balance exactly;
        # a pose's last solve is with its final active set, so these are its reactions
        reactions[poses] = np.where(cf.fixed.ravel(), (_internal_forces(groups, u[poses]) - load).astype(float), 0.0)
        du = u[poses][:, axial_dofs].astype(float)
        elongation[poses] = a_cos[poses] * (du[..., 3] - du[..., 0]) + a_sin[poses] * (du[..., 4] - du[..., 1])
        return cf.axial_n0 + axial_k[poses] * elongation[poses]

    active = np.ones((P, na), dtype=bool)
    reactivated = np.zeros((P, na), dtype=bool)
    u, reactions = np.zeros((P, size), dtype=np.longdouble), np.zeros((P, size))
    elongation, trial = np.zeros((P, na)), np.zeros((P, na))
    iterations = np.zeros(P, dtype=int)
    limit = max_string_iterations if max_string_iterations is not None else 2 * int(is_string.sum()) + 10
    tolerance = 1e-10 * np.maximum(np.maximum(1.0, np.abs(f_external).max(axis=1)), np.abs(cf.axial_n0).max(initial=0))
    history = []
    todo = np.arange(P)
    while todo.size:
        iterations[todo] += 1
        trial[todo] = solve_poses(todo)
        on = active[todo]
        t = tolerance[todo, None]
        wanted = np.where(on, trial[todo] >= -t, trial[todo] > t) | ~is_string
        changed = (wanted != on).any(axis=1)
        history.append(active.copy())
        seen = np.zeros(todo.size, dtype=bool)
        for earlier in history:
            seen |= (earlier[todo] == wanted).all(axis=1)
        stuck = changed & (seen | (iterations[todo] >= limit))
        if stuck.any():
            j = int(np.flatnonzero(stuck)[0])
            switching = [cf.axial_names[i] for i in np.flatnonzero(wanted[j] != on[j])]
            raise StringIterationError(
                f"pose {todo[j]}: tension-only strings did not settle after {iterations[todo[j]]} iterations "
                f"(max_string_iterations = {limit}); still switching: {', '.join(switching)}")
        reactivated[todo] |= wanted & ~on
        active[todo] = wanted
        todo = todo[changed]

    reactions = reactions.reshape(P, n, 3)
    u = u.astype(float)
    beam_end = beams.end_forces(u)
    sums, relative = _equilibrium(xy, forces, reactions, 2.0 * float(np.abs(cf.axial_n0).sum()))
    failing = np.flatnonzero(~(relative <= equilibrium_tol))
    if failing.size:
        p = int(failing[0])
        raise EquilibriumError(
            f"pose {p}: equilibrium residual {relative[p]:.3g} (relative) exceeds equilibrium_tol = "
            f"{equilibrium_tol:g}: sum fx = {sums[p, 0]:.3g} N, fy = {sums[p, 1]:.3g} N, mz = {sums[p, 2]:.3g} N mm "
            f"(condense_chains={condense_chains})")
    return BatchResult(
        node_names=cf.node_names, supported=cf.fixed.any(axis=1), beam_names=cf.beam_names,
        axial_names=cf.axial_names, axial_kind=cf.axial_kind, xy=xy, nodal_forces=np.array(forces),
        displacements=u.reshape(P, n, 3), reactions=reactions, beam_end_local=beam_end, beam_length=beams.length,
        axial_force=np.where(active, trial, 0.0), axial_elongation=elongation, axial_length=a_len, slack=~active,
        equilibrium_sums=sums, equilibrium_residual=relative, iterations=iterations, reactivated=reactivated,
        inactive_rotations=[cf.node_names[i // 3] for i in np.flatnonzero(unrestrained_rotation & ~cf.fixed.ravel())],
        condensed_chains=beams.chains.count,
    )
