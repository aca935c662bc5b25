"""The convergence and verification section: which numbers are converged, which are mesh artefacts."""

from __future__ import annotations

from linkfinger.fea.convergence import convergence_png, format_table
from linkfinger.pipeline.continuum.hole_kt import hole_kt_factors
from linkfinger.pipeline.continuum.verification import (
    SOLID_PARTS,
    SOLID_REMESH_NOISE,
    converge_data,
    solid_levels,
    verification,
)
from linkfinger.pipeline.finger.sweep import worst_pose
from linkfinger.pipeline.report.model import Section, markdown_table

SUMMARY_HEADERS = ["quantity", "values coarse → fine", "convergence", "p", "extrapolated", "GCI fine %"]


def _fmt(value, digits: int = 4) -> str:
    return "—" if value is None else f"{value:.{digits}g}"


def markdown_tables(data: dict) -> str:
    """Station and hole tables (Markdown) for the report.

    The stations get two tables, 2D and 3D, each with its convergence in a column of its own: in one
    table of 13 columns the page had to scroll sideways."""
    lines = ["| part | station | x (mm) | fibre | face slope | frame, flexure (MPa) | frame, tapered (MPa) "
             "| 2D (MPa) | 2D diff % | 2D GCI % | 2D convergence |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in data["stations"]:
        lines.append(f"| {r['part']} | {r['station']} | {r['x_mm']:.2f} | {r['fibre']} | {r['face_slope']:.3f} | "
                     f"{r['frame_von_mises']:.4g} | {r['frame_tapered_von_mises']:.4g} | {r['plane_von_mises']:.4g} | "
                     f"{_fmt(r['plane_diff_pct_of_scale'], 3)} | {_fmt(r['gci_pct'], 2)} | {r['convergence']} |")
    solid = [r for r in data["stations"] if r["solid_von_mises"] is not None]
    if solid:
        lines += ["", "| part | station | x (mm) | fibre | frame, tapered (MPa) | 3D (MPa) | 3D diff % | 3D GCI % "
                  "| 3D convergence | note |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in solid:
            # a 3D value within shear-lag distance of a fork or tongue is not beam theory's
            note = "shear lag" if not r["solid_comparable"] else ""
            lines.append(f"| {r['part']} | {r['station']} | {r['x_mm']:.2f} | {r['fibre']} | "
                         f"{r['frame_tapered_von_mises']:.4g} | {_fmt(r['solid_von_mises'])} | "
                         f"{_fmt(r['solid_diff_pct_of_scale'], 3)} | {_fmt(r['solid_gci_pct'], 2)} | "
                         f"{r['solid_convergence'] or '—'} | {note} |")
    lines += ["", "Differences are percentages of the station's larger fibre stress (frame, tapered); the tapered "
              "value equals the flexure formula's where both faces are parallel; — where the station carries "
              "only round-off."]
    lines += [f"- {note}" for note in data.get("notes", [])]
    lines += ["", "| part | bone sag over x (mm) | frame (µm) | 2D (µm) | 2D diff % | 2D GCI % | 3D (µm) | 3D diff % "
              "| 3D GCI % |", "|---|---|---|---|---|---|---|---|---|"]
    for r in data["bone_sag"]:
        lines.append(f"| {r['part']} | {', '.join(f'{x:.4g}' for x in r['x_mm'])} | {1e3 * r['frame_mm']:.4g} | "
                     f"{1e3 * r['plane_mm']:.4g} | {_fmt(r['plane_diff_pct'], 3)} | {_fmt(r['plane_gci_pct'], 2)} | "
                     f"{_fmt(None if r['solid_mm'] is None else 1e3 * r['solid_mm'])} | "
                     f"{_fmt(r['solid_diff_pct'], 3)} | "
                     f"{_fmt(r['solid_gci_pct'], 2)} |")
    lines += ["", "Sag: the displacement across the bone at mid-bone minus the chord through two points an "
              "eighth of the bone from each joint (outside the pin holes), free of rigid-body motion. The 2D plate "
              "is full width everywhere, so its tongues and fork cheeks are stiffer than the real ones the frame "
              "and the 3D model see."]
    lines += ["", "| part | hole | role | force (N) | peak 2D (MPa) | peak 3D (MPa) | nominal 2D (MPa) | Kt | "
              "2D convergence | 2D GCI % | 3D convergence |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in data["holes"]:
        role = r["role"] + (" (idealised z-hole)" if r["idealised"] else "")
        lines.append(f"| {r['part']} | {r['hole']} | {role} | {r['force_N']:.4g} | {r['peak_plane']:.4g} | "
                     f"{_fmt(r['peak_solid'])} | {r['nominal']:.4g} | {r['kt']:.3g} | {r['convergence']} | "
                     f"{_fmt(r['gci_pct'], 2)} | {r['solid_convergence'] or '—'} |")
    moments = [f"{r['part']} {r['hole']}" for r in data["holes"]
               if abs(r["moment_Nmm"]) > 1e-6 * max(r["force_N"], 1.0)]
    if moments:
        lines += ["", f"Kt is relative to the pin force's net-section stress alone; {', '.join(moments)} also "
                  "carries the clamp moment, which dominates its peak."]
    if data.get("corners"):
        lines += ["", "| corner | model | fillet r (mm) | finest value | convergence | GCI % | gate factors "
                  "(station: factor) |", "|---|---|---|---|---|---|---|"]
        for r in data["corners"]:
            lines.append(f"| {r['corner']} | {r['model']} | {r['fillet_radius_mm']:g} | {_fmt(r['value'], 4)} | "
                         f"{r['status']} | {_fmt(r['gci_pct'], 2)} | {r['gate_factors']} |")
        lines += ["", "Corners: the peak at each re-entrant corner's fillet (2D part model) or the Kt of its "
                  "thickness step (stepped or slotted bar); a sharp corner's peak grows at every refinement "
                  "(singular) and is never used: the gate fails it."]
    return "\n".join(lines)


def summary_rows(study) -> list[list]:
    rows = []
    for q in study.quantities:
        gci = None if q.gci_fine is None else 100.0 * q.gci_fine
        rows.append([
            f"{q.name} ({q.unit})", ", ".join(f"{v:.4g}" for v in q.values), q.label,
            _fmt(q.observed_order, 3), _fmt(q.extrapolated, 6), _fmt(gci, 3),
        ])
    return rows


def terminal_text(data) -> str:
    lines = [
        f"frame convergence at CD = {data['pose']['CD']:.2f}, DG = {data['pose']['DG']:.2f} mm "
        "(members subdivided into n, 2n, 4n, ... elements):",
        format_table(data["frame"]),
    ]
    if "verification" in data:
        kt = data["hole_kt"]
        lines += ["", "continuum verification (2D plane stress on each side profile; 3D P2 tetrahedra on "
                  + ", ".join(data["verification"]["solid_parts"]) + "):",
                  markdown_tables(data["verification"]["summary"]), "",
                  f"hole FoS (frame pin force over the net section x Kt): {kt['hole_fos']:.2f} at "
                  f"{kt['governing_hole']}; frame FoS {kt['frame_fos']:.2f}; the gate uses {kt['fos']:.2f}: "
                  f"{kt['uses']}"]
    return "\n".join(lines)


def json_data(data) -> dict:
    out = {"pose": data["pose"], "frame": data["frame"].to_dict()}
    if "verification" in data:
        out["verification"] = data["verification"]["summary"]
        out["hole_kt"] = data["hole_kt"]
    return out


def figures(data) -> dict[str, bytes]:
    return {"convergence_frame.png": convergence_png(data["frame"])}


def fields(data) -> dict[str, bytes]:
    """VTU files of the continuum fields (displacement, von Mises) for ParaView."""
    return dict(data.get("verification", {}).get("fields", {}))


def _edges_mm(config) -> str:
    """The 3D study's maximum edges, coarse to fine ("6, 4 and 3 mm")."""
    edges = [f"{h:.3g}" for h in solid_levels(config.design, SOLID_PARTS[0])]
    return f"{', '.join(edges[:-1])} and {edges[-1]} mm"


def convergence_section(config, levels: int = 4, pose=None, verified=None, kt=None, frame=None) -> Section:
    """``verified``/``kt``/``frame``: the verification, the hole-Kt data and the frame study (of
    ``levels``) if computed already (else computed here)."""
    pose = tuple(pose) if pose else worst_pose(config)
    data = ({"pose": {"CD": pose[0], "DG": pose[1]}, "frame": frame} if frame is not None
            else converge_data(config, levels, pose, progress=False, continuum=False))
    data["verification"] = verified if verified is not None else verification(config, pose)
    data["hole_kt"] = kt if kt is not None else hole_kt_factors(config, pose)
    kt = data["hole_kt"]
    md = "\n".join([
        f"Frame model at the worst pose (CD = {pose[0]:.2f}, DG = {pose[1]:.2f} mm), every member "
        "subdivided into n, 2n, 4n, ... elements (the default model is the second level); the CAD "
        "section is cut along each element, so refinement also samples the tapering phalanx ever finer. "
        "Observed order p, Richardson extrapolate and GCI (Fs = 1.25) after Celik et al. (2008); a divergent "
        "quantity is singular / mesh-dependent and gets no GCI.",
        "",
        markdown_table(SUMMARY_HEADERS, summary_rows(data["frame"])),
        "",
        "![Frame convergence](figures/convergence_frame.png)",
        "",
        "### Continuum verification",
        "",
        "The loads each phalanx carries in the frame solution, applied to a plane-stress P2 model of its CAD "
        f"side profile ({config.design.parts.width:g} mm thick, the part's width; pin and string loads as cosine "
        "bearing pressure on the hole half-surface)"
        + (f" and to a P2-tetrahedron model of the exported STL ({', '.join(data['verification']['solid_parts'])}; "
           "the half on one side of the mid-plane, held normal to it there, since the part and its loads are "
           "their own mirror images about it; its station values are the stress averaged across the fibre's "
           "flat width). "
           if data["verification"]["solid_parts"] else "; the 3D model is off (fea.solid_verification = false). ")
        + "Von Mises at bone stations compared with the frame's beam stress there. A station is at least one "
        "bone depth from every load introduction, since end disturbances decay like exp(-4.2 x / depth), and, to count "
        "for the 3D model, 0.75 widths from a fork slot or tongue (shear lag across the width); its label is its "
        "position along the bone. Where a face is inclined (the distal's palmar edge) the frame's N, V, M are "
        "also given with the exact wedge stresses (tapered-beam column): the flexure formula misses a term of "
        "order tan(α)·V·d/M there. Differences are relative to that value and also given as a percentage of the "
        "station's larger fibre stress, since a fibre near the neutral axis carries almost none. The 2D values "
        "get a GCI from three meshes (h = 2, 1.41, 1 mm; changes below 0.1 % are re-meshing noise, bounded by "
        f"3x the last change; the 3D study's TetGen meshes, at maximum edge {_edges_mm(config)}, have a floor of "
        f"{100 * SOLID_REMESH_NOISE:g} %). "
        "Deflection is compared as each bone's sag (mid-bone displacement minus the chord "
        "through the points an eighth of the bone from each joint, outside the pin holes), which rigid-body "
        "motion does not change.",
        "",
        markdown_tables(data["verification"]["summary"]),
        "",
        f"**Safety factor the gate uses: {kt['fos']:.2f}**, from the {kt['uses']}. "
        f"The frame gives {kt['frame_fos']:.2f}; the frame's pin force over the net section times the Kt "
        f"measured here gives {kt['hole_fos']:.2f} "
        f"(governing: {kt['governing_hole']}). VTU fields for ParaView are in `fields/`.",
    ])
    return Section("convergence", "Convergence and verification", md, json_data(data), figures(data))
