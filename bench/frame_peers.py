"""Peer frame solvers (PyNite, anaStruct, OpenSeesPy) run on the same linear model as ``fea``.

BENCH-ONLY: none of these is a runtime dependency (OpenSeesPy's licence allows research and
education use only).  A :class:`LinearModel` is the linear problem a solved ``fea.Frame`` amounts
to: strings that are taut in our solution become axial members of stiffness EA/L, rubber springs
become axial members of stiffness k, and every pretension/preload becomes a pair of equal and
opposite nodal forces along its member.  Beams are Euler-Bernoulli (what all three peers use).

Each peer adapter builds its own model from a LinearModel, solves it and returns the (ux, uy)
displacements of the requested nodes; building is part of what is timed.
"""

from __future__ import annotations

import ctypes
import importlib.util
import math
import os
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from linkfinger.fea import Frame
from linkfinger.fea.solver import solve

DOFS = ("x", "y", "rz")


@dataclass
class LinearModel:
    names: list[str]
    xy: np.ndarray            # (n, 2) mm
    fixed: np.ndarray         # (n, 3) bool: x, y, rz
    force: np.ndarray         # (n, 3) fx, fy, mz incl. the pretension/preload pairs
    beam_nodes: np.ndarray    # (nb, 2) int
    beam_E: np.ndarray        # MPa
    beam_A: np.ndarray        # mm^2
    beam_I: np.ndarray        # mm^4
    beam_release: np.ndarray  # (nb, 2) bool: moment release at start, end
    axial_nodes: np.ndarray   # (na, 2) int
    axial_k: np.ndarray       # N/mm (EA/L of a string, k of a spring)
    dropped: list[str] = field(default_factory=list)   # slack strings left out

    @property
    def index(self) -> dict[str, int]:
        return {name: i for i, name in enumerate(self.names)}

    @property
    def has_beam(self) -> np.ndarray:
        """Nodes some beam holds in rotation (others get rz restrained in the peers)."""
        held = np.zeros(len(self.names), dtype=bool)
        held[self.beam_nodes.ravel()] = True
        return held

    def axial_length(self) -> np.ndarray:
        d = self.xy[self.axial_nodes[:, 1]] - self.xy[self.axial_nodes[:, 0]]
        return np.hypot(d[:, 0], d[:, 1])

    @property
    def dof(self) -> int:
        return int((~self.fixed).sum())


def linear_model(frame: Frame, slack=()) -> LinearModel:
    """The linear problem of ``frame`` with the strings named in ``slack`` left out."""
    if frame.member_loads:
        raise NotImplementedError("member loads are not translated to the peers; use nodal loads")
    names = list(frame.nodes)
    index = {name: i for i, name in enumerate(names)}
    xy = np.array([[n.x, n.y] for n in frame.nodes.values()], dtype=float)
    fixed = np.array([[d in n.fixed for d in DOFS] for n in frame.nodes.values()], dtype=bool)
    force = np.zeros((len(names), 3))
    for load in frame.nodal_loads:
        force[index[load.node]] += (load.fx, load.fy, load.mz)
    beams, axial_nodes, axial_k, dropped = [], [], [], []
    for m in frame.members.values():
        i, j = index[m.start], index[m.end]
        if m.kind == "beam":
            beams.append((i, j, m.material.E, m.section.A, m.section.I, "start" in m.release, "end" in m.release))
            continue
        if m.kind == "string" and m.name in slack:
            dropped.append(m.name)
            continue
        d = xy[j] - xy[i]
        length = math.hypot(*d)
        k = m.stiffness if m.kind == "spring" else m.material.E * m.section.A / length
        axial_nodes.append((i, j))
        axial_k.append(k)
        pull = m.initial_force * d / length   # an initial tension pulls the two ends together
        force[i, :2] += pull
        force[j, :2] -= pull
    b = np.array(beams, dtype=float).reshape(-1, 7)
    return LinearModel(
        names=names, xy=xy, fixed=fixed, force=force,
        beam_nodes=b[:, :2].astype(int), beam_E=b[:, 2], beam_A=b[:, 3], beam_I=b[:, 4],
        beam_release=b[:, 5:7].astype(bool),
        axial_nodes=np.array(axial_nodes, dtype=int).reshape(-1, 2), axial_k=np.array(axial_k, dtype=float),
        dropped=dropped)


def euler_copy(frame: Frame) -> Frame:
    """The same frame (nodes, members, loads) with every beam Euler-Bernoulli."""
    copy = Frame(theory="euler")
    for n in frame.nodes.values():
        copy.add_node(n.name, n.x, n.y, fix=n.fixed)
    for m in frame.members.values():
        if m.kind == "beam":
            copy.add_beam(m.name, m.start, m.end, m.section, m.material, release=m.release, theory="euler")
        elif m.kind == "truss":
            copy.add_truss(m.name, m.start, m.end, m.section, m.material)
        elif m.kind == "string":
            copy.add_string(m.name, m.start, m.end, m.section, m.material, pretension=m.initial_force)
        else:
            copy.add_spring(m.name, m.start, m.end, m.stiffness, preload=m.initial_force)
    for q in frame.nodal_loads:
        copy.add_nodal_load(q.node, fx=q.fx, fy=q.fy, mz=q.mz)
    for q in frame.member_loads:
        copy.add_member_load(q.element, q.at, fx=q.fx, fy=q.fy, mz=q.mz, axes=q.axes)
    return copy


def solve_ours_linear(model: LinearModel, nodes) -> dict:
    """Our solver on the LinearModel itself (axial members as trusses): a translation check."""
    frame = Frame(theory="euler")
    for name, (x, y), fix in zip(model.names, model.xy, model.fixed):
        frame.add_node(name, x, y, fix=[d for d, f in zip(DOFS, fix) if f])
    for e, ((i, j), E, A, I, rel) in enumerate(zip(model.beam_nodes, model.beam_E, model.beam_A, model.beam_I,
                                                   model.beam_release)):
        frame.add_beam(f"b{e}", model.names[i], model.names[j], SimpleNamespace(A=A, I=I), SimpleNamespace(E=E, G=E),
                       release=[r for r, f in zip(("start", "end"), rel) if f])
    for e, ((i, j), k, L) in enumerate(zip(model.axial_nodes, model.axial_k, model.axial_length())):
        stiff = SimpleNamespace(E=k * L, G=k * L)   # A = 1 mm^2, so EA/L = k
        frame.add_truss(f"t{e}", model.names[i], model.names[j], SimpleNamespace(A=1.0), stiff)
    for name, f in zip(model.names, model.force):
        if f.any():
            frame.add_nodal_load(name, *f)
    result = solve(frame)
    return {n: (result.displacement(n).ux, result.displacement(n).uy) for n in nodes}


# ---------------------------------------------------------------------------------------------
# PyNite (3D, Euler-Bernoulli): out-of-plane DOFs restrained at every node, Iy = Iz
# ---------------------------------------------------------------------------------------------
def solve_pynite(model: LinearModel, nodes) -> dict:
    from Pynite import FEModel3D

    peer = FEModel3D()
    held_rz = model.fixed[:, 2] | ~model.has_beam
    for name, (x, y), fix, rz in zip(model.names, model.xy, model.fixed, held_rz):
        peer.add_node(name, x, y, 0.0)
        peer.def_support(name, bool(fix[0]), bool(fix[1]), True, True, True, bool(rz))
    materials, sections = {}, {}
    for e, ((i, j), E, A, I, (rel_i, rel_j)) in enumerate(zip(model.beam_nodes, model.beam_E, model.beam_A,
                                                              model.beam_I, model.beam_release)):
        if E not in materials:
            materials[E] = peer.add_material(f"m{len(materials)}", E, E / 2.6, 0.3, 0.0)
        if (A, I) not in sections:
            sections[A, I] = peer.add_section(f"s{len(sections)}", A, I, I, 2.0 * I)
        name = peer.add_member(f"b{e}", model.names[i], model.names[j], materials[E], sections[A, I])
        if rel_i or rel_j:
            peer.def_releases(name, Rzi=bool(rel_i), Rzj=bool(rel_j))
    for e, ((i, j), k) in enumerate(zip(model.axial_nodes, model.axial_k)):
        peer.add_spring(f"t{e}", model.names[i], model.names[j], k)
    for name, f in zip(model.names, model.force):
        for direction, value in zip(("FX", "FY", "MZ"), f):
            if value:
                peer.add_node_load(name, direction, float(value))
    # the default stability check raises a false "singular" error on fine meshes (pitfalls)
    peer.analyze_linear(check_stability=False)
    return {n: (peer.nodes[n].DX["Combo 1"], peer.nodes[n].DY["Combo 1"]) for n in nodes}


# ---------------------------------------------------------------------------------------------
# anaStruct (2D, Euler-Bernoulli, dense solve)
# ---------------------------------------------------------------------------------------------
def solve_anastruct(model: LinearModel, nodes) -> dict:
    from anastruct import SystemElements

    ss = SystemElements()   # its default flips Fy internally; checked on a cantilever
    node_id = {}

    def record(element_id, i, j):
        element = ss.element_map[element_id]
        node_id[i], node_id[j] = element.node_id1, element.node_id2

    for (i, j), E, A, I, (rel_i, rel_j) in zip(model.beam_nodes, model.beam_E, model.beam_A, model.beam_I,
                                               model.beam_release):
        # a hinge here is anaStruct's spring = 0; its known bug (pitfalls) is left visible
        spring = {**({1: 0} if rel_i else {}), **({2: 0} if rel_j else {})}
        record(ss.add_element([model.xy[i].tolist(), model.xy[j].tolist()], EA=E * A, EI=E * I,
                              spring=spring or None), i, j)
    for (i, j), k, L in zip(model.axial_nodes, model.axial_k, model.axial_length()):
        record(ss.add_truss_element([model.xy[i].tolist(), model.xy[j].tolist()], EA=k * L), i, j)
    for i, fix in enumerate(model.fixed):
        if fix.all():
            ss.add_support_fixed(node_id[i])
        elif fix[0] and fix[1] and not fix[2]:
            ss.add_support_hinged(node_id[i])
        elif fix.any():
            raise NotImplementedError(f"anaStruct adapter: support {fix.tolist()} of node '{model.names[i]}'")
    for i, f in enumerate(model.force):
        if f[0] or f[1]:
            ss.point_load(node_id[i], Fx=float(f[0]), Fy=float(f[1]))
        if f[2]:
            ss.moment_load(node_id[i], Tz=float(f[2]))
    ss.solve()
    index = model.index
    out = {}
    for n in nodes:
        d = ss.get_node_displacements(node_id[index[n]])
        out[n] = (d["ux"], d["uy"])
    return out


# ---------------------------------------------------------------------------------------------
# OpenSeesPy (2D, elasticBeamColumn, truss; releases as pins made with equalDOF)
# ---------------------------------------------------------------------------------------------
def _opensees():
    """Import OpenSeesPy; without LD_LIBRARY_PATH its bundled BLAS/LAPACK are preloaded first."""
    spec = importlib.util.find_spec("openseespylinux")
    if spec is not None and spec.origin:
        lib = os.path.join(os.path.dirname(spec.origin), "lib")
        for name in ("libquadmath.so.0", "libgfortran.so.4", "libgomp.so.1", "libblas.so.3", "liblapack.so.3"):
            path = os.path.join(lib, name)
            if os.path.exists(path):
                ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
    import openseespy.opensees as ops

    return ops


def solve_opensees(model: LinearModel, nodes) -> dict:
    ops = _opensees()
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    n = len(model.names)
    held_rz = model.fixed[:, 2] | ~model.has_beam
    for i, (x, y) in enumerate(model.xy):
        ops.node(i + 1, float(x), float(y))
        fix = (int(model.fixed[i, 0]), int(model.fixed[i, 1]), int(held_rz[i]))
        if any(fix):
            ops.fix(i + 1, *fix)
    ops.geomTransf("Linear", 1)
    extra = n
    for e, ((i, j), E, A, I, release) in enumerate(zip(model.beam_nodes, model.beam_E, model.beam_A, model.beam_I,
                                                      model.beam_release)):
        tags = [int(i) + 1, int(j) + 1]
        for end in (0, 1):
            if release[end]:   # a pin: own node, translations tied to the joint, rotation free
                extra += 1
                master = tags[end]
                ops.node(extra, *map(float, model.xy[master - 1]))
                ops.equalDOF(master, extra, 1, 2)
                tags[end] = extra
        ops.element("elasticBeamColumn", e + 1, *tags, float(A), float(E), float(I), 1)
    nb = len(model.beam_nodes)
    for e, ((i, j), k, L) in enumerate(zip(model.axial_nodes, model.axial_k, model.axial_length())):
        ops.uniaxialMaterial("Elastic", e + 1, float(k * L))
        ops.element("truss", nb + e + 1, int(i) + 1, int(j) + 1, 1.0, e + 1)
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    for i, f in enumerate(model.force):
        if f.any():
            ops.load(i + 1, *map(float, f))
    ops.constraints("Transformation")
    ops.numberer("RCM")
    ops.system("UmfPack")
    ops.algorithm("Linear")
    ops.integrator("LoadControl", 1.0)
    ops.analysis("Static")
    if ops.analyze(1) != 0:
        raise RuntimeError("OpenSeesPy analyze failed")
    index = model.index
    return {name: (ops.nodeDisp(index[name] + 1, 1), ops.nodeDisp(index[name] + 1, 2)) for name in nodes}


PEERS = {"PyNite": ("Pynite", solve_pynite), "anaStruct": ("anastruct", solve_anastruct),
         "OpenSeesPy": ("openseespy", solve_opensees)}


def availability() -> dict[str, str | None]:
    """Peer name -> None if it imports, else why not ("not installed" or the import error)."""
    status = {}
    for name, (module, _) in PEERS.items():
        if importlib.util.find_spec(module) is None:
            status[name] = "not installed"
            continue
        try:
            _opensees() if name == "OpenSeesPy" else __import__(module)
            status[name] = None
        except Exception as exc:   # a broken install is reported in the table, not fatal
            status[name] = f"import failed: {str(exc).splitlines()[0][:60]}"
    return status
