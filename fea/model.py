"""A 2D frame as data: nodes, members, supports and loads; ``fea.solve(frame)`` solves it.

Units: mm, N, MPa.  Each node has three DOFs (ux, uy, rz).  Member kinds:

* beam   - Timoshenko (default) or Euler-Bernoulli; optional moment release at "start"/"end";
* truss  - axial only, EA/L;
* string - tension only, EA/L, optional pretension N0 (N = N0 + EA/L * elongation when taut);
* spring - axial spring of stiffness k with preload P0 (force = P0 + k * elongation).

Sections are duck-typed: ``A`` (mm^2), ``I`` (mm^4) and optionally ``kappa`` (shear correction,
default 5/6).  Materials: ``E`` (MPa) and ``G`` or ``nu``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from linkfinger.fea.errors import FrameInputError

DOF_NAMES = ("x", "y", "rz")
THEORIES = ("timoshenko", "euler")
RELEASE_ENDS = ("start", "end")
DEFAULT_KAPPA = 5.0 / 6.0


def _number(what: str, value, *, positive=False, nonnegative=False) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise FrameInputError(f"{what} = {value!r} is not a number") from None
    if not math.isfinite(number):
        raise FrameInputError(f"{what} = {value!r} must be finite")
    if positive and number <= 0:
        raise FrameInputError(f"{what} = {number:g} must be > 0")
    if nonnegative and number < 0:
        raise FrameInputError(f"{what} = {number:g} must be >= 0")
    return number


def _name(what: str, value) -> str:
    if not isinstance(value, str) or not value:
        raise FrameInputError(f"{what} = {value!r} must be a non-empty string")
    return value


def section_properties(section, owner: str) -> tuple[float, float, float]:
    """(A, I, kappa) read from a duck-typed section, validated."""
    for attribute in ("A", "I"):
        if not hasattr(section, attribute):
            raise FrameInputError(f"section of '{owner}' has no attribute '{attribute}' (need A, I)")
    area = _number(f"section.A of '{owner}'", section.A, positive=True)
    inertia = _number(f"section.I of '{owner}'", section.I, positive=True)
    kappa = getattr(section, "kappa", None)
    if kappa is None and getattr(section, "shear_area", None) is not None:
        kappa = float(section.shear_area) / area
    kappa = DEFAULT_KAPPA if kappa is None else _number(f"section.kappa of '{owner}'", kappa, positive=True)
    return area, inertia, kappa


def material_moduli(material, owner: str) -> tuple[float, float]:
    """(E, G) read from a duck-typed material, validated."""
    if not hasattr(material, "E"):
        raise FrameInputError(f"material of '{owner}' has no attribute 'E'")
    modulus = _number(f"material.E of '{owner}'", material.E, positive=True)
    shear = getattr(material, "G", None)
    if shear is None:
        nu = _number(f"material.nu of '{owner}'", getattr(material, "nu", None))
        if not -1.0 < nu < 0.5:
            raise FrameInputError(f"material.nu of '{owner}' = {nu:g} must be in (-1, 0.5)")
        shear = modulus / (2.0 * (1.0 + nu))
    return modulus, _number(f"material.G of '{owner}'", shear, positive=True)


@dataclass(frozen=True)
class Node:
    name: str
    x: float
    y: float
    fixed: tuple[str, ...] = ()


@dataclass(frozen=True)
class Member:
    """One two-node element; ``kind`` is beam|truss|string|spring (unused fields stay default)."""

    name: str
    kind: str
    start: str
    end: str
    section: object = None
    material: object = None
    release: tuple[str, ...] = ()
    theory: str | None = None
    stiffness: float = 0.0
    initial_force: float = 0.0


@dataclass(frozen=True)
class NodalLoad:
    node: str
    fx: float
    fy: float
    mz: float


@dataclass(frozen=True)
class MemberLoad:
    """Point load on a beam at distance ``at`` (mm) from its start node; fx, fy in ``axes``."""

    element: str
    at: float
    fx: float
    fy: float
    mz: float
    axes: str = "global"


@dataclass
class Frame:
    """Builder for a 2D frame.  ``theory`` is the default beam theory ("timoshenko"|"euler")."""

    theory: str = "timoshenko"
    nodes: dict[str, Node] = field(default_factory=dict)
    members: dict[str, Member] = field(default_factory=dict)
    nodal_loads: list[NodalLoad] = field(default_factory=list)
    member_loads: list[MemberLoad] = field(default_factory=list)
    _validated: set = field(default_factory=set, repr=False, compare=False)

    def __post_init__(self):
        if self.theory not in THEORIES:
            raise FrameInputError(f"theory = {self.theory!r} must be one of {THEORIES}")

    # ---- nodes and supports -------------------------------------------------------------
    def add_node(self, name: str, x: float, y: float, fix=()) -> Node:
        name = _name("node name", name)
        if name in self.nodes:
            raise FrameInputError(f"node name '{name}' is already used")
        node = Node(name, _number(f"x of node '{name}'", x), _number(f"y of node '{name}'", y))
        self.nodes[name] = node
        if fix:
            self.fix(name, *([fix] if isinstance(fix, str) else fix))
        return self.nodes[name]

    def fix(self, node: str, *dofs: str) -> None:
        """Restrain DOFs ("x", "y", "rz") of a node; no DOFs given means all three."""
        current = self._node(node, "support")
        dofs = dofs or DOF_NAMES
        for dof in dofs:
            if dof not in DOF_NAMES:
                raise FrameInputError(f"fixed DOF {dof!r} of node '{node}' must be one of {DOF_NAMES}")
        fixed = tuple(d for d in DOF_NAMES if d in dofs or d in current.fixed)
        self.nodes[node] = Node(current.name, current.x, current.y, fixed)

    # ---- members ------------------------------------------------------------------------
    def add_beam(self, name, start, end, section, material, release=(), theory=None) -> Member:
        release = (release,) if isinstance(release, str) else tuple(release)
        for end_name in release:
            if end_name not in RELEASE_ENDS:
                raise FrameInputError(f"release {end_name!r} of '{name}' must be one of {RELEASE_ENDS}")
        if theory is not None and theory not in THEORIES:
            raise FrameInputError(f"theory = {theory!r} of '{name}' must be one of {THEORIES}")
        self._validate_beam_data(section, material, name)
        return self._add(Member(name, "beam", start, end, section, material, tuple(sorted(set(release))), theory))

    def add_truss(self, name, start, end, section, material) -> Member:
        self._area(section, name)
        material_moduli(material, name)
        return self._add(Member(name, "truss", start, end, section, material))

    def add_string(self, name, start, end, section, material, pretension=0.0) -> Member:
        self._area(section, name)
        material_moduli(material, name)
        n0 = _number(f"pretension of string '{name}'", pretension, nonnegative=True)
        return self._add(Member(name, "string", start, end, section, material, initial_force=n0))

    def add_spring(self, name, start, end, k, preload=0.0) -> Member:
        k = _number(f"k of spring '{name}'", k, nonnegative=True)
        p0 = _number(f"preload of spring '{name}'", preload)
        return self._add(Member(name, "spring", start, end, stiffness=k, initial_force=p0))

    def add_beam_chain(self, name, start, end, segments, section, material, theory=None) -> list[str]:
        """A straight beam from ``start`` to ``end`` split into ``segments`` equal elements.

        Interior nodes are named ``f"{name}#{i}"`` and elements ``f"{name}.{i}"``.
        """
        if not isinstance(segments, int) or segments < 1:
            raise FrameInputError(f"segments of '{name}' = {segments!r} must be an integer >= 1")
        a, b = self._node(start, name), self._node(end, name)
        if theory is not None and theory not in THEORIES:
            raise FrameInputError(f"theory = {theory!r} of '{name}' must be one of {THEORIES}")
        self._validate_beam_data(section, material, name)
        if math.hypot(b.x - a.x, b.y - a.y) <= 1e-12 * max(1.0, abs(a.x), abs(a.y)):
            raise FrameInputError(f"beam chain '{name}' has zero length (nodes '{start}' and '{end}' coincide)")
        t = np.linspace(0.0, 1.0, segments + 1)
        xs, ys = (a.x + t * (b.x - a.x)).tolist(), (a.y + t * (b.y - a.y)).tolist()
        node_names = [start] + [f"{name}#{i}" for i in range(1, segments)] + [end]
        element_names = [f"{name}.{i}" for i in range(segments)]
        clash = set(node_names[1:-1]) & self.nodes.keys() or set(element_names) & self.members.keys()
        if clash:
            raise FrameInputError(f"beam chain '{name}' would reuse the name '{sorted(clash)[0]}'")
        # bulk insertion: one validation for the whole chain instead of one per element
        self.nodes.update((node_names[i], Node(node_names[i], xs[i], ys[i])) for i in range(1, segments))
        self.members.update(
            (element_names[i], Member(element_names[i], "beam", node_names[i], node_names[i + 1], section, material,
                                      (), theory)) for i in range(segments))
        return element_names

    # ---- loads --------------------------------------------------------------------------
    def add_nodal_load(self, node: str, fx=0.0, fy=0.0, mz=0.0) -> NodalLoad:
        self._node(node, "nodal load")
        load = NodalLoad(node, *(_number(f"{c} of load on node '{node}'", v) for c, v in
                                 (("fx", fx), ("fy", fy), ("mz", mz))))
        self.nodal_loads.append(load)
        return load

    def add_member_load(self, element: str, at: float, fx=0.0, fy=0.0, mz=0.0, axes="global") -> MemberLoad:
        """Point load on beam ``element`` at ``at`` mm from its start (0 <= at <= length)."""
        member = self.members.get(element)
        if member is None:
            raise FrameInputError(f"member load refers to unknown element '{element}'")
        if member.kind != "beam":
            raise FrameInputError(f"member load on '{element}' needs a beam, not a {member.kind}")
        if axes not in ("global", "local"):
            raise FrameInputError(f"axes = {axes!r} of load on '{element}' must be 'global' or 'local'")
        length = self.length(element)
        position = _number(f"at of load on '{element}'", at)
        if not 0.0 <= position <= length:
            raise FrameInputError(f"at = {position:g} of load on '{element}' must be in [0, {length:g}] mm")
        load = MemberLoad(element, position, *(_number(f"{c} of load on '{element}'", v) for c, v in
                                                (("fx", fx), ("fy", fy), ("mz", mz))), axes)
        self.member_loads.append(load)
        return load

    # ---- queries ------------------------------------------------------------------------
    def length(self, element: str) -> float:
        member = self.members[element]
        a, b = self.nodes[member.start], self.nodes[member.end]
        return math.hypot(b.x - a.x, b.y - a.y)

    def compile(self) -> CompiledFrame:
        """The frame as numpy arrays (what the solver works on)."""
        return CompiledFrame.from_frame(self)

    # ---- helpers ------------------------------------------------------------------------
    def _validate_beam_data(self, section, material, owner):
        key = (id(section), id(material))
        if key not in self._validated:   # a chain of 10^5 elements shares one section object
            section_properties(section, owner)
            material_moduli(material, owner)
            self._validated.add(key)

    def _node(self, name, user) -> Node:
        node = self.nodes.get(name)
        if node is None:
            raise FrameInputError(f"{user} refers to unknown node '{name}'")
        return node

    @staticmethod
    def _area(section, owner):
        if not hasattr(section, "A"):
            raise FrameInputError(f"section of '{owner}' has no attribute 'A'")
        return _number(f"section.A of '{owner}'", section.A, positive=True)

    def _add(self, member: Member) -> Member:
        _name("element name", member.name)
        if member.name in self.members:
            raise FrameInputError(f"element name '{member.name}' is already used")
        a, b = self._node(member.start, f"element '{member.name}'"), self._node(member.end, f"element '{member.name}'")
        if math.hypot(b.x - a.x, b.y - a.y) <= 1e-12 * max(1.0, abs(a.x), abs(a.y)):
            raise FrameInputError(f"element '{member.name}' has zero length (nodes '{a.name}' and '{b.name}' coincide)")
        self.members[member.name] = member
        return member


@dataclass
class CompiledFrame:
    """Array form of a :class:`Frame`; node and member order follow insertion order."""

    node_names: list[str]
    xy: np.ndarray              # (n, 2)
    fixed: np.ndarray           # (n, 3) bool
    nodal_force: np.ndarray     # (n, 3) fx, fy, mz
    beam_names: list[str]
    beam_nodes: np.ndarray      # (nb, 2) int
    beam_EA: np.ndarray
    beam_EI: np.ndarray
    beam_kGA: np.ndarray        # inf for Euler-Bernoulli members
    beam_release: np.ndarray    # (nb, 2) bool: start, end
    axial_names: list[str]
    axial_kind: list[str]
    axial_nodes: np.ndarray     # (na, 2) int
    axial_k: np.ndarray         # EA/L or spring k (at the frame's own geometry)
    axial_n0: np.ndarray        # pretension / preload
    load_beam: np.ndarray       # (nl,) beam index of each member point load
    load_at: np.ndarray
    load_local: np.ndarray      # (nl, 3) px, py, mz in the beam's local axes (own geometry)
    axial_EA: np.ndarray = None     # (na,) EA of trusses and strings, NaN for springs
    load_components: np.ndarray = None  # (nl, 3) fx, fy, mz as given (in ``load_is_global`` axes)
    load_is_global: np.ndarray = None   # (nl,) bool: fx, fy in global axes (else local)

    @staticmethod
    def geometry(xy, nodes):
        d = xy[nodes[:, 1]] - xy[nodes[:, 0]]
        length = np.hypot(d[:, 0], d[:, 1])
        return length, d[:, 0] / length, d[:, 1] / length

    @classmethod
    def from_frame(cls, frame: Frame) -> CompiledFrame:
        names = list(frame.nodes)
        index = {name: i for i, name in enumerate(names)}
        nodes = list(frame.nodes.values())
        xy = np.array([[n.x, n.y] for n in nodes], dtype=float).reshape(-1, 2)
        fixed = np.zeros((len(nodes), 3), dtype=bool)
        for i in (i for i, n in enumerate(nodes) if n.fixed):
            fixed[i] = [d in nodes[i].fixed for d in DOF_NAMES]
        force = np.zeros((len(names), 3))
        for load in frame.nodal_loads:
            force[index[load.node]] += (load.fx, load.fy, load.mz)

        beams = [m for m in frame.members.values() if m.kind == "beam"]
        axial = [m for m in frame.members.values() if m.kind != "beam"]
        beam_index = {m.name: i for i, m in enumerate(beams)}

        cache = {}

        def props(m):
            key = (id(m.section), id(m.material), m.theory or frame.theory)
            if key not in cache:   # members usually share a handful of section objects
                area, inertia, kappa = section_properties(m.section, m.name)
                modulus, shear = material_moduli(m.material, m.name)
                euler = key[2] == "euler"
                cache[key] = (modulus * area, modulus * inertia, math.inf if euler else kappa * shear * area)
            return cache[key]

        beam_props = np.array([props(m) for m in beams], dtype=float).reshape(-1, 3)
        beam_nodes = np.array([(index[m.start], index[m.end]) for m in beams], dtype=int).reshape(-1, 2)
        axial_nodes = np.array([[index[m.start], index[m.end]] for m in axial], dtype=int).reshape(-1, 2)
        axial_length, _, _ = cls.geometry(xy, axial_nodes)

        axial_EA = np.array([math.nan if m.kind == "spring" else
                             material_moduli(m.material, m.name)[0] * cls._area(m.section, m.name) for m in axial],
                            dtype=float)
        axial_spring = np.array([m.stiffness for m in axial], dtype=float)

        beam_length, cos, sin = cls.geometry(xy, beam_nodes)
        load_beam = np.array([beam_index[q.element] for q in frame.member_loads], dtype=int)
        load_global = np.array([[q.fx, q.fy] for q in frame.member_loads], dtype=float).reshape(-1, 2)
        is_global = np.array([q.axes == "global" for q in frame.member_loads], dtype=bool)
        c, s = cos[load_beam], sin[load_beam]
        px = np.where(is_global, c * load_global[:, 0] + s * load_global[:, 1], load_global[:, 0])
        py = np.where(is_global, -s * load_global[:, 0] + c * load_global[:, 1], load_global[:, 1])
        mz = np.array([q.mz for q in frame.member_loads], dtype=float)
        return cls(
            node_names=names, xy=xy, fixed=fixed, nodal_force=force,
            beam_names=[m.name for m in beams], beam_nodes=beam_nodes,
            beam_EA=beam_props[:, 0], beam_EI=beam_props[:, 1], beam_kGA=beam_props[:, 2],
            beam_release=cls._releases(beams),
            axial_names=[m.name for m in axial], axial_kind=[m.kind for m in axial], axial_nodes=axial_nodes,
            axial_k=np.where(np.isnan(axial_EA), axial_spring, axial_EA / axial_length),
            axial_n0=np.array([m.initial_force for m in axial], dtype=float),
            load_beam=load_beam, load_at=np.array([q.at for q in frame.member_loads], dtype=float),
            load_local=np.stack([px, py, mz], axis=1) if len(mz) else np.zeros((0, 3)),
            axial_EA=axial_EA,
            load_components=np.concatenate([load_global, mz[:, None]], axis=1),
            load_is_global=is_global,
        )

    @staticmethod
    def _area(section, owner):
        return Frame._area(section, owner)

    @staticmethod
    def _releases(beams):
        release = np.zeros((len(beams), 2), dtype=bool)
        for i in (i for i, m in enumerate(beams) if m.release):
            release[i] = [e in beams[i].release for e in RELEASE_ENDS]
        return release
