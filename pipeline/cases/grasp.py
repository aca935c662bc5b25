"""Power grasp of a cylinder: the self-adaptive closing sequence and the quasi-static contact forces.

The cylinder (diameter d, centre (x, y) mm in the MCP frame, axis along the pin axes) is gripped by the
finger with the MCP clamped (the proximal phalanx fixed, as in the frame model).

Closing sequence (self-adaptation, the paper's section 2, Figure 4). From full extension the finger
closes along the coupled path (both strings shortened together over their stroke boxes,
``cad.kinematics.coupled_path``: CD = DG with the default boxes, the paper's free motion) until the
intermediate or the distal outline touches the cylinder (the real side profiles, ``cases.contact``;
each touch is a root of the signed gap, found by sampling the path and refining with Brent's method to
round-off, far below 1e-6 mm).

- The intermediate touches first: it stops (C-D held) and the distal keeps closing (D-G shortens) until it
  touches too, or D-G reaches its stroke end (a DIP stop then carries the rest).
- The distal touches first: the PIP keeps closing and the distal stays on the cylinder, sliding on it
  (the contact is frictionless, so nothing resists sliding, and the string keeps pulling the distal into
  it): D-G lengthens as C-D shortens, the DIP opening just enough to keep the distal tangent. This goes
  on until the intermediate touches, or C-D reaches its stroke end (a PIP stop), or D-G reaches its
  extension end (the distal cannot open further to stay on the cylinder; a DIP stop then holds it).
  Where opening the DIP would not free the distal at all (the cylinder beyond the tip, so that the
  straightened distal would overlap it) there is no slide: the closing ends at the first touch, the DIP
  held there ("DIP held", a DIP stop moment carrying what the contact cannot).
  Friction or the statics could end the slide earlier; this rule gives the fullest wrap the mechanism
  allows, which is what the contact-force analysis of a power grasp assumes.

String routing (Figure 4 and the text around it). Each of the two pulleys (A and B) carries one nylon
string running round it; one end is tied to PPB2 (the D end of the proximal flexor C-D), the other to
IPB2 (the G end of the distal flexor D-G). The prototype's strings are threaded through the bottom holes
of the proximal (PPB1, PPB2) and then of the intermediate (IPB1, IPB2), so the leg that ends at IPB2 also
runs along C-D and through the channel at D. A pulley round which a string slides leaves the same
tension t in both legs; the actuator pulls the two pulleys, so F = 2 pulleys x 2 legs x t = 4 t. Along
C-D run both legs of both strings: the proximal flexor carries T_CD = 4 t = F; along D-G runs one leg of
each: T_DG = 2 t = F / 2 (``routing="through"``, the default). ``routing="equal"`` takes the reading
that every flexor carries one leg's tension, T_CD = T_DG = t = F / 4 (the IPB2 legs then reaching G
without loading the C-D span, which the design has no path for); it is kept for comparison only.

Rubber loops E-F and F-I: their force at the pose (``finger.loops``: ``loads.rubber_N`` with the finger
straight, plus ``loads.rubber_stiffness`` x the stretch since), as every model of the finger takes it.

Statics (Birglen and Gosselin, "Kinetostatic analysis of underactuated fingers", IEEE Trans. Robotics
and Automation 20(2), 211-221, 2004: the contact forces follow from the virtual work of the actuation
against them, f = J^-T T^-T t). Written as moment balances: of the distal about H, and of the
intermediate + distal about B, with the flexor forces along C-D (at D) and D-G (at G), the loop forces
along F-I (at I) and E-F (at F), and the frictionless contact forces normal to the cylinder (through its
centre) at the contact points. The unknowns are the intermediate's and the distal's contact force (and a
joint's stop moment where the sequence ended at a stroke end without a contact). A contact force that
comes out negative means that phalanx cannot hold the object (ejection): it is reported in ``ejected``.

The cylinder's equilibrium: all contact forces pass through its centre; what the intermediate and distal
push on it is taken by the proximal (if the cylinder touches its outline) along the proximal's contact
normal, as far as that is a push, and the rest by the palm and the other fingers (``palm_reaction``, the
force they apply to the cylinder).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from linkfinger.cad import kinematics as kin
from linkfinger.pipeline.cases import contact
from linkfinger.pipeline.errors import InputError
from linkfinger.pipeline.finger.loops import loop_forces

SAMPLES = 801  # poses sampled along each stage of the closing path before a touch is refined
ROOT_XTOL = 1e-14  # path-parameter tolerance of Brent's method (gaps come out ~1e-12 mm)
CONTACT_TOL = 1e-6  # mm: a gap this small is a touch (a cylinder placed tangent to the proximal)
MOVING = ("intermediate", "distal")
ROUTINGS = {"through": (1.0, 0.5), "equal": (0.25, 0.25)}  # (T_CD, T_DG) per newton of actuator force


@dataclass(frozen=True)
class PhalanxContact:
    part: str
    touching: bool
    gap: float  # mm, at the final pose
    point: tuple | None = None  # (x, y) mm, MCP frame
    normal: tuple | None = None  # unit, from the cylinder's centre to the point: the push on the finger
    force: float = 0.0  # N along ``normal`` (negative: the phalanx would be ejected)

    @property
    def ejected(self) -> bool:
        return self.touching and self.force < 0.0

    @property
    def force_vector(self) -> np.ndarray:
        """(fx, fy) N: the cylinder's force on the finger."""
        return self.force * np.asarray(self.normal) if self.touching else np.zeros(2)

    def to_dict(self) -> dict:
        return {"touching": self.touching, "gap": self.gap, "point": self.point, "normal": self.normal,
                "force": self.force, "ejected": self.ejected}


@dataclass(frozen=True)
class GraspLoads:
    """What to put on the structural frame built at ``pose``: each contact's point and force on the
    finger, the flexors' tensions (C-D, D-G), the rubber loops' forces (E-F, F-I) and any joint-stop
    moment (PIP on the intermediate, DIP on the distal, N mm counter-clockwise)."""

    pose: kin.Pose
    contact_forces: dict  # part -> ((x, y), (fx, fy))
    string_tensions: dict
    loop_forces: dict
    stop_moments: dict


@dataclass(frozen=True)
class GraspResult:
    diameter: float
    centre: tuple
    actuator_force: float
    routing: str
    string_tension: float  # N, t: the tension in each pulley string
    string_tensions: dict  # flexor -> N: "CD" (T_CD), "DG" (T_DG)
    pose: kin.Pose  # the final pose
    contacts: dict  # part -> PhalanxContact
    loop_forces: dict  # "EF", "FI" -> N
    stop_moments: dict  # "PIP", "DIP" -> N mm (0 unless the sequence ended at that joint's stroke end)
    residuals: dict  # "distal about H", "intermediate + distal about B" -> N mm
    sequence: tuple  # first touch, then what ended the closing
    palm_reaction: tuple  # (fx, fy) N the palm / other fingers apply to the cylinder
    ejected: list = field(default_factory=list)

    def frame_loads(self) -> GraspLoads:
        forces = {part: (c.point, tuple(float(v) for v in c.force_vector))
                  for part, c in self.contacts.items() if c.touching}
        return GraspLoads(self.pose, forces, dict(self.string_tensions), dict(self.loop_forces),
                          dict(self.stop_moments))

    def to_dict(self) -> dict:
        p = self.pose
        return {"diameter": self.diameter, "centre": list(self.centre), "actuator_force": self.actuator_force,
                "routing": self.routing, "string_tension": self.string_tension,
                "string_tensions": dict(self.string_tensions),
                "pose": {"CD": p.CD, "DG": p.DG, "pip_deg": p.pip_deg, "dip_deg": p.dip_deg},
                "contacts": {k: c.to_dict() for k, c in self.contacts.items()},
                "loop_forces": dict(self.loop_forces), "stop_moments": dict(self.stop_moments),
                "residuals": dict(self.residuals), "sequence": list(self.sequence),
                "palm_reaction": list(self.palm_reaction), "ejected": list(self.ejected)}


def power_grasp(config, diameter: float, centre, actuator_force: float, routing: str = "through") -> GraspResult:
    """Close the finger on a cylinder and solve the contact forces (module docstring)."""
    design, loads = config.design, config.loads
    radius, centre, actuator_force = _checked(diameter, centre, actuator_force, routing)
    sequence, cd, dg = closing_sequence(design, 2.0 * radius, centre)
    pose = kin.pose(design.linkage, cd, dg)
    touching = {part: part in sequence for part in MOVING}
    stops = {"PIP": sequence[-1] == "PIP stroke end",
             "DIP": sequence[-1] in ("DIP stroke end", "DIP extension end", "DIP held")}
    tensions = flexor_tensions(actuator_force, routing)
    loops = loop_forces(design.linkage, loads, pose)

    contacts = {}
    for part in contact.PARTS:
        gap = float(contact.gaps(design, part, pose.theta1, pose.theta2, centre, radius)[0])
        on = touching[part] if part in MOVING else abs(gap) <= CONTACT_TOL
        if on:
            point = contact.contact_point(design, part, pose.theta1, pose.theta2, centre)
            normal = (point - centre) / np.linalg.norm(point - centre)
            contacts[part] = PhalanxContact(part, True, gap, tuple(map(float, point)), tuple(map(float, normal)))
        else:
            contacts[part] = PhalanxContact(part, False, gap)

    forces, moments, residuals = _equilibrium(pose, tensions, loops, contacts, stops)
    contacts.update({part: _with_force(contacts[part], f) for part, f in forces.items()})
    contacts["proximal"], palm = _cylinder_balance(contacts)
    ejected = [part for part in MOVING if contacts[part].ejected]
    return GraspResult(float(diameter), tuple(map(float, centre)), actuator_force, routing,
                       actuator_force / 4.0, tensions, pose, contacts, loops, moments, residuals, sequence,
                       palm, ejected)


def _with_force(c: PhalanxContact, force: float) -> PhalanxContact:
    return PhalanxContact(c.part, c.touching, c.gap, c.point, c.normal, float(force))


def flexor_tensions(actuator_force: float, routing: str = "through") -> dict[str, float]:
    """T_CD and T_DG (N) of the actuator's pull through the pulleys (module docstring, ``ROUTINGS``)."""
    shares = ROUTINGS[routing]
    return {"CD": shares[0] * actuator_force, "DG": shares[1] * actuator_force}


def actuation_moments(pose, tensions, loops) -> dict[str, tuple[float, float]]:
    """The flexor's and the loop's moment (N mm) on the distal about H ("H": D-G, F-I) and on the
    intermediate + distal about B ("B": C-D, E-F), the two balances of the statics."""
    p = pose.points
    return {"H": (moment_about(p["H"], p["G"], tensions["DG"] * unit_vector(p["G"], p["D"])),
                  moment_about(p["H"], p["I"], loops["FI"] * unit_vector(p["I"], p["F"]))),
            "B": (moment_about(p["B"], p["D"], tensions["CD"] * unit_vector(p["D"], p["C"])),
                  moment_about(p["B"], p["F"], loops["EF"] * unit_vector(p["F"], p["E"])))}


def unit_vector(a, b) -> np.ndarray:
    d = np.asarray(b, float) - np.asarray(a, float)
    return d / np.linalg.norm(d)


def moment_about(about, point, force) -> float:
    r = np.asarray(point) - np.asarray(about)
    return float(r[0] * force[1] - r[1] * force[0])


def _equilibrium(pose, tensions, loops, contacts, stops):
    """Solve the two moment balances for the contact forces (and stop moments); residuals in N mm."""
    p = pose.points
    B, H = p["B"], p["H"]
    moments = actuation_moments(pose, tensions, loops)
    known = np.array([sum(moments["H"]), sum(moments["B"])])
    columns = {}
    for part in MOVING:
        c = contacts[part]
        if c.touching:
            on_distal = part == "distal"
            columns[part] = (moment_about(H, c.point, c.normal) if on_distal else 0.0,
                             moment_about(B, c.point, c.normal))
    if stops["DIP"]:
        columns["DIP"] = (1.0, 0.0)  # a moment between intermediate and distal: internal to the pair about B
    if stops["PIP"]:
        columns["PIP"] = (0.0, 1.0)
    names = list(columns)
    a = np.array([columns[n] for n in names]).T.reshape(2, len(names))
    x = np.linalg.lstsq(a, -known, rcond=None)[0] if names else np.zeros(0)
    r = known + a @ x
    solved = dict(zip(names, x.tolist()))
    forces = {part: solved[part] for part in MOVING if part in solved}
    moments = {joint: solved.get(joint, 0.0) for joint in ("PIP", "DIP")}
    return forces, moments, {"distal about H": float(r[0]), "intermediate + distal about B": float(r[1])}


def _cylinder_balance(contacts):
    """The proximal's contact force and the palm's reaction from the cylinder's force balance."""
    on_cylinder = -sum((contacts[part].force_vector for part in MOVING), np.zeros(2))
    proximal = contacts["proximal"]
    if proximal.touching:
        n0 = np.asarray(proximal.normal)
        proximal = _with_force(proximal, max(0.0, float(on_cylinder @ n0)))
        on_cylinder = on_cylinder - proximal.force * n0
    return proximal, tuple(float(v) for v in -on_cylinder)


def closing_sequence(design, diameter: float, centre) -> tuple[tuple, float, float]:
    """(events, CD, DG): which phalanx touched first and what ended the closing, and the final string
    lengths (module docstring). A cylinder overlapping the finger at extension, or never touched, is an
    InputError naming the centre."""
    L = design.linkage
    radius = diameter / 2.0
    centre = np.asarray(centre, float)
    (cd_lo, cd_hi), (dg_lo, dg_hi) = L.range_of("CD"), L.range_of("DG")

    def gap(part, cd, dg):
        return contact.gaps(design, part, kin.theta1(L, cd), kin.theta2(L, dg), centre, radius)

    at_extension = {part: float(gap(part, cd_hi, dg_hi)[0]) for part in contact.PARTS}
    worst = min(at_extension, key=at_extension.get)
    if at_extension[worst] < -CONTACT_TOL:
        raise InputError(f"grasp centre = ({centre[0]:g}, {centre[1]:g}) mm: the {diameter:g} mm cylinder overlaps the "
                         f"{worst} phalanx at full extension by {-at_extension[worst]:.3g} mm; it must lie clear of "
                         "the finger (palmar side, y > 0)")

    def coupled(s):
        return cd_hi + s * (cd_lo - cd_hi), dg_hi + s * (dg_lo - dg_hi)

    first = {part: _first_zero(lambda s, part=part: gap(part, *coupled(s))) for part in MOVING}
    touched = [part for part in MOVING if first[part] is not None]
    if not touched:
        raise InputError(f"grasp centre = ({centre[0]:g}, {centre[1]:g}) mm: the {diameter:g} mm cylinder is never "
                         "touched by the intermediate or distal along the closing path; move it towards the finger")
    lead = min(touched, key=first.get)
    cd1, dg1 = (float(v) for v in coupled(first[lead]))

    if lead == "intermediate":
        u = _first_zero(lambda u: gap("distal", cd1, dg1 + u * (dg_lo - dg1)))
        if u is None:
            return ("intermediate", "DIP stroke end"), cd1, dg_lo
        return ("intermediate", "distal"), cd1, dg1 + u * (dg_lo - dg1)

    def cd_at(u):
        return cd1 + u * (cd_lo - cd1)

    if float(gap("distal", cd1, dg_hi)[0]) <= 0.0:
        return ("distal", "DIP held"), cd1, dg1  # opening the DIP would not free the distal: no slide

    ends = {"intermediate": _first_zero(lambda u: gap("intermediate", cd_at(u), dg1)),
            "DIP extension end": _first_zero(lambda u: gap("distal", cd_at(u), dg_hi))}
    ends = {event: u for event, u in ends.items() if u is not None}
    event = min(ends, key=ends.get) if ends else "PIP stroke end"
    cd = float(cd_at(ends.get(event, 1.0)))
    if event == "DIP extension end":
        return ("distal", event), cd, dg_hi
    if cd == cd1:
        return ("distal", event), cd, dg1
    # the distal stays tangent: the D-G length in [dg1, dg_hi] that closes its gap at this C-D
    dg = brentq(lambda v: float(gap("distal", cd, v)[0]), dg1, dg_hi, xtol=ROOT_XTOL)
    return ("distal", event), cd, float(dg)


def _first_zero(gap_of, samples: int = SAMPLES) -> float | None:
    """The first u in [0, 1] where the vectorised ``gap_of(u)`` reaches zero from above, or None."""
    u = np.linspace(0.0, 1.0, samples)
    g = gap_of(u)
    hit = np.flatnonzero(g <= 0.0)
    if hit.size == 0:
        return None
    k = int(hit[0])
    if k == 0:
        return 0.0
    return float(brentq(lambda v: float(gap_of(np.array([v]))[0]), u[k - 1], u[k], xtol=ROOT_XTOL))


def _checked(diameter, centre, actuator_force, routing):
    d = _finite("grasp diameter", diameter, "mm")
    if not d > 0.0:
        raise InputError(f"grasp diameter = {d:g} mm: must be > 0")
    try:
        xy = np.asarray(centre, dtype=float).reshape(2)
    except (TypeError, ValueError):
        raise InputError(f"grasp centre = {centre!r}: must be two numbers (x, y) in mm") from None
    if not np.all(np.isfinite(xy)):
        raise InputError(f"grasp centre = {tuple(xy)}: must be two finite numbers (x, y) in mm")
    f = _finite("actuator force", actuator_force, "N")
    if f < 0.0:
        raise InputError(f"actuator force = {f:g} N: must be >= 0")
    if routing not in ROUTINGS:
        raise InputError(f"routing = {routing!r}: must be one of {tuple(ROUTINGS)}")
    return d / 2.0, xy, f


def _finite(name, value, unit) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r}: must be a number in {unit}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} = {v}: must be finite ({unit})")
    return v


DEFAULT_DIAMETERS = (30.0, 35.0, 40.0)
ALONG = tuple(np.round(np.linspace(0.5, 0.6, 11), 3).tolist())  # fractions of B-H
LIFTS = (0.25, 0.5, 0.75, 1.0)  # mm above first touch


def default_grasp_cylinders(config, diameters=DEFAULT_DIAMETERS) -> list[tuple[float, tuple]]:
    """(diameter, centre) of default power-grasp cylinders, each gripped by the intermediate and the distal.

    Diameters: 30, 40 and 60 mm span everyday cylindrical power-grasp objects (a tool or broom handle to a
    drinks can); a choice, not a published distribution. Placement: the MCP is clamped and the anchor lugs
    at A, B and H stand 7 mm proud of the palm (arm + lug radius - height / 2 with the defaults), so a
    cylinder laid on the proximal's palm is only ever reached by the intermediate's lug at D as the PIP
    closes. Each cylinder is instead laid over the intermediate of the straight finger: its centre above
    a point of B-H (``ALONG`` fractions from B, tried in turn) and ``LIFTS`` mm above the height where it
    first touches the finger; the first placement whose closing sequence ends with both the intermediate
    and the distal touching is returned (intermediate first preferred). With 45 deg of DIP travel only a
    narrow band qualifies (30-60 mm: about 1 mm of height). The caller may override diameter and centre."""
    L = config.design.linkage
    (_, cd_hi), (_, dg_hi) = L.range_of("CD"), L.range_of("DG")
    th1, th2 = float(kin.theta1(L, cd_hi)), float(kin.theta2(L, dg_hi))
    # a cylinder's centre this far above the bone axis is clear of every lug and of the fingertip pad
    # (K stands JK palmar of J)
    reach = max(L.AC, L.BD, L.GH, L.JK + config.design.parts.pad_radius)
    out = []
    for d in diameters:
        d = _finite("grasp diameter", d, "mm")
        if not d > 0.0:
            raise InputError(f"grasp diameter = {d:g} mm: must be > 0")
        found = {}
        top = d + 2.0 * reach + config.design.parts.height
        for along in ALONG:
            x = L.AB + along * L.BH

            def clearance(y, x=x, d=d):
                return min(float(contact.gaps(config.design, p, th1, th2, (x, y), d / 2.0)[0]) for p in contact.PARTS)

            if not clearance(0.0) < 0.0 < clearance(top):  # no first touch between: no placement here
                continue
            y0 = brentq(clearance, 0.0, top, xtol=1e-13)
            for lift in LIFTS:
                sequence = closing_sequence(config.design, d, (x, y0 + lift))[0]
                if set(sequence) == set(MOVING):
                    found.setdefault(sequence[0], (float(x), float(y0 + lift)))
            if "intermediate" in found:
                break
        if not found:
            raise InputError(f"grasp diameter = {d:g} mm: no default placement over the intermediate is gripped by "
                             "both the intermediate and the distal; pass the centre explicitly")
        out.append((float(d), found.get("intermediate", found.get("distal"))))
    return out
