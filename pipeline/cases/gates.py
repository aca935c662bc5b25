"""Each load case's failure modes: the same modes as the pinch case (``pipeline.modes``), each at
the worst of the poses the case is checked over, tagged with the case's name."""

from __future__ import annotations

from dataclasses import replace

from linkfinger.cad import kinematics
from linkfinger.pipeline.cases.catalog import MissingStop, in_plane_config, pose_box, stop_angles
from linkfinger.pipeline.cases.grasp_gate import grasp_gate
from linkfinger.pipeline.cases.lateral import lateral_allowable, lateral_gate
from linkfinger.pipeline.continuum.corner_kt import corner_factors
from linkfinger.pipeline.finger.nonlinear import LargeRotationFailure, nonlinear_gate
from linkfinger.pipeline.finger.sweep import sweep
from linkfinger.pipeline.modes.joints import hole_modes, pin_modes
from linkfinger.pipeline.modes.members import hole_kt_modes, member_modes
from linkfinger.pipeline.modes.rows import ModeRow, member_words, pose_of
from linkfinger.pipeline.modes.strings import string_modes


def in_plane_modes(config, gate, corners, hole_kt, case: str = "pinch") -> list:
    """Every failure mode of an in-plane sweep ``gate`` (with the corner factors), tagged with its case."""
    low = gate.lowest
    # the corner whose station governs (of those sharing a station, the one whose factor it took)
    corner = None if low.kt <= 1.0 else next(c for c in corners if (c.member, c.position) == low.corner
                                             and c.kt == low.kt)
    rows = (member_modes(config, gate, corner) + hole_kt_modes(config, gate, hole_kt) + pin_modes(config, gate)
            + hole_modes(config, gate) + string_modes(config, gate))
    return [replace(r, load_case=case) for r in rows]


def merged_modes(linear: list, nonlinear: list) -> list:
    """Each mode (by mode, place and case) at the lower of its linear and its large-rotation FoS."""
    out = {}
    for row, geometry in [(r, "linear") for r in linear] + [(r, "large rotations") for r in nonlinear]:
        key = (row.mode, row.location, row.load_case)
        tagged = replace(row, basis=f"{row.basis}; {geometry} (the lower of linear and large rotations)")
        if key not in out or row.fos < out[key].fos:
            out[key] = tagged
    return list(out.values())


def nonlinear_modes(config, case: str, sections, corners, hole_kt, linear_gate) -> list:
    """The in-plane case's modes solved in large rotations (``finger.nonlinear``); [] with
    ``fea.geometry = "linear"``."""
    if config.fea.geometry != "nonlinear":
        return []
    angles = stop_angles(config) if case == "dorsal" else None
    try:
        gate = nonlinear_gate(in_plane_config(config, case), sections, corner_factors(corners), linear_gate, angles)
    except LargeRotationFailure as exc:  # nothing holds the finger there: it fails, and the row says why
        load = in_plane_config(config, case).loads.tip_N
        return [ModeRow("large-rotation equilibrium", "the finger", pose_of(exc.pose), load, 0.0, "N", str(exc), case)]
    return in_plane_modes(config, gate, corners, hole_kt, case)


def in_plane_gate(config, case: str, sections, corners, progress=None):
    """The sweep of an in-plane tip-load case over its poses, with the corner factors and the joint
    forces (dorsal: the one pose at the flexion stops)."""
    angles = stop_angles(config) if case == "dorsal" else None
    return sweep(in_plane_config(config, case), sections, None, progress, corner_factors(corners), forces=True,
                 box=pose_box(config, case), detail=False, angles=angles)


def missing_stop_row(config, exc: MissingStop, case: str = "dorsal", load: float | None = None) -> ModeRow:
    """A failing row for a load nothing can carry (FoS 0): the dorsal push (the strings go slack), or
    the grasp's actuator on an empty finger (``load`` its pull, N)."""
    linkage = config.design.linkage
    cd, dg = linkage.range_of("CD")[0], linkage.range_of("DG")[0]
    pose = kinematics.pose(linkage, cd, dg)
    why = ("the strings go slack under a dorsal load" if case == "dorsal" else
           "the actuator pulls the empty finger past its stroke")
    return ModeRow("joint stop", str(exc).split(":")[0].removeprefix("the "), pose_of(pose),
                   config.loads.dorsal_N if load is None else load, 0.0, "N", f"{exc}; {why} (cases.catalog)", case)


def lateral_modes(config, gate, corners, hole_kt) -> list:
    """The lateral case's modes: the combined in- and out-of-plane member stress, then the joints'."""
    allowable, why = lateral_allowable(config)
    low = gate.lowest
    where = member_words(low.member, low.part)
    corner = None if low.kt <= 1.0 else next((c for c in corners if (c.member, c.position) == low.corner), None)
    basis = (f"frame N, V, M in the plane and Vz, My, T out of it (fea.out_of_plane), bounding von Mises "
             f"(fea.stress_3d; a fork's torque shared with its cheeks' couple, cases.fork_torsion); {why}")
    if corner is not None:
        where, basis = f"{where}, at the {corner.name}", f"x corner Kt {corner.kt:.3g}; " + basis
    rows = [ModeRow("member stress (lateral)", where, pose_of(low), low.max_von_mises, allowable, "MPa", basis)]
    rows += hole_kt_modes(config, gate, pin_loaded_kt(hole_kt)) + pin_modes(config, gate) + hole_modes(config, gate)
    rows += string_modes(config, gate)
    return [replace(r, load_case="lateral") for r in rows]


def pin_loaded_kt(hole_kt: dict) -> dict:
    """hole_kt with the MCP hole A's factor replaced by the largest of the B and H pin holes' (A's own is
    driven by the clamped bone's bending, which the lateral couple does not share; cases.lateral)."""
    pin_kts = [h["kt"] for entry in hole_kt["parts"].values() for name, h in entry["holes"].items()
               if name in ("B", "H")]
    if not pin_kts:
        return hole_kt
    parts = {}
    for part, entry in hole_kt["parts"].items():
        holes = {name: ({**h, "kt": max(pin_kts)} if name == "A" else h) for name, h in entry["holes"].items()}
        parts[part] = {**entry, "holes": holes}
    return {**hole_kt, "parts": parts}


def case_modes(config, case: str, sections, corners, hole_kt, pinch_gate, notes: dict) -> list:
    """The failure modes of one load case other than pinch (which the verdict sweeps itself);
    ``notes`` receives the case's note, if it has one (a grasp that does not hold)."""
    if case == "dorsal":
        try:
            gate = in_plane_gate(config, case, sections, corners)
        except MissingStop as exc:
            notes[case] = str(exc)
            return [missing_stop_row(config, exc)]
        return merged_modes(in_plane_modes(config, gate, corners, hole_kt, case),
                            nonlinear_modes(config, case, sections, corners, hole_kt, gate))
    if case == "lateral":
        return lateral_modes(config, lateral_gate(config, sections, corner_factors(corners)), corners, hole_kt)
    if case == "grasp":
        gate = grasp_gate(config, sections, corner_factors(corners), pinch_gate)
        notes[case] = gate.note
        if gate.missing_stop is not None:
            return [missing_stop_row(config, gate.missing_stop, "grasp", gate.actuator_force)]
        return in_plane_modes(config, gate, corners, hole_kt, "grasp")
    return []
