"""The lateral case: a sideways force at the fingertip K, out of the finger's plane.

At each pose the finger frame is solved twice (linear theory separates the two problems): in its
plane under the strings' pretension and the loops' preload alone (no tip load), and out of its plane
under ``loads.lateral_N`` along +z at K (``fea.out_of_plane``), the MCP A clamped in z, rx and ry.
Out of the plane the bones bend (E Iy) and twist (G J, the St Venant constant of each section's real
polygon, ``fea.torsion``); the strings and loops carry nothing out of the plane; a pin about z
carries out-of-plane moments and torque (the fork's cheeks take them as a couple on the pin).

Stress: at every station of the frame, the in-plane N, V, M and the out-of-plane Vz, My, T combined
in the bounding von Mises of ``fea.stress_3d`` (normal stress at every polygon vertex, torsion plus
transverse shear added), times the station's corner Kt. Printed flat, the out-of-plane shear (the
twist and Vz) acts on the layer interfaces, whose strength S is below the in-layer X: the Tsai-Hill
index (sigma/X)^2 + (tau/S)^2 with every shear taken on the interfaces is at most von Mises^2 x
max(1/X^2, 1/(3 S^2)), so von Mises is compared with min(X, sqrt(3) S) (27.7 MPa for PLA), a
conservative bound. With ``material.as_printed = false`` it is the bulk yield.

Joints: a pin joint passes an out-of-plane moment M (about an axis in the plane) as a couple of
bearing forces M / s on its two cheeks, s the distance between the cheeks' mid-planes (tongue width
plus a cheek thickness). The pin and the cheeks' plate modes take the worst cheek's force, F / 2 +
M / s, as a double-shear pin force F + 2 M / s (``modes.joints``); the tongue's hole bears the couple
as a pressure varying linearly across its thickness t, 1.5 M / t on each half, taken as F + 3 M / t
through the whole hole. The couple goes that way when, as the tongue tilts, its hole's clearance
closes on the pin, (d_hole - d_pin) / t, before its faces' clearance on the cheeks (the axial
clearance over the boss radius); when the faces close first they bear the couple (across the layers,
in compression, not checked) and the pin and holes see only F. A hole's peak takes the Kt the plane
model measured at the pinch case's worst pose; at the MCP hole A that Kt is driven by the clamped
bone's bending (not by its pin force), so the lateral case takes there the largest pin-loaded Kt of
the B and H holes. The shear along the pin (Vz) is carried by the faces of tongue and cheeks, not by
the pin, and is not checked.

Poses: a ``GRID`` x ``GRID`` grid over the stroke box, then ``REFINE_LEVELS`` 3 x 3 patterns around
the lowest FoS, halving from one grid spacing (the out-of-plane stress varies smoothly with the pose:
its lever arms are the finger's shape).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from linkfinger.cad import kinematics
from linkfinger.fea.errors import FrameError
from linkfinger.fea.out_of_plane import OutOfPlaneLoads, solve_out_of_plane
from linkfinger.fea.solver import solve
from linkfinger.fea.stress_3d import combined_von_mises
from linkfinger.fea.torsion import section_torsion, section_torsions, with_out_of_plane
from linkfinger.pipeline.cases.fork_torsion import cheek_stresses, couple_share, fork_section
from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.frame import PINS
from linkfinger.pipeline.finger.load_case import finger_model, materials
from linkfinger.pipeline.finger.sweep import SweepPose

GRID = 5
REFINE_LEVELS = 4
TORSION_ELEMENTS_ACROSS = 3  # mesh of the stations' torsion shear: within 1 % of 5 (and 5 of 8) on the finger


@dataclass
class LateralGate:
    """What the mode builders read from a sweep: the lowest-FoS pose and the largest joint forces."""

    poses: list
    lowest: SweepPose
    largest: dict


def faces_first(parts, tongue: float) -> bool:
    """Whether a tongue ``tongue`` mm thick, tilted by an out-of-plane couple, closes its axial
    clearance on the cheeks (at the boss radius) before its hole's clearance on the pin."""
    face_tilt = parts.axial_clearance / parts.boss_radius
    pin_tilt = (parts.pin_hole_diameter - parts.pin_diameter) / tongue
    return face_tilt < pin_tilt


def lateral_allowable(config) -> tuple[float, str]:
    """(MPa, why) the lateral case's von Mises is compared with (module docstring)."""
    if not config.material.as_printed:
        bulk = config.material.resolve()
        return bulk.yield_strength, f"bulk {bulk.name} yield (material.as_printed = false)"
    a = config.material.resolve_printed()
    value = min(a.in_layer, math.sqrt(3.0) * a.interlayer_shear)
    return value, (f"printed {config.material.name}: min(in-layer {a.in_layer:g}, sqrt(3) x interlayer shear "
                   f"{a.interlayer_shear:g}) MPa, the out-of-plane shear acting on the layers")


class _Lateral:
    def __init__(self, config, sections, factors):
        self.config, self.sections = config, sections
        self.flat = replace(config, loads=replace(config.loads, tip_N=0.0))
        self.part_material, self.string_material = materials(config)
        self.allowable, self.why = lateral_allowable(config)
        self.factors = factors or {}
        self._stress_sections = {}
        # every section's torsion in one batched solve (~200 of them; one by one, scikit-fem's fixed
        # cost per problem was most of the time): _stress_section and _solve then read the cache
        meshes = sections.members()
        used = [s for m in meshes for s in m.sections] + [st.section for m in meshes for e in m.stations for st in e]
        section_torsions([s for s in {id(s): s for s in used}.values() if getattr(s, "polygons", ())],
                         elements_across=TORSION_ELEMENTS_ACROSS)

    def _stress_section(self, section):
        key = id(section)
        if key not in self._stress_sections:
            t = section_torsion(section, elements_across=TORSION_ELEMENTS_ACROSS)
            self._stress_sections[key] = with_out_of_plane(section, Iy=section.Iy, J=t.J,
                                                           shear_per_torque=t.shear_per_torque)
        return self._stress_sections[key]

    def __call__(self, th1: float, th2: float) -> SweepPose:
        return self.many([th1], [th2])[0]

    def _solve(self, th1: float, th2: float):
        pose = kinematics.pose_at_angles(self.config.design.linkage, th1, th2)
        model = finger_model(self.flat, self.sections, pose, self.part_material, self.string_material)
        for section in model.element_section.values():
            # the out-of-plane stiffness's J on the stations' mesh (within 0.2 % of the default one):
            # seeds Section.torsion, which the solve reads, with the cheaper constant
            if "torsion" not in section.__dict__ and getattr(section, "polygons", ()):
                section.__dict__["torsion"] = section_torsion(section, elements_across=TORSION_ELEMENTS_ACROSS)
        loads = OutOfPlaneLoads()
        loads.add_load("K", fz=self.config.loads.resolved_lateral_N)
        loads.fix("A", "z", "rx", "ry")
        try:
            # a tree of beams from A: its reactions balance the load to round-off, which grows with the
            # finger's size (1e-9 failed an 800 mm finger by 1.2e-9)
            return pose, model, solve(model.frame), solve_out_of_plane(model.frame, loads, equilibrium_tol=1e-7)
        except FrameError as exc:
            raise AnalysisError(f"the finger frame at PIP {pose.pip_deg:.1f}, DIP {pose.dip_deg:.1f} deg cannot "
                                f"carry the lateral case: {exc}") from None

    def many(self, th1s, th2s) -> list[SweepPose]:
        """The lateral case at each pose (theta1, theta2); the stresses of every station at all the
        poses at once (one combined-stress evaluation per station)."""
        solved = [self._solve(float(a), float(b)) for a, b in zip(th1s, th2s)]
        model = solved[0][1]
        peak = np.zeros(len(solved))
        where = [(None, 1.0, None)] * len(solved)
        forks, corners = self._forks(model), self._corner_keys(model)
        for name, stations in model.element_stations.items():
            if not stations:
                continue
            xs = [st.x for st in stations]
            inn = [s[2].member_forces(name, xs) for s in solved]
            out = [s[3].member_forces(name, xs) for s in solved]
            for k, st in enumerate(stations):
                N, V, M = (np.array([getattr(f, c)[k] for f in inn]) for c in ("N", "V", "M"))
                Vz, My, T = (np.array([getattr(g, c)[k] for g in out]) for c in ("Vz", "My", "T"))
                section = self._stress_section(st.section)
                fork = forks.get((name, k))
                if fork is None:
                    vm = combined_von_mises(section, N, V, M, Vz, My, T).station_von_mises
                else:  # the cheeks' couple takes its share of the torque (cases.fork_torsion)
                    part, share, distance = fork
                    r = combined_von_mises(section, N, V, M, Vz, My, (1.0 - share) * T)
                    sigma, tau = cheek_stresses(part, T, share, distance)
                    vm = np.hypot(np.abs(r.station_sigma) + sigma, math.sqrt(3.0) * (r.station_tau + tau))
                corner = next((key for local, key in corners.get(name, ()) if abs(local - st.x) < 1e-6), None)
                kt = self.factors[corner] if corner is not None else 1.0
                higher = vm * kt > peak
                for p in np.flatnonzero(higher):
                    where[p] = (name, kt, corner)
                peak = np.where(higher, vm * kt, peak)
        P = self.config.design.parts
        out_poses = []
        for p, (pose, model, in_plane, out) in enumerate(solved):
            element, kt, corner = where[p]
            out_poses.append(SweepPose(
                CD=float(pose.CD), DG=float(pose.DG), pip_deg=pose.pip_deg, dip_deg=pose.dip_deg,
                max_von_mises=float(peak[p]), fos=self.allowable / peak[p] if peak[p] > 0 else math.inf,
                member=element or "", part=model.element_part.get(element, ""),
                max_displacement=float(np.max(np.abs(out.displacement_array[:, 0]))),
                string_forces={n: float(in_plane.string_forces.get(n, 0.0)) for n in ("CD", "DG")},
                slack_strings=list(in_plane.slack_strings), kt=kt, corner=corner,
                forces=self._forces(model, in_plane, out, P)))
        return out_poses

    def _forks(self, model) -> dict:
        """(element, station index) -> (ForkSection, the couple's share, mm to the pin) of the stations
        in a bone's fork (the run of many-part sections that ends at the pin; built once)."""
        if hasattr(self, "_fork_map"):
            return self._fork_map
        self._fork_map = {}
        E = self.part_material.E
        G = getattr(self.part_material, "G", None) or E / (2.0 * (1.0 + self.part_material.nu))
        for member in ("AB", "BH"):  # the bones whose far end is a pin in a fork
            rows, start = [], 0.0
            for element in model.member_elements[member]:
                for k, st in enumerate(model.element_stations[element]):
                    rows.append((element, k, start + st.x, fork_section(st.section)))
                start += model.frame.length(element)
            run = []
            for row in reversed(rows):  # the fork: from the pin back to the first one-part section
                if row[3] is None:
                    break
                run.append(row)
            if not run:
                continue
            length = start - min(r[2] for r in run)
            for element, k, position, fork in run:
                if length > 0.0:
                    self._fork_map[(element, k)] = (fork, couple_share(fork, length, E, G), start - position)
        return self._fork_map

    def _corner_keys(self, model) -> dict:
        """element -> [(mm from its start, the corner factor's key)] of the stations that have a factor
        (the topology is the same at every pose: built once)."""
        if not hasattr(self, "_corners"):
            self._corners = {}
            for key in self.factors:
                name, local = model.element_at(*key)
                self._corners.setdefault(name, []).append((local, key))
        return self._corners

    def _forces(self, model, in_plane, out, P) -> dict:
        """The joint forces of FORCES, each pin's with its out-of-plane couple (module docstring)."""
        forces = {}
        reaction, couple = in_plane.reaction("A"), out.reaction("A")
        joints = {"A": (math.hypot(reaction.fx, reaction.fy), math.hypot(couple.mx, couple.my), P.width)}
        for pin, part in PINS.items():
            last = model.bone_elements[part][-1]
            end = in_plane.end_forces[last]
            moment = out.member_forces(last, [model.frame.length(last)])
            joints[pin] = (math.hypot(end.N_end, end.V_end), math.hypot(float(moment.My[0]), float(moment.T[0])),
                           P.tongue_width)
        for pin, (force, moment, tongue) in joints.items():
            if faces_first(P, tongue):  # the tongue's faces bear on the cheeks before its hole on the pin
                forces[pin] = forces[f"{pin} tongue"] = force
                continue
            # the cheeks (and the pin) take the couple as M / s each; the tongue's hole bears it as a
            # linear pressure across its thickness t, 1.5 M / t on each half: F + 3 M / t through the
            # whole hole (the palm's fork at A is taken as the finger's own: s = width + a cheek)
            forces[pin] = force + 2.0 * moment / (tongue + P.cheek_thickness)
            forces[f"{pin} tongue"] = force + 3.0 * moment / tongue
        for name in ("CD", "DG", "EF", "FI"):
            forces[name] = abs(float(in_plane.string_forces.get(name, in_plane.spring_forces.get(name, 0.0))))
        return forces


def lateral_gate(config, sections, factors=None) -> LateralGate:
    """The lateral case over the stroke box: its lowest-FoS pose and each joint force's largest."""
    linkage = config.design.linkage
    evaluate = _Lateral(config, sections, factors)
    (cd_lo, cd_hi), (dg_lo, dg_hi) = linkage.range_of("CD"), linkage.range_of("DG")
    t1 = kinematics.theta1(linkage, np.array([cd_hi, cd_lo]))
    t2 = kinematics.theta2(linkage, np.array([dg_hi, dg_lo]))
    (a1, b1), (a2, b2) = sorted(map(float, t1)), sorted(map(float, t2))
    g1, g2 = (a.ravel() for a in np.meshgrid(np.linspace(a1, b1, GRID), np.linspace(a2, b2, GRID), indexing="ij"))
    grid = evaluate.many(g1, g2)
    poses = list(grid)
    best = min(grid, key=lambda p: p.fos)
    span = np.array([(b1 - a1) / (GRID - 1), (b2 - a2) / (GRID - 1)])
    pattern = [(i, j) for i in (-1.0, 0.0, 1.0) for j in (-1.0, 0.0, 1.0) if (i, j) != (0.0, 0.0)]
    for _ in range(REFINE_LEVELS):
        c1, c2 = math.pi - math.radians(best.pip_deg), math.pi - math.radians(best.dip_deg)
        level = evaluate.many([min(max(c1 + i * span[0], a1), b1) for i, _ in pattern],
                              [min(max(c2 + j * span[1], a2), b2) for _, j in pattern])
        poses += level
        best = min([best] + level, key=lambda p: p.fos)
        span = span / 2.0
    largest = {name: max(poses, key=lambda p: p.forces[name]) for name in poses[0].forces}
    return LateralGate(poses, best, largest)


def lateral_at(config, sections, factors, angles) -> LateralGate:
    """The lateral case at the given poses only, ``angles`` [(theta1, theta2) rad, ...]: the gate a
    what-if re-evaluation reads at the poses a full :func:`lateral_gate` found critical."""
    poses = _Lateral(config, sections, factors).many([a for a, _ in angles], [b for _, b in angles])
    return LateralGate(poses, min(poses, key=lambda p: p.fos),
                       {name: max(poses, key=lambda p: p.forces[name]) for name in poses[0].forces})
