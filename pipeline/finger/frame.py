"""The finger as a 2D frame at one pose (the FEA model of the paper's load case).

Members, all in the finger plane:
- bones A-B, B-H, H-J (and the tip offset J-K) are beams, split into elements that end at every
  step of the CAD section (``finger.sections``); each element's stiffness is the cut at its middle,
  its stresses are taken at stations each with the section cut there;
- the anchor/post arms A-C, A-E, B-D, B-F, H-G, H-I are beams rigidly joined to their phalanx;
- the PIP (B) and DIP (H) pins are moment releases at the end of the proximal and intermediate
  bones; the MCP (A) is clamped;
- the strings C-D and D-G are tension-only members with the string's EA and the pretension;
- the rubber loops E-F and F-I are linear springs preloaded with their force at the pose (``finger.loops``);
- the payload acts at K, in the distal frame at ``tip_angle`` from the distal axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from linkfinger.cad.kinematics import POINT_NAMES
from linkfinger.fea.model import Frame
from linkfinger.fea.sections import circle
from linkfinger.pipeline.finger.loops import LOOPS, loop_forces
from linkfinger.pipeline.finger.stops import add_stops

BONES = {"proximal": ("A", "B"), "intermediate": ("B", "H"), "distal": ("H", "J")}
ARMS = {
    "proximal": (("A", "C"), ("A", "E")),
    "intermediate": (("B", "D"), ("B", "F")),
    "distal": (("H", "G"), ("H", "I")),
}
PINS = {"B": "proximal", "H": "intermediate"}  # pin node -> the part whose bone ends there


TIP_PATCH = 2.0  # mm: radius of the pad's contact patch around K (the tip load spreads over it)


@dataclass(frozen=True)
class Station:
    """A point of an element where stress is recovered, with the section cut there."""

    x: float  # mm from the element's start
    section: object  # fea Section


@dataclass(frozen=True)
class MemberMesh:
    """One member (bone, arm, tip offset) as elements, and its stress stations."""

    name: str
    length: float
    nodes: tuple  # element ends, mm from the member's start (0 and length included)
    sections: tuple  # per element: the Section of its stiffness
    stations: tuple  # per element: tuple of Station
    breaks: tuple  # mm from the start: where the section steps

    def __len__(self) -> int:
        return len(self.sections)

    @property
    def fractions(self) -> tuple:
        """Interior node positions as fractions of the length."""
        return tuple(x / self.length for x in self.nodes[1:-1])


@dataclass(frozen=True)
class FingerSections:
    """Cross-sections and stress stations of the phalanges, independent of the pose."""

    bones: dict  # part -> MemberMesh, proximal end first
    arms: dict  # "AC", "AE", ... -> MemberMesh, pin end first
    tip: MemberMesh  # the tip offset J-K, J end first

    def members(self) -> list[MemberMesh]:
        """Every member's mesh: the bones, the arms, then the tip offset."""
        return [*self.bones.values(), *self.arms.values(), self.tip]


@dataclass
class FingerFrame:
    frame: Frame
    pose: object
    element_part: dict  # element name -> part name
    element_section: dict  # beam element name -> Section of its stiffness
    element_stations: dict  # beam element name -> tuple of Station (may be empty: inside a hole)
    bone_elements: dict  # part -> element names, proximal end first
    member_elements: dict  # "AB", "AC", "JK", ... -> element names from its start
    tip_force: np.ndarray  # global (fx, fy) at K
    # node -> (point p, point q, t[, s]): the node sits at p + t (q - p) + s perp(q - p) at every pose
    # (perp: turned +90 degrees; s = 0 when left out)
    node_recipe: dict
    stops: list = field(default_factory=list)  # StopContact of each joint stop in the frame

    def node_xy(self, points: np.ndarray, keys=POINT_NAMES) -> np.ndarray:
        """(P, n_nodes, 2) node coordinates of this topology from (P, 12, 2) named points."""
        keys = list(keys)
        p, q, t, s = zip(*((*self.node_recipe[n], 0.0)[:4] for n in self.frame.nodes))
        first, second = points[:, [keys.index(k) for k in p]], points[:, [keys.index(k) for k in q]]
        span = second - first
        xy = first + np.array(t)[None, :, None] * span
        if any(s):
            perp = np.stack([-span[..., 1], span[..., 0]], axis=-1)
            xy += np.array(s)[None, :, None] * perp
        return xy

    def bone_element_at(self, part: str, x: float) -> tuple[str, float]:
        """(element name, mm from its start) of the bone element of ``part`` containing ``x`` mm
        from the bone's proximal end."""
        return self.element_at("".join(BONES[part]), x)

    def element_at(self, member: str, x: float) -> tuple[str, float]:
        """(element name, mm from its start) of the element of ``member`` ("AB", "AC", ...) containing
        ``x`` mm from the member's start."""
        names = self.member_elements[member]
        start = 0.0
        for name in names:
            length = self.frame.length(name)
            if x <= start + length or name == names[-1]:
                return name, min(max(x - start, 0.0), length)
            start += length


@lru_cache(maxsize=8)
def string_section(diameter: float):
    return circle(diameter, name="string")


@lru_cache(maxsize=256)
def _run_names(start: str, end: str, fractions: tuple):
    """Names of a member's elements and interior nodes at ``fractions`` of its length (pure
    functions of the topology, formatted once), the nodes along it and the interior nodes' recipes."""
    n = len(fractions) + 1
    inner = tuple(f"{start}{end}#{i}" for i in range(1, n))
    elements = tuple(f"{start}{end}.{i + 1}" for i in range(n))
    recipe = tuple((inner[i], (start, end, t)) for i, t in enumerate(fractions))
    return inner, elements, (start, *inner, end), recipe


def tip_force_vector(pose, loads) -> np.ndarray:
    """Global (fx, fy) of the tip load at one pose (tip_force_vectors for a single pose)."""
    angle = float(pose.theta1) + float(pose.theta2) + math.radians(loads.tip_angle)
    return np.array([loads.tip_N * math.cos(angle), loads.tip_N * math.sin(angle)])


def tip_force_vectors(theta1, theta2, loads) -> np.ndarray:
    """(P, 2) global tip force at each pose: ``loads.tip_angle`` from the distal axis."""
    angle = np.asarray(theta1) + np.asarray(theta2) + math.radians(loads.tip_angle)
    return loads.tip_N * np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def build_finger_frame(pose, sections: FingerSections, loads, material, string_material, theory: str,
                       stops=(), linkage=None, stop_stiffness: float = 0.0) -> FingerFrame:
    """The frame at ``pose`` of ``linkage``; ``stops`` (cad.stops.JointStop, those found) become contacts
    (``finger.stops``, with the contact stiffness). The loops' preloads are their forces at the pose
    (``finger.loops``)."""
    if linkage is None:
        raise TypeError("build_finger_frame needs the linkage: the loops' forces depend on their stretch since "
                        "the straight pose")
    frame = Frame(theory=theory)
    pts = pose.points
    joints = ("A", "B", "H", "J", "K", "C", "E", "D", "F", "G", "I")
    recipe = {name: (name, name, 0.0) for name in joints}
    element_part, element_section, element_stations, bone_elements, member_elements = {}, {}, {}, {}, {}
    # every member start->end as elements, one per section, with interior nodes evenly spaced; a
    # bone that ends at a pin is released there.  Gathered first, then added in two bulk calls.
    runs = [(start, end, sections.bones[part], part, end in PINS) for part, (start, end) in BONES.items()]
    runs.append(("J", "K", sections.tip, "distal", False))
    runs += [(start, end, sections.arms[f"{start}{end}"], part, False)
             for part, arms in ARMS.items() for start, end in arms]
    node_names = list(joints)
    xs, ys = [float(pts[n][0]) for n in joints], [float(pts[n][1]) for n in joints]
    names, starts, ends, chain_sections, releases = [], [], [], [], []
    for start, end, chain, part, release_end in runs:
        n = len(chain)
        (ax, ay), (bx, by) = map(float, pts[start]), map(float, pts[end])
        inner, run, along, inner_recipe = _run_names(start, end, chain.fractions)
        node_names += inner
        xs += [ax + (bx - ax) * t for t in chain.fractions]
        ys += [ay + (by - ay) * t for t in chain.fractions]
        recipe.update(inner_recipe)
        names += run
        starts += along[:-1]
        ends += along[1:]
        chain_sections += chain.sections
        releases += [()] * (n - 1) + [("end",) if release_end else ()]
        element_part.update(dict.fromkeys(run, part))
        element_section.update(zip(run, chain.sections))
        element_stations.update(zip(run, chain.stations))
        member_elements[f"{start}{end}"] = list(run)
        if (start, end) in BONES.values():
            bone_elements[part] = list(run)
    frame.add_nodes(node_names, xs, ys)
    frame.fix("A", "x", "y", "rz")
    frame.add_beams(names, starts, ends, chain_sections, material, releases)

    string = string_section(loads.string_diameter)
    for a, b in (("C", "D"), ("D", "G")):
        frame.add_string(f"{a}{b}", a, b, string, string_material, pretension=loads.string_N)
        element_part[f"{a}{b}"] = "string"
    preloads = loop_forces(linkage, loads, pose)
    for a, b in LOOPS:
        frame.add_spring(f"{a}{b}", a, b, loads.rubber_stiffness, preload=preloads[f"{a}{b}"])
        element_part[f"{a}{b}"] = "rubber"
    contacts = []
    if any(stop.found for stop in stops):
        bone_nodes = {part: [frame.members[e].start for e in bone_elements[part]] for part in BONES}
        bone_nodes["distal"].append("J")
        bone_section = {part: sections.bones[part].sections[0] for part in BONES}
        contacts = add_stops(frame, pose, stops, linkage, bone_nodes, bone_section, material, stop_stiffness,
                             recipe, element_part, element_section, element_stations)
    force = tip_force_vector(pose, loads)
    frame.add_nodal_load("K", fx=force[0], fy=force[1])
    return FingerFrame(frame, pose, element_part, element_section, element_stations, bone_elements, member_elements,
                       force, recipe, contacts)
