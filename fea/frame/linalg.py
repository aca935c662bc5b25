"""The linear system of P poses of one frame topology: numbering, assembly, the double-precision
factorisation and the iteration on the exact element equations.

The assembled stiffness is only a preconditioner.  The equations actually solved are the element
equations r(u) = f - sum_e B_e^T k_e B_e u, formed element by element (fea.frame.members): the
deformation B_e u of every element is taken in extended precision, so r is accurate to round-off
of the element forces themselves and a rigid motion strains nothing.  Summing element matrices
into K instead loses each element's rigid-body null space at the eps level, which for a member
split into N elements (cond ~ N^4) is larger than its softest modes: LU of that K is wrong in those
few modes (measured: 33,334 elements, the tip 97 % off), and so is iterative refinement with it.
Iterating with the exact residual fixes that: refinement x += M^-1 r where it converges, else
conjugate gradients preconditioned by the LU (M^-1 A has a handful of eigenvalues away from 1,
measured 0.02 ... 1.2 at 10^5 DOF, so CG needs a few dozen steps), both converging to the
solution of the element equations.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from linkfinger.fea.results import Conditioning

MAX_REFINEMENT = 12       # refinement steps at most, then conjugate gradients
CG_MAX = 400
REFINED = 1e-12           # |correction| / |x| below which a pose counts as solved
CG_TOL = 1e-13
DENSE_MAX = 200           # free DOFs up to which a pose is solved densely (stacked inverses)
DENSE_ENTRIES = 4e6


def _ordering(m, rows, cols):
    """A fill-reducing order (minimum degree) of one pose's free DOFs, reused for every block."""
    if m < 2:
        return np.arange(m)
    pattern = sp.csc_matrix((np.ones(rows.size + m), (np.r_[rows, np.arange(m)], np.r_[cols, np.arange(m)])),
                            shape=(m, m))
    pattern.data[:] = 1.0
    pattern.setdiag(m)      # strictly diagonally dominant: factorisable whatever the stiffness
    return np.argsort(spla.splu(pattern, permc_spec="MMD_AT_PLUS_A").perm_c)


class _BlockPattern:
    """Where each element-matrix entry lands in one pose's block of free DOFs (CSC order).  All
    blocks share it, so a block-diagonal matrix of many poses is assembled by one sparse product,
    with no sorting or duplicate merging of 10^6 entries."""

    def __init__(self, rows, cols, m):
        unique, slot = np.unique(cols * m + rows, return_inverse=True)
        self.m, self.nnz = m, unique.size
        self.rows, self.cols = unique % m, unique // m
        self.indptr = np.searchsorted(self.cols, np.arange(m + 1))
        self.summation = sp.csr_matrix((np.ones(slot.size), (slot.ravel(), np.arange(slot.size))),
                                       shape=(unique.size, slot.size))
        self.diagonal_slots = np.flatnonzero(self.rows == self.cols)

    def assemble(self, entries):
        return (self.summation @ entries.T).T

    def diagonal(self, data):
        out = np.zeros((data.shape[0], self.m))
        out[:, self.rows[self.diagonal_slots]] = data[:, self.diagonal_slots]
        return out

    def matrix(self, data):
        s = data.shape[0]
        indices = (self.rows[None] + (np.arange(s) * self.m)[:, None]).ravel()
        indptr = np.append((self.indptr[:-1][None] + (np.arange(s) * self.nnz)[:, None]).ravel(), s * self.nnz)
        return sp.csc_matrix((data.ravel(), indices, indptr), shape=(s * self.m, s * self.m))


class System:
    """Free DOFs, element DOF maps and assembly for a frame at P poses."""

    def __init__(self, n, fixed, flex, axial, interior, P):
        self.n, self.size, self.flex, self.axial = n, 3 * n, flex, axial
        held = np.zeros(n, dtype=bool)
        held[flex.a[~flex.release[:, 0]]] = True
        held[flex.b[~flex.release[:, 1]]] = True
        self.held_rotation = held
        rotation = np.zeros((n, 3), dtype=bool)
        rotation[:, 2] = ~held
        inner = np.repeat(interior, 3).reshape(n, 3)
        self.unrestrained = (rotation & ~inner).ravel()          # rotation no element holds
        free = ~fixed.ravel() & ~inner.ravel() & ~self.unrestrained
        free_index = np.flatnonzero(free)
        m = self.m = free_index.size
        self.flex_dofs = (3 * np.stack([flex.a, flex.b], axis=1)[:, [0, 0, 0, 1, 1, 1]] + np.tile([0, 1, 2], 2))
        self.axial_dofs = (3 * np.stack([axial.a, axial.b], axis=1)[:, [0, 0, 1, 1]] + np.tile([0, 1], 2))
        self.scatter = np.concatenate([self.flex_dofs.ravel(), self.axial_dofs.ravel()])
        self.dense = m <= DENSE_MAX and P * m * m <= DENSE_ENTRIES
        reduced = np.full(self.size, -1)
        reduced[free_index] = np.arange(m)
        if not self.dense:
            rows, cols = self._pattern(reduced)
            free_index = free_index[_ordering(m, np.concatenate(rows), np.concatenate(cols))]
            reduced[free_index] = np.arange(m)
        self.free_index, self.reduced = free_index, reduced
        (self.flex_rows, self.axial_rows), (self.flex_cols, self.axial_cols) = self._pattern(reduced)
        self.axial_entry_member = np.flatnonzero(self._valid_axial) // 16
        if not self.dense:
            self.pattern = _BlockPattern(np.concatenate([self.flex_rows, self.axial_rows]),
                                         np.concatenate([self.flex_cols, self.axial_cols]), m)
        self.k6 = flex.matrices() if flex.a.size else np.zeros((P, 0, 6, 6))
        self.k4 = axial.matrices() if axial.a.size else np.zeros((P, 0, 4, 4))

    def _pattern(self, reduced):
        rows, cols = [], []
        for name, dofs, width in (("flex", self.flex_dofs, 6), ("axial", self.axial_dofs, 4)):
            r = reduced[dofs]
            valid = (r[:, :, None] >= 0) & (r[:, None, :] >= 0)
            setattr(self, f"_valid_{name}", valid.ravel())
            rows.append(np.broadcast_to(r[:, :, None], valid.shape)[valid])
            cols.append(np.broadcast_to(r[:, None, :], valid.shape)[valid])
        return rows, cols

    # ---- forces -------------------------------------------------------------------------------
    def internal(self, u, poses, on, loads=True):
        """Nodal forces (s, 3n) the elements exert, from displacements u (s, 3n) (extended
        precision or double), element by element; loads=False: the linear part only."""
        flex, axial = self.flex, self.axial
        s = u.shape[0]
        U = u.reshape(s, self.n, 3)
        parts = []
        if flex.a.size:
            wa, wb, _ = flex.wrenches_at(poses, U[:, flex.a], U[:, flex.b], loads)
            parts.append(np.concatenate([wa, wb], axis=2).reshape(s, -1))
        if axial.a.size:
            N = axial.k[poses] * axial.elongation_at(poses, U[:, axial.a], U[:, axial.b]) * on
            f = N[..., None] * axial.e[poses]
            parts.append(np.concatenate([-f, f], axis=2).reshape(s, -1))
        if not parts:
            return np.zeros((s, self.size))
        values = np.concatenate(parts, axis=1)
        index = self.scatter[None, :] + (np.arange(s) * self.size)[:, None]
        return np.bincount(index.ravel(), weights=values.ravel(), minlength=s * self.size).reshape(s, self.size)

    def loads(self, nodal, f_eq, poses, on):
        """External loads (s, 3n): nodal loads, taut members' initial forces and, if ``f_eq`` is
        given, the nodal loads equivalent to the member loads.  The element forces of
        :meth:`internal` include the member loads, so the residual takes f_eq = None."""
        s = len(poses)
        out = nodal[poses].reshape(s, -1).copy()
        parts, index = [], []
        if f_eq is not None and f_eq.size:
            parts.append(f_eq[poses].reshape(s, -1))
            index.append(self.flex_dofs.ravel())
        if self.axial.a.size and np.any(self.axial.n0):
            f = (self.axial.n0 * on)[..., None] * self.axial.e[poses]
            parts.append(np.concatenate([f, -f], axis=2).reshape(s, -1))
            index.append(self.axial_dofs.ravel())
        if parts:
            values = np.concatenate(parts, axis=1)
            index = np.concatenate(index)[None, :] + (np.arange(s) * self.size)[:, None]
            out += np.bincount(index.ravel(), weights=values.ravel(), minlength=s * self.size).reshape(s, self.size)
        return out

    # ---- assembly and factorisation -----------------------------------------------------------
    def assemble(self, poses, on):
        """(matrix data, diagonal (s, m)) of the free-DOF stiffness of the given poses."""
        s = len(poses)
        parts = [self.k6[poses].reshape(s, -1)[:, self._valid_flex]]
        if self.axial.a.size:
            parts.append(self.k4[poses].reshape(s, -1)[:, self._valid_axial] * on[:, self.axial_entry_member])
        values = np.concatenate(parts, axis=1)
        m = self.m
        if self.dense:
            index = np.concatenate([self.flex_rows * m + self.flex_cols, self.axial_rows * m + self.axial_cols])
            index = index[None, :] + (np.arange(s) * m * m)[:, None]
            K = np.bincount(index.ravel(), weights=values.ravel(), minlength=s * m * m).reshape(s, m, m)
            return K, np.einsum("pii->pi", K)
        data = self.pattern.assemble(values)
        return data, self.pattern.diagonal(data)

    def factor(self, data, diagonal, shift=0.0):
        return Preconditioner(self, data, diagonal, shift)

    # ---- the solve ----------------------------------------------------------------------------
    def solve(self, poses, on, load, first, refinement_steps, data, diagonal):
        """Displacements (s, 3n) in extended precision, the preconditioner and each pose's
        residual history (inf-norm of r after every step).  ``load`` is what the residual
        balances the element forces against; ``first`` the right-hand side of the first solve
        (``load`` plus the member loads' nodal equivalents)."""
        s, m = len(poses), self.m
        u = np.zeros((s, self.size), dtype=np.longdouble)
        if m == 0:
            return u, None, [[] for _ in range(s)]
        free = self.free_index
        M = self.factor(data, diagonal)
        x = M.apply(first[:, free]).astype(np.longdouble)

        def residual(x):
            u[:, free] = x
            return (load - self.internal(u, poses, on))[:, free]

        history = [[] for _ in range(s)]
        previous = np.full(s, np.inf)
        going = np.ones(s, dtype=bool)
        size = np.zeros(s)
        for step in range(MAX_REFINEMENT):
            r = residual(x)
            for p, value in zip(np.flatnonzero(going), np.abs(r[going]).max(axis=1, initial=0.0)):
                history[p].append(float(value))
            dx = M.apply(r)
            size = np.abs(dx).max(axis=1, initial=0.0)
            scale = np.abs(x).max(axis=1, initial=0.0).astype(float)
            stalled = going & (size > 0.5 * previous)       # refinement does not converge here
            x[going & ~stalled] += dx[going & ~stalled]
            previous = np.where(stalled, previous, size)
            going &= ~stalled
            if step + 1 >= refinement_steps:
                going &= ~(size <= 4e-16 * scale)
            if not going.any():
                break
        hard = np.flatnonzero(previous > REFINED * np.abs(x).max(axis=1, initial=0.0).astype(float))
        if hard.size:
            x[hard] = self._cg(poses[hard], on[hard], load[hard], x[hard], M, hard, history)
        u[:, free] = x
        return u, M, history

    def _cg(self, poses, on, load, x, M_all, rows, history):
        """Preconditioned conjugate gradients on the exact element equations of some poses."""
        free, s = self.free_index, len(poses)
        full = np.zeros((s, self.size), dtype=np.longdouble)

        def apply_A(v, dtype):
            full[:] = 0
            full[:, free] = v
            return self.internal(full.astype(dtype, copy=False), poses, on, dtype is np.longdouble)[:, free]

        def precondition(r):
            z = np.zeros((M_all.s, self.m))
            z[rows] = r
            return M_all.apply(z)[rows]

        for attempt in range(2):
            r = load[:, free] - apply_A(x, np.longdouble)
            z = precondition(r)
            p, rz = z.copy(), (r * z).sum(axis=1)
            best = np.full(s, np.inf)
            since = np.zeros(s, dtype=int)
            active = np.ones(s, dtype=bool)
            broke = False
            for _ in range(CG_MAX):
                Ap = apply_A(p, float)
                pAp = (p * Ap).sum(axis=1)
                if np.any((pAp <= 0) & active) or np.any((rz <= 0) & active):
                    broke = True
                    break
                alpha = np.where(active, rz / np.where(active, pAp, 1.0), 0.0)
                x = x + alpha[:, None] * p
                r = load[:, free] - apply_A(x, np.longdouble)
                z = precondition(r)
                size = np.abs(z).max(axis=1) / np.maximum(np.abs(x).max(axis=1).astype(float), 1e-300)
                for j in np.flatnonzero(active):
                    history[rows[j]].append(float(np.abs(r[j]).max()))
                improved = size < 0.5 * best
                since = np.where(improved, 0, since + 1)
                best = np.where(improved, size, best)
                active &= ~((size <= CG_TOL) | ((since > 25) & (best <= 1e-9)))
                if not active.any():
                    break
                rz_new = (r * z).sum(axis=1)
                beta = np.where(active, rz_new / np.where(rz != 0, rz, 1.0), 0.0)
                p = z + beta[:, None] * p
                rz = rz_new
            if not broke:
                return x
            # the LU of the rounded matrix is indefinite in a mode it cannot resolve: shift it
            M_all = M_all.shifted(1e-12)
        return x


class Preconditioner:
    """Jacobi-scaled factorisation of the assembled free-DOF matrix of s poses; ``apply`` solves
    it for (s, m) right-hand sides."""

    def __init__(self, system, data, diagonal, shift=0.0):
        self.system, self.data, self.diagonal = system, data, diagonal
        self.s, self.m = diagonal.shape
        self.scale = scale = 1.0 / np.sqrt(diagonal)
        if system.dense:
            scaled = data * scale[:, :, None] * scale[:, None, :]
            if shift:
                scaled = scaled + shift * np.eye(self.m)
            self.scaled = scaled
            self.inverse = np.linalg.inv(scaled)
        else:
            pattern = system.pattern
            scaled = data * (scale[:, pattern.rows] * scale[:, pattern.cols])
            if shift:
                scaled = scaled + shift * (pattern.rows == pattern.cols)
            self.scaled = pattern.matrix(scaled)
            # already in each block's fill-reducing order; diagonal pivots suit the scaled
            # positive definite matrix
            self.lu = spla.splu(self.scaled, permc_spec="NATURAL", diag_pivot_thresh=0.01, relax=4, panel_size=8,
                                options=dict(SymmetricMode=True))

    def shifted(self, shift):
        return Preconditioner(self.system, self.data, self.diagonal, shift)

    def apply(self, r):
        r = np.asarray(r, dtype=float)
        z = self.scale * r
        if self.system.dense:
            z = np.einsum("pij,pj->pi", self.inverse, z)
        else:
            z = self.lu.solve(z.ravel()).reshape(self.s, self.m)
        return self.scale * z

    def conditioning(self, history) -> Conditioning:
        """1-norm condition numbers of the (single pose's) matrix, unscaled and scaled: exact from
        the inverse when dense, Higham's estimate from the LU when sparse."""
        scale = self.scale[0]
        if self.system.dense:
            K = self.data[0]
            inv = self.inverse[0]
            unscaled_inv = scale[:, None] * inv * scale[None, :]
            return Conditioning(float(np.abs(K).sum(axis=0).max() * np.abs(unscaled_inv).sum(axis=0).max()),
                                float(np.abs(self.scaled[0]).sum(axis=0).max() * np.abs(inv).sum(axis=0).max()),
                                list(history))
        n, lu = self.m, self.lu
        if n <= 4:
            dense = self.scaled.toarray()
            unscaled = dense / (scale[:, None] * scale[None, :])
            return Conditioning(float(np.linalg.cond(unscaled, 1)), float(np.linalg.cond(dense, 1)), list(history))
        inv_scaled = spla.LinearOperator((n, n), matvec=lu.solve, rmatvec=lambda v: lu.solve(v, trans="T"))

        def unscaled_solve(v, trans="N"):
            s = scale.reshape((-1,) + (1,) * (np.ndim(v) - 1))
            return s * lu.solve(s * v, trans=trans)

        inv = spla.LinearOperator((n, n), matvec=unscaled_solve, rmatvec=lambda v: unscaled_solve(v, "T"))
        K = sp.diags(1.0 / scale) @ self.scaled @ sp.diags(1.0 / scale)
        return Conditioning(float(spla.norm(K, 1) * spla.onenormest(inv)),
                            float(spla.norm(self.scaled, 1) * spla.onenormest(inv_scaled)), list(history))
