"""Linear static solve of a 2D frame: sparse assembly, exact chain condensation, a scaled
direct solve with iterative refinement, mechanism detection, tension-only active set and an
equilibrium check.

Why the chain condensation: a member split into N elements gives an ill-conditioned stiffness
matrix (peers see ~N^4; the 1-norm estimate here grows ~N^2 even after Jacobi scaling), and the
reactions K u - F of a fine mesh cancel catastrophically.  Interior nodes of a straight chain of
identical, unloaded beam elements (released, if at all, only at the chain's two ends) carry no
information the exact element does not already have, so the chain is replaced by ONE exact
element between its end nodes and the interior results are recovered from the exact shape
functions and statics (no subtraction of nearly equal numbers anywhere).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import connected_components

from linkfinger.fea import elements as el
from linkfinger.fea.errors import (
    EquilibriumError,
    FrameInputError,
    MechanismError,
    StringIterationError,
)
from linkfinger.fea.model import DOF_NAMES, CompiledFrame, Frame
from linkfinger.fea.results import Conditioning, FrameResult, equilibrium_of

COLLINEAR_TOL = 1e-10
MECHANISM_TOL = 1e-15   # Rayleigh quotient of the scaled (unit-diagonal) stiffness
MAX_REFINEMENT = 12     # iterative-refinement steps at most
DIRECTION_WORDS = {"x": "x", "y": "y", "rz": "rotation rz"}


# ---------------------------------------------------------------------------------------
# chain condensation
# ---------------------------------------------------------------------------------------
class Chains:
    """Straight runs of identical beam elements replaced by one exact element each."""

    def __init__(self, cf: CompiledFrame, loaded: np.ndarray, unit: np.ndarray, enabled: bool = True):
        nb, n = len(cf.beam_names), len(cf.node_names)
        self.in_chain = np.zeros(nb, dtype=bool)
        self.interior = np.zeros(n, dtype=bool)
        self.count = 0
        if nb < 2 or not enabled:
            return
        incident = cf.beam_nodes.ravel()
        beam_of = np.repeat(np.arange(nb), 2)
        side = np.tile([1.0, -1.0], nb)          # outward direction from the node: +e at start
        degree = np.bincount(np.concatenate([incident, cf.axial_nodes.ravel()]), minlength=n)
        candidate = (degree == 2) & ~cf.fixed.any(axis=1) & ~(cf.nodal_force != 0).any(axis=1)
        order = np.argsort(incident, kind="stable")
        first = np.searchsorted(incident[order], np.arange(n))
        nodes = np.flatnonzero(candidate & (np.bincount(incident, minlength=n) == 2))
        ia, ib = order[first[nodes]], order[first[nodes] + 1]
        ba, bb = beam_of[ia], beam_of[ib]
        oa, ob = unit[ba] * side[ia, None], unit[bb] * side[ib, None]
        straight = (np.abs(oa[:, 0] * ob[:, 1] - oa[:, 1] * ob[:, 0]) < COLLINEAR_TOL) & (
            np.einsum("ij,ij->i", oa, ob) < 0)
        released = cf.beam_release.ravel()      # per incidence: is the member released there?
        same = (cf.beam_EA[ba] == cf.beam_EA[bb]) & (cf.beam_EI[ba] == cf.beam_EI[bb]) & (
            cf.beam_kGA[ba] == cf.beam_kGA[bb])
        keep = straight & ~loaded[ba] & ~loaded[bb] & ~released[ia] & ~released[ib] & same
        nodes, ba, bb = nodes[keep], ba[keep], bb[keep]
        if nodes.size == 0:
            return
        graph = sp.coo_matrix((np.ones(nodes.size), (ba, bb)), shape=(nb, nb))
        _, label = connected_components(graph, directed=False)
        size = np.bincount(label)
        self.in_chain = size[label] >= 2
        self.interior[nodes] = True
        chain_labels = np.flatnonzero(size >= 2)
        chain_id = np.full(label.max() + 1, -1)
        chain_id[chain_labels] = np.arange(chain_labels.size)
        self.count = chain_labels.size
        self.beam_chain = chain_id[label]                       # -1 outside chains
        # the two non-interior incidences of each chain are its end nodes
        end_inc = np.flatnonzero(self.in_chain[beam_of] & ~self.interior[incident])
        end_inc = end_inc[np.argsort(self.beam_chain[beam_of[end_inc]], kind="stable")]
        ends = incident[end_inc].reshape(self.count, 2)
        self.release = released[end_inc].reshape(self.count, 2)    # a pin at a chain end
        self.nodes = ends
        self._xy0 = cf.xy[ends[:, 0]]
        self.length, cos, sin = CompiledFrame.geometry(cf.xy, ends)
        self.unit = np.stack([cos, sin], axis=1)
        representative = np.zeros(self.count, dtype=int)
        representative[self.beam_chain[self.in_chain]] = np.flatnonzero(self.in_chain)
        self.EA, self.EI, self.kGA = (a[representative] for a in (cf.beam_EA, cf.beam_EI, cf.beam_kGA))
        self.interior_nodes = nodes
        self.interior_chain = self.beam_chain[ba]
        self.interior_s = self._station(cf.xy[nodes], self.interior_chain)
        members = np.flatnonzero(self.in_chain)
        self.members = members
        self.member_s = np.stack([self._station(cf.xy[cf.beam_nodes[members, j]], self.beam_chain[members])
                                  for j in (0, 1)], axis=1)

    def _station(self, points, chain):
        return np.einsum("ij,ij->i", points - self._xy0[chain], self.unit[chain])

    def end_rotations(self, k_full, d_local):
        """Local end displacements with the rotation at a released chain end replaced by the
        member's own end rotation (from the unreleased stiffness, zero end moment there)."""
        idx = [el.START_ROTATION, el.END_ROTATION]
        both = self.release[:, :, None] & self.release[:, None, :]
        system = np.where(both, k_full[:, idx][:, :, idx], np.eye(2))
        fixed_part = d_local.copy()
        fixed_part[:, idx] = np.where(self.release, 0.0, d_local[:, idx])
        coupling = -np.einsum("nij,nj->ni", k_full[:, idx, :], fixed_part)
        rhs = np.where(self.release, coupling, d_local[:, idx])
        d = d_local.copy()
        d[:, idx] = np.linalg.solve(system, rhs[:, :, None])[:, :, 0]
        return d

    def recover_nodes(self, d_local, phi):
        """Global (ux, uy, rz) of interior nodes from the super-elements' local end displacements."""
        c = self.interior_chain
        xi = self.interior_s / self.length[c]
        d = d_local[c]
        nv, nr = el.shape_functions(xi, self.length[c], phi[c])
        bending = d[:, [1, 2, 4, 5]]
        u = (1 - xi) * d[:, 0] + xi * d[:, 3]
        v = np.einsum("ij,ij->i", nv, bending)
        cos, sin = self.unit[c, 0], self.unit[c, 1]
        return np.stack([cos * u - sin * v, sin * u + cos * v, np.einsum("ij,ij->i", nr, bending)], axis=1)

    def member_end_forces(self, f_super):
        """Local end forces of every chain member from its super-element's statics."""
        c = self.beam_chain[self.members]
        n, v, m0 = -f_super[c, 0], f_super[c, 1], -f_super[c, 2]
        s0, s1 = self.member_s[:, 0], self.member_s[:, 1]
        sigma = np.sign(s1 - s0)
        return np.stack([-n, v, -sigma * (m0 + v * s0), n, -v, sigma * (m0 + v * s1)], axis=1)


# ---------------------------------------------------------------------------------------
# linear algebra
# ---------------------------------------------------------------------------------------
def element_dofs(nodes: np.ndarray) -> np.ndarray:
    return (3 * nodes[:, [0, 0, 0, 1, 1, 1]] + np.array([0, 1, 2, 0, 1, 2])).astype(np.int64)


def assemble(k_global: np.ndarray, dofs: np.ndarray, size: int) -> sp.csr_matrix:
    rows = np.broadcast_to(dofs[:, :, None], k_global.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], k_global.shape).ravel()
    matrix = sp.coo_matrix((k_global.ravel(), (rows, cols)), shape=(size, size)).tocsr()
    matrix.eliminate_zeros()
    return matrix


def _residual(matrix: sp.csr_matrix, x: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """rhs - K x accumulated in extended precision (every row has a diagonal entry)."""
    product = matrix.data.astype(np.longdouble) * x.astype(np.longdouble)[matrix.indices]
    return (rhs.astype(np.longdouble) - np.add.reduceat(product, matrix.indptr[:-1])).astype(float)


def check_solve_options(refinement_steps, max_string_iterations, equilibrium_tol) -> None:
    """The options every frame solve takes, each refused with a one-line message when out of range."""
    if not isinstance(refinement_steps, int) or not 0 <= refinement_steps <= 10:
        raise FrameInputError(f"refinement_steps = {refinement_steps!r} must be an integer in [0, 10]")
    if max_string_iterations is not None and (not isinstance(max_string_iterations, int) or max_string_iterations < 1):
        raise FrameInputError(f"max_string_iterations = {max_string_iterations!r} must be an integer >= 1")
    if not (isinstance(equilibrium_tol, (int, float)) and equilibrium_tol > 0):
        raise FrameInputError(f"equilibrium_tol = {equilibrium_tol!r} must be a number > 0")


def internal_forces(groups, u: np.ndarray, size: int) -> np.ndarray:
    """Sum over elements of K_e u_e in extended precision; groups are (dofs (n, 6), K_e (n, 6, 6))."""
    out = np.zeros(size, dtype=np.longdouble)
    for dofs, k in groups:
        if len(dofs):
            forces = np.einsum("nij,nj->ni", k.astype(np.longdouble), u[dofs])
            np.add.at(out, dofs.ravel(), forces.ravel())
    return out


def _mechanism_message(mode: np.ndarray, label) -> str:
    weight = np.abs(mode)
    worst = int(np.argmax(weight))
    moving = {label(i)[0] for i in np.flatnonzero(weight > 0.1 * weight[worst])}
    node, dof = label(worst)
    return (f"mechanism: node '{node}' is free to move in {DIRECTION_WORDS[dof]} "
            f"(rigid-body or mechanism mode moving {len(moving)} node(s); add a support or member)")


def solve_linear(matrix: sp.csr_matrix, rhs: np.ndarray, label, refinement_steps=2, residual=None):
    """Jacobi-scaled sparse LU solve with extended-precision iterative refinement.

    ``residual(x)``, if given, is rhs - K x of the exact operator in extended precision (default:
    from ``matrix``); x is then accumulated in np.longdouble, so its rounding does not limit the
    residual. Returns (x, estimator); calling the estimator gives the Conditioning.  Raises
    MechanismError when the scaled matrix has a (numerical) null space; ``label(i)`` names free
    DOF i as (node, dof).
    """
    if residual is None:
        residual = lambda x: _residual(matrix, x, rhs)  # noqa: E731
    if matrix.shape[0] == 0:    # everything is fixed: nothing to solve
        return np.zeros(0), lambda: Conditioning(np.nan, np.nan, [])
    scale = 1.0 / np.sqrt(matrix.diagonal())
    d = sp.diags(scale)
    scaled = (d @ matrix @ d).tocsc()
    try:
        lu = spla.splu(scaled)
    except RuntimeError:
        shifted = spla.splu((scaled + 1e-10 * sp.identity(scaled.shape[0], format="csc")).tocsc())
        mode = shifted.solve(shifted.solve(np.random.default_rng(0).standard_normal(scaled.shape[0])))
        raise MechanismError(_mechanism_message(mode, label)) from None
    probe = lu.solve(np.random.default_rng(0).standard_normal(scaled.shape[0]))
    rayleigh = probe @ (scaled @ probe) / (probe @ probe)
    if not np.isfinite(rayleigh) or rayleigh < MECHANISM_TOL:
        note = "" if scaled.shape[0] < 5000 else (
            f" [smallest scaled stiffness eigenvalue {rayleigh:.1e} < {MECHANISM_TOL:g}: a mechanism, or members "
            "subdivided beyond what double precision resolves; use fewer elements or straight uniform chains]")
        raise MechanismError(_mechanism_message(probe, label) + note)
    x = (scale * lu.solve(scale * rhs)).astype(np.longdouble)
    history = []
    # at least refinement_steps steps; more (up to MAX_REFINEMENT) while each still halves the
    # residual, since a finely refined member converges slowly (each step gains ~1/(cond eps))
    for step in range(MAX_REFINEMENT):
        r = np.asarray(residual(x), dtype=float)
        history.append(float(np.linalg.norm(r, np.inf)))
        if step >= refinement_steps and (history[-1] == 0.0 or history[-1] > 0.5 * history[-2]):
            break
        x = x + scale * lu.solve(scale * r)
    else:
        history.append(float(np.linalg.norm(np.asarray(residual(x), dtype=float), np.inf)))
    if not np.all(np.isfinite(x)):
        raise MechanismError("mechanism: the solve produced non-finite displacements")
    return x, _ConditionEstimator(matrix, scaled, scale, lu, history)


class _ConditionEstimator:
    """Deferred 1-norm condition estimates (K and K^-1 via the LU), unscaled and scaled."""

    def __init__(self, matrix, scaled, scale, lu, history):
        self.matrix, self.scaled, self.scale, self.lu, self.history = matrix, scaled, scale, lu, history

    def __call__(self) -> Conditioning:
        n, lu, scale = self.scaled.shape[0], self.lu, self.scale
        if n <= 4:   # onenormest needs more columns than its block size; tiny systems go dense
            return Conditioning(float(np.linalg.cond(self.matrix.toarray(), 1)),
                                float(np.linalg.cond(self.scaled.toarray(), 1)), list(self.history))
        inv_scaled = spla.LinearOperator((n, n), matvec=lu.solve, rmatvec=lambda v: lu.solve(v, trans="T"))

        def unscaled_solve(v, trans="N"):
            s = scale.reshape((-1,) + (1,) * (np.ndim(v) - 1))
            return s * lu.solve(s * v, trans=trans)

        inv = spla.LinearOperator((n, n), matvec=unscaled_solve, rmatvec=lambda v: unscaled_solve(v, "T"))
        # ||K||_1 is exact from the stored matrix; only the inverses need Higham's estimator
        return Conditioning(float(spla.norm(self.matrix, 1) * spla.onenormest(inv)),
                            float(spla.norm(self.scaled, 1) * spla.onenormest(inv_scaled)), list(self.history))


# ---------------------------------------------------------------------------------------
# the solve
# ---------------------------------------------------------------------------------------
class _BeamSystem:
    """Beam elements as solved: releases condensed, member loads turned into consistent nodal
    loads, chains replaced by super-elements.  ``k``/``f``/``t``/``dofs`` cover the kept
    elements followed by one super-element per chain."""

    def __init__(self, cf: CompiledFrame, condense_chains: bool):
        self.cf = cf
        nb = len(cf.beam_names)
        self.length, self.cos, self.sin = cf.geometry(cf.xy, cf.beam_nodes)
        phi = el.shear_parameter(cf.beam_EI, cf.beam_kGA, self.length)
        k = el.beam_local_stiffness(cf.beam_EA, cf.beam_EI, self.length, phi)
        f = np.zeros((nb, 6))
        lb = cf.load_beam
        if lb.size:
            np.add.at(f, lb, el.point_load_equivalent(cf.load_at, self.length[lb], phi[lb], *cf.load_local.T))
        el.condense_dof(k, f, cf.beam_release[:, 0], el.START_ROTATION)
        el.condense_dof(k, f, cf.beam_release[:, 1], el.END_ROTATION)
        loaded = np.bincount(lb, minlength=nb) > 0
        self.chains = chains = Chains(cf, loaded, np.stack([self.cos, self.sin], axis=1), enabled=condense_chains)
        self.keep = keep = ~chains.in_chain
        self.n_keep = int(keep.sum())
        nodes, cos, sin = cf.beam_nodes[keep], self.cos[keep], self.sin[keep]
        k, f = k[keep], f[keep]
        if chains.count:
            self.chain_phi = el.shear_parameter(chains.EI, chains.kGA, chains.length)
            self.chain_full = el.beam_local_stiffness(chains.EA, chains.EI, chains.length, self.chain_phi)
            chain_k, chain_f = self.chain_full.copy(), np.zeros((chains.count, 6))
            el.condense_dof(chain_k, chain_f, chains.release[:, 0], el.START_ROTATION)
            el.condense_dof(chain_k, chain_f, chains.release[:, 1], el.END_ROTATION)
            nodes, k, f = np.concatenate([nodes, chains.nodes]), np.concatenate([k, chain_k]), np.concatenate([f, chain_f])
            cos, sin = np.concatenate([cos, chains.unit[:, 0]]), np.concatenate([sin, chains.unit[:, 1]])
        self.k, self.f = k, f
        self.t = el.rotation_blocks(cos, sin)
        self.dofs = element_dofs(nodes)

    def end_forces(self, u: np.ndarray) -> np.ndarray:
        """Local end forces (nb, 6) of every original beam; writes chain-interior nodes into u."""
        local = np.einsum("nij,nj->ni", self.t, u[self.dofs])
        ends = np.einsum("nij,nj->ni", self.k, local) - self.f
        result = np.zeros((len(self.cf.beam_names), 6))
        result[self.keep] = ends[:self.n_keep]
        chains = self.chains
        if chains.count:
            super_local = chains.end_rotations(self.chain_full, local[self.n_keep:])
            u.reshape(-1, 3)[chains.interior_nodes] = chains.recover_nodes(super_local, self.chain_phi)
            result[chains.members] = chains.member_end_forces(ends[self.n_keep:])
        return result


def _transform(t, k):
    return np.einsum("nji,njk,nkl->nil", t, k, t)


def _scatter(dofs, values, size):
    return np.bincount(dofs.ravel(), weights=values.ravel(), minlength=size)


def solve(frame: Frame, *, condense_chains: bool = True, refinement_steps: int = 2,
          max_string_iterations: int | None = None, equilibrium_tol: float = 1e-9,
          estimate_condition: bool = True) -> FrameResult:
    """Linear static solution of ``frame``.

    condense_chains: replace straight runs of identical unloaded beam elements by one exact
    element (results at their interior nodes are recovered exactly).  refinement_steps: steps
    of iterative refinement after the scaled LU solve.  max_string_iterations: limit of the
    tension-only active-set loop (default 2 * strings + 10).  Raises MechanismError for an
    unrestrained structure, StringIterationError if the active set does not settle and
    EquilibriumError if reactions and loads differ by more than ``equilibrium_tol`` (relative).
    """
    check_solve_options(refinement_steps, max_string_iterations, equilibrium_tol)
    cf = frame.compile()
    n, na = len(cf.node_names), len(cf.axial_names)
    size = 3 * n
    if n == 0:
        raise MechanismError("frame has no nodes")
    beams = _BeamSystem(cf, condense_chains)
    chains, t, beam_dofs = beams.chains, beams.t, beams.dofs
    k_beam_global = _transform(t, beams.k)
    k_beams = assemble(k_beam_global, beam_dofs, size)
    f_external = cf.nodal_force.ravel() + _scatter(beam_dofs, np.einsum("nji,nj->ni", t, beams.f), size)

    a_len, a_cos, a_sin = cf.geometry(cf.xy, cf.axial_nodes)
    axial_dofs = element_dofs(cf.axial_nodes)
    k_axial = el.axial_global_stiffness(cf.axial_k, a_cos, a_sin)
    zeros = np.zeros(na)
    f_initial = cf.axial_n0[:, None] * np.stack([a_cos, a_sin, zeros, -a_cos, -a_sin, zeros], axis=1)
    is_string = np.array([k == "string" for k in cf.axial_kind], dtype=bool)

    interior = np.repeat(chains.interior, 3)
    rotation = np.zeros(size, dtype=bool)
    rotation[2::3] = True
    unrestrained_rotation = rotation & (k_beams.diagonal() == 0) & ~interior
    loaded_pin = unrestrained_rotation & ~cf.fixed.ravel() & (f_external != 0)
    if loaded_pin.any():
        raise MechanismError(_zero_stiffness_message(cf, int(np.flatnonzero(loaded_pin)[0]), []))
    free = ~cf.fixed.ravel() & ~interior & ~unrestrained_rotation
    free_index = np.flatnonzero(free)

    def label(i):
        dof = free_index[i]
        return cf.node_names[dof // 3], DOF_NAMES[dof % 3]

    active = np.ones(na, dtype=bool)
    reactivated = np.zeros(na, dtype=bool)
    seen = set()
    limit = max_string_iterations if max_string_iterations is not None else 2 * int(is_string.sum()) + 10
    tolerance = 1e-10 * max(1.0, float(np.abs(f_external).max(initial=0)), float(np.abs(cf.axial_n0).max(initial=0)))
    iterations = 0
    while True:
        iterations += 1
        on = active
        stiffness = k_beams + assemble(k_axial[on], axial_dofs[on], size)
        load = f_external + _scatter(axial_dofs[on], f_initial[on], size)
        zero = np.flatnonzero(free & (stiffness.diagonal() <= 0))
        slack_now = [cf.axial_names[i] for i in np.flatnonzero(~active)]
        if zero.size:
            raise MechanismError(_zero_stiffness_message(cf, int(zero[0]), slack_now))
        reduced = stiffness[free_index][:, free_index].tocsr()
        groups = ((beam_dofs, k_beam_global), (axial_dofs[on], k_axial[on]))

        def free_residual(x, groups=groups, load=load):
            full = np.zeros(size, dtype=np.longdouble)
            full[free_index] = x
            return (load.astype(np.longdouble) - internal_forces(groups, full, size))[free_index]

        try:
            x, estimate = solve_linear(reduced, load[free_index], label, refinement_steps, free_residual)
        except MechanismError as error:
            if slack_now:
                raise MechanismError(f"{error} [slack strings: {', '.join(slack_now)}]") from None
            raise
        u_extended = np.zeros(size, dtype=np.longdouble)
        u_extended[free_index] = x
        u = u_extended.astype(float)
        du = u[axial_dofs]
        elongation = a_cos * (du[:, 3] - du[:, 0]) + a_sin * (du[:, 4] - du[:, 1])
        trial = cf.axial_n0 + cf.axial_k * elongation
        wanted = np.where(active, trial >= -tolerance, trial > tolerance) | ~is_string
        if np.array_equal(wanted, active):
            break
        seen.add(active.tobytes())
        if wanted.tobytes() in seen or iterations >= limit:
            changing = [cf.axial_names[i] for i in np.flatnonzero(wanted != active)]
            raise StringIterationError(
                f"tension-only strings did not settle after {iterations} iterations "
                f"(max_string_iterations = {limit}); still switching: {', '.join(changing)}")
        reactivated |= wanted & ~active
        active = wanted

    conditioning = estimate() if estimate_condition else Conditioning(np.nan, np.nan, [])
    # Reactions from the element forces in extended precision: each element's end forces balance
    # exactly, so the equilibrium check measures the solve, not the rounding of large displacements.
    internal = internal_forces(groups, u_extended, size)
    reactions = np.where(cf.fixed.ravel(), (internal - load).astype(float), 0.0).reshape(n, 3)

    beam_end = beams.end_forces(u)       # also fills the chains' interior nodes of u
    axial_force = np.where(active, trial, 0.0)

    equilibrium = equilibrium_of(cf, reactions, beams.cos, beams.sin)
    if not equilibrium.relative <= equilibrium_tol:
        raise EquilibriumError(
            f"equilibrium residual {equilibrium.relative:.3g} (relative) exceeds equilibrium_tol = "
            f"{equilibrium_tol:g}: sum fx = {equilibrium.fx:.3g} N, fy = {equilibrium.fy:.3g} N, "
            f"mz = {equilibrium.mz:.3g} N mm (scaled condition estimate {conditioning.scaled:.3g}; "
            f"condense_chains={condense_chains})")
    lb = cf.load_beam
    beam_loads = {int(i): (cf.load_at[lb == i], cf.load_local[lb == i]) for i in np.unique(lb)}
    return FrameResult(
        node_names=cf.node_names, displacement_array=u.reshape(n, 3), reaction_array=reactions,
        supported=cf.fixed.any(axis=1), beam_names=cf.beam_names, beam_end_local=beam_end,
        beam_length=beams.length, beam_loads=beam_loads, axial_names=cf.axial_names, axial_kind=cf.axial_kind,
        axial_force=axial_force, axial_elongation=elongation, axial_length=a_len, slack=~active,
        equilibrium=equilibrium, conditioning=conditioning, iterations=iterations,
        inactive_rotations=[cf.node_names[i // 3] for i in np.flatnonzero(unrestrained_rotation & ~cf.fixed.ravel())],
        condensed_chains=chains.count,
        reactivated_strings=[cf.axial_names[i] for i in np.flatnonzero(reactivated)],
    )


def _zero_stiffness_message(cf, dof, slack):
    note = f"; slack strings: {', '.join(slack)}" if slack else ""
    return (f"mechanism: node '{cf.node_names[dof // 3]}' is free to move in "
            f"{DIRECTION_WORDS[DOF_NAMES[dof % 3]]} (no element or support restrains it{note})")
