"""Mechanism detection that does not depend on the stiffness conditioning.

The stiffness matrix of a frame is singular exactly when some motion of the free DOFs strains no
element.  That is a question of kinematics only: a beam (or chain) without releases moves its two
nodes as one rigid body; one released at b lets b turn freely but carries b's translation with
a's body (two conditions), one released at both ends keeps only the chord length (one); an
axial member keeps its length (one); a support fixes a DOF.  So the nodes are first merged into
rigid bodies (three DOFs each: translation and rotation about the body's centroid, the rotation
scaled by the frame size; a node no element holds in rotation has two), and the remaining
conditions form a compatibility matrix C whose entries are O(1) geometry: its smallest singular
value measures how close the frame is to a mechanism, with nothing of the N^4 conditioning of a
finely meshed stiffness matrix (a member in 10^5 elements is still one body).  A finely meshed
frame therefore cannot be mistaken for a mechanism, and a real one is named by the node and
direction that move most in the null space of C.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import connected_components

from linkfinger.fea.errors import MechanismError

MECHANISM_TOL = 1e-10     # smallest / largest singular value of the row-normalised C
DENSE_COLUMNS = 600       # above this, a sparse probe instead of the SVD
DIRECTION_WORDS = {"x": "x", "y": "y", "rz": "rotation rz"}


def components(n, a, b):
    """Labels (n,) of the connected components of the graph with edges a[i]-b[i]."""
    if a.size > 64:
        return connected_components(sp.coo_matrix((np.ones(a.size), (a, b)), shape=(n, n)), directed=False)[1]
    parent = list(range(n))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in zip(a.tolist(), b.tolist()):
        ri, rj = find(i), find(j)
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    return np.array([find(i) for i in range(n)])


class Kinematics:
    """Rigid bodies of a frame topology and the compatibility matrix of every pose."""

    def __init__(self, node_names, active, fixed, held_rotation, flex_a, flex_b, flex_release, axial_a, axial_b):
        self.node_names = node_names
        rigid = ~flex_release.any(axis=1)
        n = len(node_names)
        label = components(n, flex_a[rigid], flex_b[rigid])
        nodes = np.flatnonzero(active)
        _, body = np.unique(label[nodes], return_inverse=True)
        self.nodes, self.nbody = nodes, int(body.max()) + 1 if nodes.size else 0
        self.body = np.full(n, -1)
        self.body[nodes] = body
        has_rot = np.zeros(self.nbody, dtype=bool)
        np.logical_or.at(has_rot, body, held_rotation[nodes])
        self.has_rot = has_rot
        self.members = np.bincount(body, minlength=self.nbody)
        self.fixed, self.held_rotation = fixed, held_rotation
        self.flex_a, self.flex_b, self.flex_release = flex_a, flex_b, flex_release
        self.axial_a, self.axial_b = axial_a, axial_b
        self.members = np.maximum(self.members, 1)
        # columns: Ux, Uy, rotation (scaled) of each body; bodies no element turns have no rotation
        keep = np.ones((self.nbody, 3), dtype=bool)
        keep[:, 2] = has_rot
        self.column = np.cumsum(keep.ravel()) - 1
        self.column[~keep.ravel()] = -1
        self.ncols = int(keep.sum())
        self._rows()

    def _rows(self):
        """Row recipes (pose-independent).  Every row is a sum of two terms ``sign * e . (motion of
        body B at the position of node Q)`` (+ ``rho`` times B's rotation); e is a fixed axis, an
        axial member's direction or a released element's chord, taken per pose."""
        fixed, nodes, body = self.fixed, self.nodes, self.body
        terms = []      # (body0, point0, sign0, body1, point1, sign1, ex, ey, rho, kind, index)

        def add(b0, q0, b1, q1, ex, ey, rho=0.0, kind=0, index=None):
            k = len(b0)
            if k:
                terms.append((b0, q0, np.ones(k), b1, q1, -np.ones(k), np.broadcast_to(ex, (k,)),
                              np.broadcast_to(ey, (k,)), np.broadcast_to(rho, (k,)), np.full(k, kind),
                              np.arange(k) if index is None else index))

        none = -1
        for j, (ex, ey) in enumerate(((1.0, 0.0), (0.0, 1.0))):
            sel = nodes[fixed[nodes, j]]
            add(body[sel], sel, np.full(sel.size, none), sel, ex, ey)
        sel = nodes[fixed[nodes, 2] & self.held_rotation[nodes]]
        add(body[sel], sel, np.full(sel.size, none), sel, 0.0, 0.0, rho=1.0)
        a, b = self.axial_a, self.axial_b
        add(body[b], b, body[a], a, 0.0, 0.0, kind=1)
        rel, fa, fb = self.flex_release, self.flex_a, self.flex_b
        for g, moving, carrier in ((np.flatnonzero(rel[:, 1] & ~rel[:, 0]), fb, fa),
                                   (np.flatnonzero(rel[:, 0] & ~rel[:, 1]), fa, fb)):
            for ex, ey in ((1.0, 0.0), (0.0, 1.0)):
                m = moving[g]
                add(body[m], m, body[carrier[g]], m, ex, ey)
        g = np.flatnonzero(rel[:, 0] & rel[:, 1])
        add(body[fb[g]], fb[g], body[fa[g]], fa[g], 0.0, 0.0, kind=2, index=g)
        if not terms:
            self.nrows = 0
            return
        cols = [np.concatenate([t[i] for t in terms]) for i in range(11)]
        b0, q0, s0, b1, q1, s1, ex, ey, rho, kind, index = cols
        self.nrows = R = b0.size
        self.row_ex, self.row_ey, self.row_rho = ex.astype(float), ey.astype(float), rho.astype(float)
        self.axial_rows, self.axial_index = np.flatnonzero(kind == 1), index[kind == 1]
        self.chord_rows, self.chord_index = np.flatnonzero(kind == 2), index[kind == 2]
        second = b1 >= 0
        self.term_body = np.stack([b0, np.where(second, b1, 0)], axis=1)       # (R, 2)
        self.term_point = np.stack([q0, q1], axis=1)
        self.term_sign = np.stack([s0, np.where(second, s1, 0.0)], axis=1)
        col = self.column.reshape(-1, 3)[self.term_body]                    # (R, 2, 3)
        ok = col >= 0
        self.flat_cols = np.where(ok, col, 0).reshape(R, 6)
        self.flat_ok = ok.reshape(R, 6)

    # ---- per pose -------------------------------------------------------------------------------
    def matrix(self, xy, axial_on, flex_dx, flex_dy, axial_e):
        """Row-normalised C (s, rows, cols) for s poses; axial_on (s, na) marks the members that
        constrain (taut strings, springs with k > 0, trusses)."""
        s, nodes, R = xy.shape[0], self.nodes, self.nrows
        ref = np.zeros((s, self.nbody, 2))
        for j in (0, 1):
            ref[..., j] = (np.bincount(np.tile(self.body[nodes], s) + np.repeat(np.arange(s), nodes.size) * self.nbody,
                                       weights=xy[:, nodes, j].ravel(), minlength=s * self.nbody)
                           .reshape(s, self.nbody) / self.members)
        pts = xy[:, nodes]
        ell = np.hypot(*(pts.max(axis=1) - pts.min(axis=1)).T) if nodes.size else np.ones(s)
        ell = np.where(ell > 0, ell, 1.0)
        self._ref, self._ell = ref, ell[:, None]
        if R == 0:
            return np.zeros((s, 0, self.ncols))
        ex = np.broadcast_to(self.row_ex, (s, R)).copy()
        ey = np.broadcast_to(self.row_ey, (s, R)).copy()
        if self.axial_rows.size:
            on = axial_on[:, self.axial_index]
            ex[:, self.axial_rows] = axial_e[:, self.axial_index, 0] * on
            ey[:, self.axial_rows] = axial_e[:, self.axial_index, 1] * on
        if self.chord_rows.size:
            dx, dy = flex_dx[:, self.chord_index], flex_dy[:, self.chord_index]
            norm = np.hypot(dx, dy)
            ex[:, self.chord_rows], ey[:, self.chord_rows] = dx / norm, dy / norm
        point = xy[:, self.term_point]                                      # (s, R, 2, 2)
        rel = point - ref[:, self.term_body]
        sign = self.term_sign
        arm = (ex[..., None] * -rel[..., 1] + ey[..., None] * rel[..., 0]) / ell[:, None, None] + self.row_rho[:, None]
        values = np.stack([sign * ex[..., None], sign * ey[..., None], sign * arm], axis=-1)   # (s, R, 2, 3)
        values = values.reshape(s, R, 6)
        index = (np.arange(s)[:, None, None] * R + np.arange(R)[None, :, None]) * self.ncols + self.flat_cols
        ok = np.broadcast_to(self.flat_ok, values.shape)
        C = np.bincount(index[ok], weights=values[ok], minlength=s * R * self.ncols).reshape(s, R, self.ncols)
        norm = np.sqrt((C * C).sum(axis=2, keepdims=True))
        return np.divide(C, norm, out=np.zeros_like(C), where=norm > 0)

    def check(self, xy, axial_on, flex_dx, flex_dy, axial_e, where, slack_names):
        """Raise MechanismError for the first of s poses whose frame is a mechanism."""
        if self.ncols == 0:
            return
        s = xy.shape[0]
        if self.ncols > DENSE_COLUMNS:
            for p in range(s):
                C = self.matrix(xy[p:p + 1], axial_on[p:p + 1], flex_dx[p:p + 1], flex_dy[p:p + 1], axial_e[p:p + 1])
                mode = _sparse_null_probe(sp.csr_matrix(C[0]))
                if mode is not None:
                    self._raise(p, mode[:, None], xy[p:p + 1], where, slack_names)
            return
        C = self.matrix(xy, axial_on, flex_dx, flex_dy, axial_e)
        R = C.shape[1]
        if R < self.ncols:
            bad = np.arange(s)
        else:
            sv = np.linalg.svd(C, compute_uv=False)
            bad = np.flatnonzero(~(sv[:, -1] > MECHANISM_TOL * sv[:, 0]))
        if bad.size:
            p = int(bad[0])
            if R:
                _, sv, vh = np.linalg.svd(C[p], full_matrices=True)
                rank = int((sv > MECHANISM_TOL * sv[0]).sum()) if sv.size and sv[0] > 0 else 0
            else:
                vh, rank = np.eye(self.ncols), 0
            self.matrix(xy[p:p + 1], axial_on[p:p + 1], flex_dx[p:p + 1], flex_dy[p:p + 1], axial_e[p:p + 1])
            self._raise(p, vh[rank:].T, xy[p:p + 1], where, slack_names)

    def _raise(self, p, null, xy, where, slack_names):
        """Name the node and direction that move most in the null space (columns of ``null``)."""
        nodes, body = self.nodes, self.body
        ref, ell = self._ref[0], self._ell[0, 0]
        b = body[nodes]
        col = self.column.reshape(-1, 3)[b]                 # (k, 3) columns of each node's body
        rot = null[np.maximum(col[:, 2], 0)] * (col[:, 2] >= 0)[:, None]
        ux = null[col[:, 0]] - rot * ((xy[0, nodes, 1] - ref[b, 1]) / ell)[:, None]
        uy = null[col[:, 1]] + rot * ((xy[0, nodes, 0] - ref[b, 0]) / ell)[:, None]
        weight = np.stack([np.linalg.norm(ux, axis=1), np.linalg.norm(uy, axis=1)], axis=1)
        weight[self.fixed[nodes, :2]] = 0.0
        top = weight.max()
        slack = slack_names(p)
        note = f" [slack strings: {', '.join(slack)}]" if slack else ""
        if top > 0:
            i, j = np.argwhere(weight >= (1 - 1e-6) * top)[0]
            moving = int((weight.max(axis=1) > 0.1 * top).sum())
            raise MechanismError(
                f"{where(p)}mechanism: node '{self.node_names[nodes[i]]}' is free to move in {'xy'[j]} "
                f"(rigid-body or mechanism mode moving {moving} node(s); add a support or member){note}")
        i = int(np.argmax(np.abs(rot).max(axis=1)))
        raise MechanismError(f"{where(p)}mechanism: node '{self.node_names[nodes[i]]}' is free to move in rotation rz "
                             f"(add a support or member){note}")


def _sparse_null_probe(C):
    """A near-null vector of a large sparse C (rows normalised), or None: one inverse-iteration
    step on C^T C, judged by ||C z|| / ||z|| computed directly from C."""
    n = C.shape[1]
    normal = (C.T @ C).tocsc()
    g = np.random.default_rng(0).standard_normal(n)
    try:
        lu = spla.splu(normal)
        z = lu.solve(lu.solve(g))
    except RuntimeError:
        lu = spla.splu((normal + 1e-12 * sp.identity(n, format="csc")).tocsc())
        z = lu.solve(lu.solve(g))
        return z
    if not np.all(np.isfinite(z)):
        return g
    ratio = np.linalg.norm(C @ z) / np.linalg.norm(z)
    largest = np.sqrt(abs(normal).sum(axis=0).max())
    return z if ratio < MECHANISM_TOL * largest else None
