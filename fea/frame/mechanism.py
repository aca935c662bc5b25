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
        # columns: Ux, Uy, rotation (scaled) of each body; bodies no element turns have no rotation
        keep = np.ones((self.nbody, 3), dtype=bool)
        keep[:, 2] = has_rot
        self.column = np.cumsum(keep.ravel()) - 1
        self.column[~keep.ravel()] = -1
        self.ncols = int(keep.sum())
        self._rows()

    def _rows(self):
        """Row recipes: which node/body pairs each compatibility row involves (pose-independent)."""
        fixed, nodes = self.fixed, self.nodes
        kinds = []
        sx = nodes[fixed[nodes, 0]]
        sy = nodes[fixed[nodes, 1]]
        sr = nodes[fixed[nodes, 2] & self.held_rotation[nodes]]
        self.support = (sx, sy, sr)
        rel = self.flex_release
        self.only_b = np.flatnonzero(rel[:, 1] & ~rel[:, 0])
        self.only_a = np.flatnonzero(rel[:, 0] & ~rel[:, 1])
        self.both = np.flatnonzero(rel[:, 0] & rel[:, 1])
        kinds += [sx.size, sy.size, sr.size, len(self.axial_a), 2 * self.only_b.size, 2 * self.only_a.size,
                  self.both.size]
        self.nrows = int(sum(kinds))
        self.kinds = kinds

    # ---- per pose -------------------------------------------------------------------------------
    def matrix(self, xy, axial_on, flex_dx, flex_dy, axial_e):
        """Row-normalised C (s, rows, cols) for s poses; axial_on (s, na) marks the members that
        constrain (taut strings, springs with k > 0, trusses)."""
        s = xy.shape[0]
        nodes, body = self.nodes, self.body
        ref = np.zeros((s, self.nbody, 2))
        np.add.at(ref, (slice(None), body[nodes]), xy[:, nodes])
        ref /= np.maximum(self.members, 1)[None, :, None]
        pts = xy[:, nodes]
        ell = np.hypot(*(pts.max(axis=1) - pts.min(axis=1)).T) if nodes.size else np.ones(s)
        ell = np.where(ell > 0, ell, 1.0)[:, None]
        self._ref, self._ell = ref, ell
        rows, cols, vals = [], [], []
        count = [0]

        def add(col_list, val_list):
            k = val_list[0].shape[1]
            r = np.arange(count[0], count[0] + k)
            count[0] += k
            for c, v in zip(col_list, val_list):
                rows.append(np.broadcast_to(r, v.shape))
                cols.append(np.broadcast_to(c, v.shape))
                vals.append(v)

        def motion(bodies, px, py, direction):
            """Columns and values of (ex, ey) . motion of ``bodies`` at points (px, py) (s, k)."""
            ex, ey = direction
            base = 3 * bodies
            arm = (ex * -(py - ref[:, bodies, 1]) + ey * (px - ref[:, bodies, 0])) / ell
            return [base, base + 1, base + 2], [np.broadcast_to(ex, arm.shape), np.broadcast_to(ey, arm.shape), arm]

        sx, sy, sr = self.support
        one, zero = np.ones((s, 1)), np.zeros((s, 1))
        for group, direction in ((sx, (one, zero)), (sy, (zero, one))):
            if group.size:
                c, v = motion(body[group], xy[:, group, 0], xy[:, group, 1], direction)
                add(c, v)
        if sr.size:
            add([3 * body[sr] + 2], [np.ones((s, sr.size))])
        na = len(self.axial_a)
        if na:
            a, b = self.axial_a, self.axial_b
            e = axial_e * axial_on[..., None]
            cb, vb = motion(body[b], xy[:, b, 0], xy[:, b, 1], (e[..., 0], e[..., 1]))
            ca, va = motion(body[a], xy[:, a, 0], xy[:, a, 1], (-e[..., 0], -e[..., 1]))
            add(cb + ca, vb + va)
        for group, moving, carrier in ((self.only_b, self.flex_b, self.flex_a), (self.only_a, self.flex_a, self.flex_b)):
            if group.size:
                m, c = moving[group], carrier[group]
                for direction in ((one, zero), (zero, one)):
                    cm, vm = motion(body[m], xy[:, m, 0], xy[:, m, 1], direction)
                    cc, vc = motion(body[c], xy[:, m, 0], xy[:, m, 1], (-direction[0], -direction[1]))
                    add(cm + cc, vm + vc)
        if self.both.size:
            g = self.both
            a, b = self.flex_a[g], self.flex_b[g]
            norm = np.hypot(flex_dx[:, g], flex_dy[:, g])
            ex, ey = flex_dx[:, g] / norm, flex_dy[:, g] / norm
            cb, vb = motion(body[b], xy[:, b, 0], xy[:, b, 1], (ex, ey))
            ca, va = motion(body[a], xy[:, a, 0], xy[:, a, 1], (-ex, -ey))
            add(cb + ca, vb + va)
        R = count[0]
        if not vals:
            return np.zeros((s, 0, self.ncols))
        r = np.concatenate([x.ravel() for x in rows])
        c = self.column[np.concatenate([x.ravel() for x in cols])]
        v = np.concatenate([np.broadcast_to(x, x.shape).ravel() for x in vals])
        p = np.concatenate([np.broadcast_to(np.arange(s)[:, None], x.shape).ravel() for x in vals])
        ok = c >= 0
        flat = np.bincount((p * R + r)[ok] * self.ncols + c[ok], weights=v[ok], minlength=s * R * self.ncols)
        C = flat.reshape(s, R, self.ncols)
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
