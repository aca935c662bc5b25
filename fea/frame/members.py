"""The elements of a frame at P poses, in the deformation form of :mod:`fea.elements`.

Flexural elements (beams that are not part of a chain, then one super-element per chain) carry
a cantilever stiffness k (3x3, global), the released-end projection k_rel, and the natural
fixed-end wrench w0 of their member point loads; axial members (truss, string, spring) carry
their axial stiffness, direction and initial force.
"""

from __future__ import annotations

import numpy as np

from linkfinger.fea import elements as el
from linkfinger.fea.frame.chains import ChainElements, ChainTopology


def _any(x):
    """x.any() through the ufunc, without numpy's Python wrapper."""
    return bool(np.logical_or.reduce(x, axis=None))


def geometry(xy, nodes):
    """Length, cos, sin (P, n_el) of two-node elements at every pose."""
    d = xy[:, nodes[:, 1]] - xy[:, nodes[:, 0]]
    length = np.hypot(d[..., 0], d[..., 1])
    return length, d[..., 0] / length, d[..., 1] / length


class MemberLoads:
    """Member point loads at every pose: local components (P, nl, 3), and what they do to their
    beam in deformation form (per beam, summed over its loads)."""

    def __init__(self, cf, length, cos, sin):
        lb = cf.load_beam
        self.beam, self.at = lb, cf.load_at
        P = length.shape[0]
        c, s = cos[:, lb], sin[:, lb]
        fx, fy, mz = (np.broadcast_to(v, (P, lb.size)) for v in cf.load_components.T)
        is_global = cf.load_is_global
        px = np.where(is_global, c * fx + s * fy, fx)
        py = np.where(is_global, -s * fx + c * fy, fy)
        self.local = np.stack([px, py, mz], axis=-1)           # (P, nl, 3)
        self.global_ = np.stack([c * px - s * py, s * px + c * py, mz], axis=-1)

    def on_beams(self, cf, length, cos, sin, nb):
        """(d_Q (P, nb, 3) global: the cantilever deflection of b that the loads cause with a
        clamped, and (Qx, Qy, moment about a) (P, nb, 3) of the loads)."""
        lb, a = self.beam, self.at
        P = length.shape[0]
        EA, EI, kGA = cf.beam_EA[lb], cf.beam_EI[lb], cf.beam_kGA[lb]
        fa, fv, fvr, fr = el.cantilever_local(EA, EI, kGA, a)
        px, py, mz = self.local[..., 0], self.local[..., 1], self.local[..., 2]
        du, dv, dr = fa * px, fv * py + fvr * mz, fvr * py + fr * mz    # at the load point
        dv = dv + dr * (length[:, lb] - a)                               # carried rigidly to b
        c, s = cos[:, lb], sin[:, lb]
        d_q = np.zeros((P * nb, 3))
        moment = np.zeros((P * nb, 3))
        index = (np.arange(P)[:, None] * nb + lb[None, :]).ravel()
        np.add.at(d_q, index, np.stack([c * du - s * dv, s * du + c * dv, dr], axis=-1).reshape(-1, 3))
        about_a = self.global_.copy()
        about_a[..., 2] = mz + a * py
        np.add.at(moment, index, about_a.reshape(-1, 3))
        return d_q.reshape(P, nb, 3), moment.reshape(P, nb, 3)


class FlexuralElements:
    """Kept beams (first ``n_keep``, in beam order ``keep``) followed by one element per chain."""

    def __init__(self, cf, xy, chains: ChainTopology, beam_geometry=None):
        P, nb = xy.shape[0], len(cf.beam_names)
        self.P = P
        self.length, self.cos, self.sin = L, cos, sin = beam_geometry or geometry(xy, cf.beam_nodes)
        self.loads = MemberLoads(cf, L, cos, sin) if cf.load_beam.size else None
        self.has_loads = self.loads is not None
        self.chains = None
        if chains.count:
            keep = (~chains.in_chain).nonzero()[0]
            Lk, ck, sk = L[:, keep], cos[:, keep], sin[:, keep]
        else:
            keep, Lk, ck, sk = np.arange(nb), L, cos, sin
        self.keep, self.n_keep = keep, keep.size
        parts = []
        if keep.size:
            EA, EI, kGA = cf.beam_EA[keep], cf.beam_EI[keep], cf.beam_kGA[keep]
            parts.append((el.rotate_sym(el.stiffness_local(EA, EI, kGA, Lk), ck, sk), cf.beam_nodes[keep, 0],
                          cf.beam_nodes[keep, 1], Lk * ck, Lk * sk, cf.beam_release[keep]))
        if chains.count:
            self.chains = ce = ChainElements(chains, xy, cf, L, cos, sin)
            parts.append((ce.k, chains.ends[:, 0], chains.ends[:, 1], ce.dx, ce.dy, chains.release))
        if len(parts) == 1:
            k, a, b, dx, dy, release = parts[0]
        elif parts:
            k, dx, dy = (np.concatenate([q[i] for q in parts], axis=1) for i in (0, 3, 4))
            a, b, release = (np.concatenate([q[i] for q in parts]) for i in (1, 2, 5))
        else:
            k, dx, dy = np.zeros((P, 0, 3, 3)), np.zeros((P, 0)), np.zeros((P, 0))
            a, b, release = np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros((0, 2), dtype=bool)
        self.a, self.b, self.k, self.dx, self.dy, self.release = a, b, k, dx, dy, release
        self.k_rel = k
        at_a, at_b = release[:, 0], release[:, 1]
        only_b = (at_b & ~at_a).nonzero()[0]
        if only_b.size or _any(at_a):
            self.k_rel = k_rel = k.copy()
        if only_b.size:         # a release at b alone: the Schur complement on b's rotation
            kb = k[:, only_b]
            k_rel[:, only_b] = kb - kb[..., :, 2:3] * kb[..., 2:3, :] / kb[..., 2:3, 2:3]
        general = at_a.nonzero()[0]
        if general.size:
            k_rel[:, general], kV, S_inv = el.release_projection(k[:, general], dx[:, general], dy[:, general],
                                                                 release[general])
        # member point loads: W_b = k_rel d + w0, and the nodal loads f_eq they amount to
        if self.has_loads:
            nf, nk = a.size, self.n_keep
            self.w0 = np.zeros((P, nf, 3))
            self.load_a = np.zeros((P, nf, 3))
            d_q, moment = self.loads.on_beams(cf, L, cos, sin, nb)
            d_q, moment = d_q[:, keep], moment[:, keep]       # loaded beams are never in a chain
            w0 = -(self.k_rel[:, :nk] @ d_q[..., None])[..., 0]
            r = general[general < nk]
            if r.size:              # a release at a: zero moment there, whatever the loads
                c = np.zeros((P, r.size, 2))
                c[..., 1] = -moment[:, r, 2]
                j = np.searchsorted(general, r)
                w0[:, r] += (kV[:, j] @ (S_inv[:, j] @ c[..., None]))[..., 0]
            self.w0[:, :nk] = w0
            self.load_a[:, :nk] = moment

    def equivalent_loads(self):
        """(P, nf, 6) nodal loads equivalent to the member loads: [load about a + G^T w0, -w0]."""
        f = np.zeros((self.P, self.a.size, 6))
        if self.has_loads:
            w0 = self.w0
            f[..., :3] = self.load_a + w0
            f[..., 2] += -self.dy * w0[..., 0] + self.dx * w0[..., 1]
            f[..., 3:] = -w0
            f[..., 2] *= ~self.release[:, 0]          # zero by construction at a released end
            f[..., 5] *= ~self.release[:, 1]
        return f

    def matrices(self):
        """(P, nf, 6, 6) global element stiffness matrices B^T k_rel B."""
        return el.deformation_matrix(self.k_rel, self.dx, self.dy)

    def wrenches_at(self, poses, ua, ub, loads=True):
        """Wrenches (s, nf, 3) the nodes exert on the elements at a and at b, and d0 = u_b - G u_a,
        for the poses ``poses`` (an index array or a slice).

        ua, ub (s, nf, 3) may be extended precision: the deformation d0 is formed in it (the one
        place where nearly equal numbers are subtracted), the rest in double.  loads=False leaves
        out the member loads (the linear part, for search directions)."""
        loads = loads and self.has_loads
        dx, dy = self.dx[poses], self.dy[poses]
        d = ub - ua
        d[..., 0] += dy * ua[..., 2]
        d[..., 1] -= dx * ua[..., 2]
        d = d.astype(float)
        wb = (self.k_rel[poses] @ d[..., None])[..., 0]
        if loads:
            wb += self.w0[poses]
        wa = -wb
        wa[..., 2] += dy * wb[..., 0] - dx * wb[..., 1]
        if loads:
            wa -= self.load_a[poses]
        return wa, wb, d


class AxialElements:
    """Truss, string, spring and contact members at P poses.

    A contact is a spring whose initial force is k * gap (N = k (elongation + gap)) that the
    active set keeps only while N < 0 (compression), the mirror image of a string."""

    def __init__(self, cf, axial_geometry, contact_gaps=None, spring_preloads=None):
        """contact_gaps: (P, contacts) each contact's gap at each pose, in place of its own ``gap``
        (a contact whose opening depends on the pose: a joint stop); spring_preloads: (P, springs)
        each spring's preload at each pose, in place of its own (a spring stretched by the pose)."""
        self.length, self.e = axial_geometry                  # (P, na), (P, na, 2) unit vectors
        self.k = np.where(np.isnan(cf.axial_EA), cf.axial_k, cf.axial_EA / self.length)
        self.is_string = np.array([kind == "string" for kind in cf.axial_kind], dtype=bool)
        self.is_contact = np.array([kind == "contact" for kind in cf.axial_kind], dtype=bool)
        n0 = cf.axial_n0
        if spring_preloads is not None:  # (P, na): the initial force differs per pose
            n0 = np.broadcast_to(n0, self.length.shape).copy()
            n0[:, np.array([kind == "spring" for kind in cf.axial_kind], dtype=bool)] = spring_preloads
        gap = cf.axial_gap if cf.axial_gap is not None else np.zeros(len(cf.axial_kind))
        if contact_gaps is not None:
            gap = np.broadcast_to(gap, self.length.shape).copy()
            gap[:, self.is_contact] = contact_gaps
        self.preloads = n0  # the strings' pretensions and the springs' preloads (the contacts' gaps not included)
        self.n0 = n0 + np.where(self.is_contact, cf.axial_k * gap, 0.0) if _any(self.is_contact) else n0
        self.a, self.b = cf.axial_nodes[:, 0], cf.axial_nodes[:, 1]
        self.pretensioned = bool(np.any(self.n0))

    def initial(self, poses):
        """The members' initial forces (N0, and k gap for contacts) at ``poses`` (an index or slice)."""
        return self.n0 if self.n0.ndim == 1 else self.n0[poses]

    def matrices(self):
        """(P, na, 4, 4) stiffness in the translations (xa, ya, xb, yb)."""
        block = self.k[..., None, None] * self.e[..., :, None] * self.e[..., None, :]
        out = np.empty(block.shape[:-2] + (4, 4))
        out[..., :2, :2] = out[..., 2:, 2:] = block
        out[..., :2, 2:] = out[..., 2:, :2] = -block
        return out
