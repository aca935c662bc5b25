"""Continuum verification of the finger's frame results.

At one pose (default: the frame sweep's worst) every phalanx's loads are taken from the frame
solution (``loads``) and applied to a plane-stress P2 model of its CAD side profile (``plane``)
and, for the parts asked for, to a P2-tetrahedron model of its exported mesh (``solid``). Compared:

- von Mises at bone stations away from holes and section changes (``stations``) against the
  frame's beam stress there; the 2D values get a GCI from a mesh study (h, h/2, h/4);
- each bone's sag (``sag``), free of rigid-body motion;
- the peak at each hole and Kt = peak / nominal, nominal = the lug net-section stress
  F / ((2 e - d) t) (e: hole centre to the nearest outer edge, d: hole diameter, t: the model's
  thickness); the study classifies each peak (converged, or singular / mesh-dependent).

- at each re-entrant corner (``corner_verification``): the lug-root fillet peaks from the same plane
  study, the thickness steps from their own stepped-bar study; each peak converged (GCI < 5 %) or
  singular (a sharp corner), never used then.

The gate's hole safety factor from these Kt is ``hole_kt``'s, its corner Kt ``corner_kt``'s.
"""

from __future__ import annotations

import math
from functools import partial
from pathlib import Path

import numpy as np

from linkfinger.cad.solids_profiles import PART_NAMES
from linkfinger.fea.continuum.vtu import vtu_bytes
from linkfinger.fea.convergence import representative_h, run_study
from linkfinger.pipeline import cache
from linkfinger.pipeline.continuum import plane, sag, solid
from linkfinger.pipeline.continuum import stations as st
from linkfinger.pipeline.continuum.corner_verification import corner_rows, step_study_steps
from linkfinger.pipeline.continuum.hole_kt import hole_kt_factors
from linkfinger.pipeline.continuum.loads import ROUND_OFF, frame_state, part_material
from linkfinger.pipeline.errors import InputError
from linkfinger.pipeline.finger.convergence import frame_convergence
from linkfinger.pipeline.finger.sweep import model_sections, worst_pose
from linkfinger.pipeline.modes.strength import printed_walls
from linkfinger.pipeline.output import write_atomic

H_COARSE = 2.0  # mm, 2D study level 0
# each level divides h by this: 2, 1.41 and 1 mm. Halving (down to 0.5 mm, 204k DOF a part) made the
# three parts' studies the report's largest cold cost (~12 s); the bone stations' GCI stays below 1 %
PLANE_RATIO = math.sqrt(2.0)
# 3D study levels: TetGen maximum edge (mm) at solid.RADIUS_EDGE_RATIO, each with its circles'
# segments (the faceted holes are refined with the mesh). Below ~4 mm the exported surface's small
# features (edges down to ~1e-3 mm where fillets meet booleans), not the maximum edge, set the mesh,
# so refining the circles is what makes the levels differ. The model is the half z >= 0 of the part
# (``solid.model_surface``: the part and its loads are mirror-symmetric about the mid-plane): the
# default proximal's half (6,642 mm^3) meshes into 20.6k, 29.9k and 46.2k DOF, Celik's
# (volume / N)^(1/3) 1.245, 1.087, 0.920 mm (ratios 1.15, 1.18); the study's process peaks at 0.46
# GB. Its bone stations agree with the whole part's study (40.1k, 57.0k and 88.2k DOF, 0.66 GB) to
# 0.1-1.1 % (of the station's stress scale), and that one's with the 396k-DOF finest level of the
# study before it (16 segments throughout, radius-edge 2 and 10 degree dihedrals, 3.5-6.5 GB) to 0.1-1 %.
SOLID_LEVELS_H = (6.0, 4.0, 3.0)
SOLID_LEVELS_SEGMENTS = (8, 12, 16)
# A bigger part gets the same levels coarsened by one factor, so that its finest level stays near
# this many DOF, estimated from the model's volume (SOLID_DOFS_PER_VOLUME is the default proximal's
# finest level: 46,221 DOF x 3^3 / 6,642 mm^3, its half). The estimate overstates a big part, whose
# surface rather than volume sets the mesh. Unscaled it would not fit in the memory of these machines.
MAX_SOLID_DOFS = 90_000
SOLID_DOFS_PER_VOLUME = 187.9  # P2 DOF per (model volume / maximum edge^3)
SOLID_PARTS = ("proximal",)  # 3D P2-tetrahedron model (the costly one): the most loaded phalanx
# Triangle re-meshes every level, so even a converged point value moves: the default finger's bone
# stations moved by 1e-5..2.4e-4 relative between h = 2, 1 and 0.5 mm (and by up to 1e-4 between
# nested refinements of one mesh), with either sign. Changes below this count as converged, with a
# GCI bound of 3x the last change, rather than as a sign change of a divergent sequence; hole peaks
# move by 1-3 % per level and stay classified by their trend.
REMESH_NOISE = 1e-3
# TetGen's meshes are not nested and, at solid.RADIUS_EDGE_RATIO = 5, less regular than Triangle's:
# the pre-strength proximal's sag moves by 7e-5 and then 2.8e-3 (relative) between its three
# levels, and its bone stations by up to 3e-3, with either sign. Changes below this floor count as
# converged (GCI bound 3x the last change, < 1.5 %)
SOLID_REMESH_NOISE = 5e-3
SURFACE_INSET = 1e-3  # mm: stations are probed this far inside the surface


def _probe(station: st.Station, dim: int) -> np.ndarray:
    y = station.y - SURFACE_INSET if station.fibre == "top" else station.y + SURFACE_INSET
    return np.array([[station.x], [y]] + ([[0.0]] if dim == 3 else []))


def corner_key(part: str, name: str) -> str:
    return f"{part} corner {name} peak"


def _sag_key(part: str) -> str:
    return f"{part} bone sag (mm)"


def measure_plane(result, geometry, loads, stations, bone=None) -> dict:
    """Station von Mises and hole peaks of one plane-stress solution; with bone = (x of the three
    sag points, width) also the bone's sag (continuum_sag)."""
    values = {}
    if bone is not None:
        values[_sag_key(geometry.part)] = sag.continuum_sag(result, *bone)
    for s in stations:
        values[f"{s.part} {s.label} {s.fibre}"] = float(result.von_mises_at(_probe(s, 2))[0])
    for h, _ in plane.loaded_holes(geometry, loads):
        peak = result.peak_von_mises(h.center, h.radius + plane.PEAK_RING)
        values[f"{geometry.part} hole {h.name} peak"] = peak.value
    for c in geometry.corners:
        values[corner_key(geometry.part, c.name)] = plane.corner_peak(result, c).value
    return values


def _mesh_study(levels: int, solve_level, measure, refinement_ratio, progress: bool, round_off: float = REMESH_NOISE):
    """run_study over ``levels`` meshes: solve_level(k) -> (result, h), measure(result) -> values;
    returns (StudyResult, the finest result)."""
    finest = {}

    def build(level: int):
        # the previous level's result (its basis is most of its memory) is not kept while the next,
        # larger one solves: only its measured values are
        finest.clear()
        result, h = solve_level(level)
        finest["result"] = result
        return result.u.size, h, measure(result)

    study = run_study(build, levels=levels, refinement_ratio=refinement_ratio, progress=progress,
                      round_off=round_off)
    return study, finest["result"]


def plane_level_h(level: int) -> float:
    """The 2D study's mesh size at ``level``. h is the size-field parameter: every local size (global,
    at holes) scales with it, so the ratio is exactly PLANE_RATIO (Celik's (area / N)^(1/2) departs
    from it on the coarsest level, where the 12-segment minimum of the small holes takes over).
    Rounded to 12 digits, so level 2 is 1 mm exactly: the gate's mesh (``gate_models.H_GATE``), whose
    stored solutions the study then reads."""
    return float(f"{H_COARSE / PLANE_RATIO**level:.12g}")


def plane_study(config, part: str, loads, stations, levels: int = 3, progress: bool = False, bone=None):
    """Mesh study of the part's plane model at h = H_COARSE / PLANE_RATIO^k; returns (StudyResult, finest result,
    PlaneGeometry)."""
    geometry = plane.plane_geometry(config.design, part)
    material = part_material(config)

    def solve_level(level: int):
        h = plane_level_h(level)
        return plane.solve_part(config.design, geometry, loads, material, h), h

    study, finest = _mesh_study(levels, solve_level, lambda r: measure_plane(r, geometry, loads, stations, bone),
                                PLANE_RATIO, progress)
    return study, finest, geometry


def measure_solid(result, geometry, loads, stations, parts, bone=None) -> tuple[dict, dict]:
    """(station width-averaged von Mises and, with bone, the sag; hole peaks) of one 3D solution."""
    averaged = _width_averaged_von_mises(result, stations, parts)
    values = {f"{s.part} {s.label} {s.fibre}": v for s, v in zip(stations, averaged)}
    if bone is not None:
        values[_sag_key(geometry.part)] = sag.continuum_sag(result, *bone)
    # raw element values at the P2 nodes, searched in a cylinder round the hole axis (a 2D centre:
    # a sphere would miss a fork's cheeks, which lie off the mid-plane)
    peaks = {h_.name: result.peak_von_mises(h_.center, h_.radius + plane.PEAK_RING).value
             for h_, _ in plane.loaded_holes(geometry, loads)}
    return values, peaks


def solid_levels(design, part: str, levels_h=SOLID_LEVELS_H) -> tuple[float, ...]:
    """The 3D study's maximum edges (mm): ``levels_h``, all coarsened by one factor when the finest
    would put more than MAX_SOLID_DOFS into the part's model (estimated from its volume)."""
    estimate = SOLID_DOFS_PER_VOLUME * solid.model_volume(design, part) / levels_h[-1] ** 3
    factor = max(1.0, (estimate / MAX_SOLID_DOFS) ** (1.0 / 3.0))
    return tuple(h * factor for h in levels_h)


def solid_study(config, part: str, loads, stations, levels_h=None, progress: bool = False, bone=None):
    """Mesh study of the part's 3D model; returns (StudyResult, finest result).

    ``levels_h``: TetGen maximum edges, coarse to fine (default: ``solid_levels``), meshed with the
    circles of SOLID_LEVELS_SEGMENTS. TetGen re-meshes
    every level (no nesting), so h is Celik's representative size of each mesh and the ratio is not
    constant; station values use the REMESH_NOISE floor like the 2D study."""
    levels_h = solid_levels(config.design, part) if levels_h is None else levels_h
    if len(levels_h) != len(SOLID_LEVELS_SEGMENTS):
        # a caller's bug
        raise ValueError(f"levels_h has {len(levels_h)} levels, the study {len(SOLID_LEVELS_SEGMENTS)}")
    geometry = plane.plane_geometry(config.design, part)
    material = part_material(config)

    def solve_level(level: int):
        result = solid.solve_part_3d(config.design, geometry, loads, material, levels_h[level],
                                     SOLID_LEVELS_SEGMENTS[level])
        volume = float(result.basis.dx.sum())  # quadrature weights x |det J|: the tetrahedra's volume
        return result, representative_h(volume, result.mesh.t.shape[1], 3)

    def measure(result):
        values, peaks = measure_solid(result, geometry, loads, stations, config.design.parts, bone)
        return {**values, **{f"{part} hole {name} peak 3D": v for name, v in peaks.items()}}

    return _mesh_study(len(levels_h), solve_level, measure, None, progress, SOLID_REMESH_NOISE)


def _width_averaged_von_mises(result, stations, parts, samples: int = 15) -> list[float]:
    """At each station, von Mises of the stress tensor averaged across the fibre's flat width (between
    the rounded edges): the quantity beam theory predicts. At mid-width alone shear lag near the fork
    cheeks moves the 3D stress by up to a third. All stations' points are located in one search."""
    if not stations:
        return []
    half = parts.width / 2 - parts.fillet_radius - 0.1
    z = np.linspace(-half, half, samples)
    points = np.hstack([np.vstack([np.full(samples, p[0, 0]), np.full(samples, p[1, 0]), z])
                        for p in (_probe(s, 3) for s in stations)])
    stress = result.stress_at(points).reshape(-1, len(stations), samples).mean(axis=2)
    return [float(v) for v in result.von_mises(stress)]


def prepare_verification(config, levels: int = 3, stop=lambda: False) -> None:
    """What :func:`verification` needs that does not depend on the pose, computed ahead (in this
    process's caches): the meshes of the mesh studies, then the thickness steps' studies. The report
    runs it in its worker while the pose sweep finds the pose; ``stop()`` is asked between the steps,
    true once the pose is known (the rest is then computed where it is needed, or not at all when the
    verification is read from the cache)."""
    # not the joint stops nor the frame's sections, when the sweep's are the solid ones: the report's
    # sweep makes them at the same time (and stores them on disk, where this process finds them once
    # the sweep has sent the pose)
    steps = [] if printed_walls(config) is None else [partial(model_sections, config, as_printed=False)]
    solid_parts = SOLID_PARTS if config.fea.solid_verification else ()
    for part in PART_NAMES:
        steps += [partial(plane.part_mesh, config.design, part, plane_level_h(level)) for level in range(levels)]
        if part in solid_parts:
            steps += [partial(solid.mesh_solid, config.design, part, h, n)
                      for h, n in zip(solid_levels(config.design, part), SOLID_LEVELS_SEGMENTS)]
    steps += step_study_steps(config.design)
    for step in steps:
        if stop():
            return
        step()


def frame_station_stresses(design, model, frame_result, stations) -> dict:
    """(x, fibre) -> continuum_stations.frame_stress, each fibre with its section's other fibre."""
    by_x = {}
    for s in stations:
        by_x.setdefault(s.x, {})[s.fibre] = s
    out = {}
    for x, pair in by_x.items():
        for fibre, s in pair.items():
            partner = pair.get("bottom" if fibre == "top" else "top")
            out[(x, fibre)] = st.frame_stress(design, model, frame_result, s, partner)
    return out


def _gci_pct(quantity):
    return None if quantity is None or quantity.gci_fine is None else 100.0 * quantity.gci_fine


def _percent(a, b, floor: float = 0.0):
    """100 (a - b) / b; None without a value or when |b| is at most ``floor`` (round-off)."""
    return None if b is None or a is None or abs(b) <= floor else 100.0 * (a - b) / b


def _percent_of(a, b, scale: float, floor: float):
    """100 (a - b) / scale; None without a value or when the scale is at most ``floor``."""
    return None if a is None or scale <= floor else 100.0 * (a - b) / scale


def _station_rows(config, part_loads, stations, frame, study, solid_q) -> list[dict]:
    """One row a station: frame, 2D and 3D von Mises and their differences.

    The scale of a station is its larger fibre stress (a fibre near the neutral axis has almost no
    stress, and a percentage of it says nothing). A station of a bone the load case leaves
    unloaded (no tip load: the distal bone) has only round-off, and no percentage."""
    P = config.design.parts
    floor = ROUND_OFF * part_loads.reference_force / (P.width * P.height)
    rows = []
    for s in stations:
        key = f"{s.part} {s.label} {s.fibre}"
        q, f = study[key], frame[(s.x, s.fibre)]
        beam = f["von_mises_tapered"]
        scale = max(frame[(s.x, fib)]["von_mises_tapered"] for fib in ("top", "bottom"))
        v2 = q.values[-1]
        v3 = solid_q[key].values[-1] if key in solid_q else None
        rows.append({
            "part": s.part, "station": s.label, "x_mm": s.x, "fibre": s.fibre, "y_mm": s.y,
            "face_slope": s.slope, "load_distance_depths": s.load_distance / s.depth,
            "solid_comparable": s.solid_comparable,
            "frame_element": f["element"], "frame_sigma": f["sigma"], "frame_von_mises": f["von_mises"],
            "frame_tapered_von_mises": beam,
            "frame_stepped_von_mises": f["von_mises_stepped"], "plane_von_mises": v2, "solid_von_mises": v3,
            "plane_diff_pct": _percent(v2, beam) if scale > floor else None,
            "solid_diff_pct": _percent(v3, beam) if scale > floor else None,
            "station_scale": scale,
            "plane_diff_pct_of_scale": _percent_of(v2, beam, scale, floor),
            "solid_diff_pct_of_scale": _percent_of(v3, beam, scale, floor),
            "plane_diff_pct_of_scale_untapered": _percent_of(v2, f["von_mises"], scale, floor),
            "gci_pct": _gci_pct(q), "convergence": q.label,
            "solid_gci_pct": _gci_pct(solid_q.get(key)),
            "solid_convergence": None if key not in solid_q else solid_q[key].label,
        })
    return rows


def _sag_row(config, part_loads, frame_sag, study, solid_q) -> dict:
    """The bone's sag in the frame, 2D and 3D; no percentage of a round-off sag (an unloaded bone:
    below ROUND_OFF of the reference force's tip deflection of a full-width cantilever)."""
    part = part_loads.part
    P = config.design.parts
    q2, q3 = study[_sag_key(part)], solid_q.get(_sag_key(part))
    length = frame_sag["x_mm"][0] + frame_sag["x_mm"][2]
    floor = ROUND_OFF * part_loads.reference_force * length**3 / (
        3.0 * part_material(config).E * P.width * P.height**3 / 12.0)
    frame_mm = frame_sag["sag_mm"]
    return {
        "part": part, "x_mm": frame_sag["x_mm"], "frame_mm": frame_mm,
        "plane_mm": q2.values[-1], "plane_gci_pct": _gci_pct(q2), "plane_convergence": q2.label,
        "solid_mm": None if q3 is None else q3.values[-1], "solid_gci_pct": _gci_pct(q3),
        "solid_convergence": None if q3 is None else q3.label,
        "plane_diff_pct": _percent(q2.values[-1], frame_mm, floor),
        "solid_diff_pct": None if q3 is None else _percent(q3.values[-1], frame_mm, floor),
    }


def continuum_verification(config, pose=None, levels: int = 3, solid_parts=("proximal",),
                           progress: bool = False) -> dict:
    """Everything the report needs: loads, station comparison, hole Kt, studies, fields.

    Returns a dict with 'pose', 'loads' (part -> PartLoads), 'stations' (rows), 'holes' (rows),
    'sag' (rows), 'notes' (why a part has no station), 'studies' (part -> StudyResult), 'plane' / 'solid'
    (part -> continuum result), 'reactions'.
    """
    pose = tuple(pose) if pose is not None else worst_pose(config)
    result, frame_result, loads = frame_state(config, pose)
    station_rows, hole_rows, sag_rows, studies, plane_results, solid_results, reactions = [], [], [], {}, {}, {}, {}
    notes = []
    for part in PART_NAMES:
        stations = st.stations(config.design, part)
        if not stations:
            notes.append(st.no_station_reason(config.design, part))
        frame_sag = sag.frame_sag(config.design, result.model, frame_result, part)
        bone = (frame_sag["x_mm"], config.design.parts.width)
        geometry = plane.plane_geometry(config.design, part)
        solid_peaks, solid_q = {}, {}
        # the 3D study before the part's 2D one: its finest solve, the report's largest memory, then
        # runs with no other model held (the proximal, its part, comes first)
        if part in solid_parts:
            study3, res3 = solid_study(config, part, loads[part], stations, progress=progress, bone=bone)
            solid_q = {q.name: q for q in study3.quantities}
            solid_peaks = {h.name: solid_q[f"{part} hole {h.name} peak 3D"].values[-1]
                           for h, _ in plane.loaded_holes(geometry, loads[part])}
            solid_results[part] = res3
        study, finest, _ = plane_study(config, part, loads[part], stations, levels, progress, bone)
        studies[part], plane_results[part] = study, finest
        reactions[part] = {"2D": finest.reactions}
        if part in solid_results:
            studies[f"{part} 3D"] = study3
            reactions[part]["3D"] = solid_results[part].reactions
        frame = frame_station_stresses(config.design, result.model, frame_result, stations)
        station_rows += _station_rows(config, loads[part], stations, frame, study, solid_q)
        sag_rows.append(_sag_row(config, loads[part], frame_sag, study, solid_q))
        for h, p in plane.loaded_holes(geometry, loads[part]):
            q = study[f"{part} hole {h.name} peak"]
            nominal = plane.nominal_stress(h, p.magnitude, geometry.thickness)
            hole_rows.append({
                "part": part, "hole": h.name, "role": h.role, "force_N": p.magnitude, "moment_Nmm": p.moment,
                "peak_plane": q.values[-1], "peak_solid": solid_peaks.get(h.name), "nominal": nominal,
                "solid_convergence": (None if h.name not in solid_peaks
                                      else solid_q[f"{part} hole {h.name} peak 3D"].label),
                "kt": q.values[-1] / nominal, "convergence": q.label, "gci_pct": _gci_pct(q),
                "idealised": h.role == "string",
            })
    corners = corner_rows(config, pose, studies, corner_key)
    return {"pose": {"CD": pose[0], "DG": pose[1]}, "frame_fos": result.fos, "loads": loads,
            "stations": station_rows, "holes": hole_rows, "corners": corners, "sag": sag_rows, "notes": notes,
            "studies": studies,
            "plane": plane_results,
            "solid": solid_results, "reactions": reactions}


def write_vtu(result, path) -> Path:
    """:func:`vtu_bytes` written atomically to ``path`` (which must end in .vtu)."""
    path = Path(path)
    if path.suffix != ".vtu":
        raise InputError(f"path={str(path)!r} is invalid: must end in .vtu")
    return write_atomic(path, vtu_bytes(result))


def summary(data: dict) -> dict:
    """JSON-ready summary of continuum_verification's result (no meshes)."""
    return {"pose": data["pose"], "frame_fos": data["frame_fos"], "stations": data["stations"],
            "holes": data["holes"], "corners": data["corners"], "bone_sag": data["sag"], "notes": data["notes"],
            "loads": {p: pl.to_dict() for p, pl in data["loads"].items()},
            "reactions_N": {p: {k: {n: list(v) for n, v in r.items()} for k, r in d.items()}
                            for p, d in data["reactions"].items()},
            "studies": {p: s.to_dict() for p, s in data["studies"].items()}}


def verification(config, pose, levels: int = 3, solid_parts=None, progress: bool = False) -> dict:
    """Continuum verification at ``pose`` as plain data: the JSON summary and the VTU files' bytes.

    Plain data so that it can be computed in another process while the report does the rest.
    ``solid_parts`` defaults to SOLID_PARTS, or none when ``fea.solid_verification`` is off.
    """
    if solid_parts is None:
        solid_parts = SOLID_PARTS if config.fea.solid_verification else ()

    data = continuum_verification(config, pose, levels, solid_parts, progress)
    fields = {f"{part}_{kind}.vtu": vtu_bytes(result)
              for kind, results in (("2d", data["plane"]), ("3d", data["solid"]))
              for part, result in results.items()}
    return {"summary": summary(data), "fields": fields,
            "solid_parts": list(solid_parts)}


def cached_verification(config, pose) -> dict:
    """:func:`verification` at ``pose``, read from the disk cache when it was computed before. The
    report runs it in its worker process, which imports only what this module needs."""
    return cache.cached("verification", repr((config, tuple(pose))), lambda: verification(config, pose))


def converge_data(config, levels: int, pose=None, progress=True, continuum=True) -> dict:
    """The frame mesh-convergence study at ``pose`` (default: the worst) and, with ``continuum``, the
    continuum verification and hole Kt there: what `linkfinger converge` shows."""
    pose = tuple(pose) if pose else worst_pose(config)
    data = {"pose": {"CD": pose[0], "DG": pose[1]}, "frame": frame_convergence(config, pose, levels, progress)}
    if continuum:
        data["verification"] = verification(config, pose, progress=progress)
        data["hole_kt"] = hole_kt_factors(config, pose)
    return data
