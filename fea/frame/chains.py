"""Exact condensation of beam chains in flexibility form.

A chain is a run of beam elements joined end to end at nodes that carry nothing else: two beams,
no support, no load (at any pose), no release there, no member load on either beam.  Geometry and
sections are free: the run may be straight or curved, uniform or stepped, Euler or Timoshenko.

Why it is exact: clamp the chain at its first node a and load its last node b with a wrench W.
Statics gives the wrench at every interior cut, W_j = H_j W (same force, moment moved by the lever
arm), and each element j then deforms by its own cantilever flexibility C_j (fea.elements).
Carried rigidly to b, the deformations add up to d = F W with

    F = sum_j H_j^T C_j H_j,

a sum of positive (semi-)definite terms: nothing cancels, however many elements the chain has.
So the chain IS one element between a and b, with k = F^-1, and after the solve every interior
quantity follows from the same sums: the cut wrenches by statics, the interior displacements as
the rigid motion of a plus the carried deformations of the elements before the node.  The
assembled stiffness of a finely meshed member, by contrast, has a condition number ~ N^4 and its
rigid-body null space broken at round-off (the reason fine meshes lose every digit in peers).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import depth_first_order

from linkfinger.fea import elements as el


def _any(x):
    """x.any() through the ufunc, without numpy's Python wrapper."""
    return bool(np.logical_or.reduce(x, axis=None))


class ChainTopology:
    """Which beams form chains, in traversal order (the same at every pose).

    ``order`` lists the chain beams chain by chain from end a to end b; ``flip[j]`` is True when
    beam ``order[j]`` is traversed from its end node to its start node; ``exit[j]`` is the node
    the traversal reaches at the end of element j (the last one of a chain is b); ``start[c]``
    indexes the first element of chain c in ``order``.
    """

    def __init__(self, n_nodes, beam_nodes, axial_nodes, fixed, loaded_node, loaded_beam, release, enabled):
        nb = len(beam_nodes)
        self._identity = False
        self.in_chain = np.zeros(nb, dtype=bool)
        self.interior = np.zeros(n_nodes, dtype=bool)
        self.count = 0
        self.order = self.flip = self.exit = np.zeros(0, dtype=int)
        self.start = np.zeros(1, dtype=int)
        self.ends = np.zeros((0, 2), dtype=int)
        self.release = np.zeros((0, 2), dtype=bool)
        if not enabled or nb < 2:
            return
        incident = beam_nodes.ravel()
        beam_degree = np.bincount(incident, minlength=n_nodes)
        degree = beam_degree + np.bincount(axial_nodes.ravel(), minlength=n_nodes)
        candidate = (degree == 2) & (beam_degree == 2) & ~fixed.any(axis=1) & ~loaded_node
        start_of, end_of = beam_nodes[:, 0], beam_nodes[:, 1]
        released = release.ravel()
        # the usual layout first: members split into elements numbered along them, element e
        # ending where e + 1 starts; it holds when every candidate node is such a joint
        joint = (end_of[:-1] == start_of[1:]) & candidate[end_of[:-1]]
        if joint.sum() == candidate.sum():
            e = joint.nonzero()[0]
            keep = ~loaded_beam[e] & ~loaded_beam[e + 1] & ~release[e, 1] & ~release[e + 1, 0]
            ba, bb = e[keep], e[keep] + 1
            nodes = end_of[ba]
            if nodes.size == 0:
                return
            self.interior[nodes] = True
            walk, flip = self._ordered(nb, ba, bb)
        else:
            # the two beam incidences of each candidate node, and whether either forbids a chain
            by_node = np.argsort(incident, kind="stable")
            first = np.searchsorted(incident[by_node], np.arange(n_nodes))
            nodes = candidate.nonzero()[0]
            ia, ib = by_node[first[nodes]], by_node[first[nodes] + 1]
            ba, bb = ia // 2, ib // 2
            keep = ~loaded_beam[ba] & ~loaded_beam[bb] & ~released[ia] & ~released[ib] & (ba != bb)
            nodes, ba, bb = nodes[keep], ba[keep], bb[keep]
            if nodes.size == 0:
                return
            self.interior[nodes] = True
            forward = (end_of[ba] == nodes) & (start_of[bb] == nodes)      # ba -> bb, both pointing on
            backward = (end_of[bb] == nodes) & (start_of[ba] == nodes)
            if np.all(forward | backward):
                walk, flip = self._ordered(nb, np.where(forward, ba, bb), np.where(forward, bb, ba))
            else:
                walk, flip = self._walked(nb, nodes, ba, bb, beam_nodes)
        if walk.size == 0:
            self.interior[:] = False
            return
        new_chain = self._new_chain
        self.chain_of = np.cumsum(new_chain) - 1
        first = new_chain.nonzero()[0]
        self.count = first.size
        self.start = np.append(first, walk.size)
        last = self.start[1:] - 1
        self.order, self.flip = walk, flip
        # every beam in chains, in beam order (a frame made of members split into elements):
        # index with a slice, which views instead of copying
        self.sel = slice(None) if walk.size == nb and (self._identity or (
            not _any(flip) and np.all(walk[1:] > walk[:-1]))) else walk
        self.in_chain[walk] = True
        rel_first, rel_last = release[walk[first]], release[walk[last]]
        self.ends = np.empty((first.size, 2), dtype=int)
        self.release = np.empty((first.size, 2), dtype=bool)
        if _any(flip):
            entry = np.where(flip, end_of[walk], start_of[walk])
            self.exit = np.where(flip, start_of[walk], end_of[walk])
            self.release[:, 0] = np.where(flip[first], rel_first[:, 1], rel_first[:, 0])
            self.release[:, 1] = np.where(flip[last], rel_last[:, 0], rel_last[:, 1])
        else:
            entry, self.exit = start_of[walk], end_of[walk]
            self.release[:, 0], self.release[:, 1] = rel_first[:, 0], rel_last[:, 1]
        self.ends[:, 0], self.ends[:, 1] = entry[first], self.exit[last]
        is_last = np.zeros(walk.size, dtype=bool)
        is_last[last] = True
        self.interior_position = (~is_last).nonzero()[0]
        self.interior_nodes = self.exit[self.interior_position]
        if self.interior_nodes.size != nodes.size:
            # rings (no end) were left out of the walk: their nodes are not interior after all
            self.interior[:] = False
            self.interior[self.interior_nodes] = True

    def _ordered(self, nb, pred_beam, succ_beam):
        """Chains whose elements all point the same way along the chain (the usual case: a member
        split into elements start to end): rank every element by pointer jumping, O(log length);
        elements also numbered along their chains need no ranking at all."""
        member = np.zeros(nb, dtype=bool)
        member[pred_beam] = member[succ_beam] = True
        if np.array_equal(succ_beam, pred_beam + 1):
            linked = np.zeros(nb, dtype=bool)               # has a predecessor in its chain
            linked[succ_beam] = True
            walk = member.nonzero()[0]
            self._new_chain = ~linked[walk]
            self._identity = True           # ascending beam order, none reversed
            return walk, np.zeros(walk.size, dtype=bool)
        pred = np.full(nb, -1)
        pred[succ_beam] = pred_beam
        beams = member.nonzero()[0]
        head = np.where(pred[beams] < 0, beams, pred[beams])
        jump = pred[beams].copy()
        rank = (jump >= 0).astype(int)
        position = np.full(nb, -1)
        position[beams] = np.arange(beams.size)
        for _ in range(int(np.ceil(np.log2(max(beams.size, 2)))) + 1):
            going = jump >= 0
            if not going.any():
                break
            j = position[jump[going]]
            rank[going] += rank[j]
            head[going] = head[j]
            jump[going] = jump[j]
        open_ = jump < 0                                     # rings never reach a head
        beams, head, rank = beams[open_], head[open_], rank[open_]
        order = np.lexsort((rank, head))
        walk = beams[order]
        self._new_chain = rank[order] == 0
        return walk, np.zeros(walk.size, dtype=bool)

    def _walked(self, nb, nodes, ba, bb, beam_nodes):
        """Chains of any element orientation: a depth-first walk from one end beam of every path
        (a beam with one link) lists each path in order; rings have no end beam and are left out."""
        links = np.bincount(np.concatenate([ba, bb]), minlength=nb)
        ends = (links == 1).nonzero()[0]
        source = nb
        rows = np.concatenate([ba, np.full(ends.size, source)])
        cols = np.concatenate([bb, ends])
        graph = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(nb + 1, nb + 1))
        walk, pred = depth_first_order(graph, source, directed=False, return_predecessors=True)
        walk = walk[1:]
        # both end beams of a path hang from the source, but the walk enters each path once and
        # never revisits a beam: a new chain starts where the walk leaves the source again
        self._new_chain = pred[walk] == source
        entry = np.full(nb, -1)
        went = pred[bb] == ba                                # the walk went ba -> bb through that node
        entry[np.where(went, bb, ba)] = nodes
        exit_ = np.full(nb, -1)
        exit_[np.where(went, ba, bb)] = nodes
        start_node = beam_nodes[walk, 0]
        e_entry, e_exit = entry[walk], exit_[walk]
        # the first element of a chain enters at its node that is not its exit
        first = self._new_chain
        e_entry = np.where(first, np.where(start_node == e_exit, beam_nodes[walk, 1], start_node), e_entry)
        return walk, e_entry != start_node


class ChainElements:
    """The chains of a :class:`ChainTopology` at P poses: one cantilever flexibility each."""

    def __init__(self, topo: ChainTopology, xy, cf, length, cos, sin):
        """cf: the compiled frame (beam properties); length, cos, sin (P, nb) of every beam."""
        self.topo = topo
        order = topo.sel
        q = xy[:, topo.exit]                                  # (P, nce, 2) traversal end of each element
        a = xy[:, topo.ends[:, 0]]
        b = xy[:, topo.ends[:, 1]]
        self.dx, self.dy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
        chain = topo.chain_of
        h = b[:, chain] - q                                   # lever arm from each element end to b
        terms = el.cantilever_local(cf.beam_EA[order], cf.beam_EI[order], cf.beam_kGA[order], length[:, order])
        sign = np.where(topo.flip, -1.0, 1.0)
        self.C = el.rotate_sym(terms, sign * cos[:, order], sign * sin[:, order])   # traversal axes
        self.h = h
        self.q_rel = q - a[:, chain]                          # element ends relative to a
        carried = el.transport_flexibility(self.C, h[..., 0], h[..., 1])
        self.F = np.add.reduceat(carried, topo.start[:-1], axis=1)   # (P, count, 3, 3)
        self.k = el.inverse_sym3(self.F)

    def recover(self, u, W, d0):
        """Interior node displacements (written into u (P, n, 3)) and the wrenches at both ends of
        every chain element (global), from the chain-end wrench W (P, count, 3) the node b exerts
        on the chain and d0 = u_b - G u_a formed with the node rotations."""
        topo = self.topo
        chain, first = topo.chain_of, topo.start[:-1]
        ua = u[:, topo.ends[:, 0]]
        if _any(topo.release[:, 0]):
            # a released end: the chain's own end rotation follows from d = F W (its other parts
            # are the nodes' displacements): d - d0 = -beta g, g = (-dy, dx, 1)
            delta = (self.F @ W[..., None])[..., 0] - d0
            g2 = self.dx**2 + self.dy**2
            turn = delta[..., 0] * self.dy - delta[..., 1] * self.dx
            ua[..., 2] += np.divide(turn, g2, out=np.zeros_like(turn), where=topo.release[:, 0] & (g2 > 0))
        cut = W[:, chain]                                     # the wrench at each element end
        cut[..., 2] += self.h[..., 0] * cut[..., 1] - self.h[..., 1] * cut[..., 0]
        step = (self.C @ cut[..., None])[..., 0]              # element deformations, carried to a:
        x, y = self.q_rel[..., 0], self.q_rel[..., 1]
        step[..., 0] += step[..., 2] * y
        step[..., 1] -= step[..., 2] * x
        total = step.cumsum(axis=1)
        if first.size > 1:                                    # restart the running sums per chain
            offset = np.zeros((total.shape[0], first.size, 3))
            offset[:, 1:] = total[:, first[1:] - 1]
            total -= offset[:, chain]
        moved = ua[:, chain] + total                          # rigid motion of a + deformations
        moved[..., 0] -= y * moved[..., 2]
        moved[..., 1] += x * moved[..., 2]
        u[:, topo.interior_nodes] = moved[:, topo.interior_position]
        # element end wrenches: the traversal start carries minus the previous cut's wrench
        prev = np.empty_like(cut)
        prev[:, 1:] = cut[:, :-1]
        prev[:, first] = el.wrench_at(W, self.dx, self.dy)
        return -prev, cut
