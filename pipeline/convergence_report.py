"""The convergence and verification section: which numbers are converged, which are mesh artefacts."""

from __future__ import annotations

from fea.convergence import convergence_png, format_table
from pipeline.frame_convergence import frame_convergence
from pipeline.report_model import Section, markdown_table

SUMMARY_HEADERS = ["quantity", "values coarse → fine", "convergence", "p", "extrapolated", "GCI fine %"]
SOLID_PARTS = ("proximal",)  # 3D P2-tetrahedron model (the costly one): the most loaded phalanx


def _fmt(value, digits=4):
    return "—" if value is None else f"{value:.{digits}g}"


def summary_rows(study) -> list[list]:
    rows = []
    for q in study.quantities:
        gci = None if q.gci_fine is None else 100.0 * q.gci_fine
        rows.append([
            f"{q.name} ({q.unit})", ", ".join(f"{v:.4g}" for v in q.values), q.label,
            _fmt(q.observed_order, 3), _fmt(q.extrapolated, 6), _fmt(gci, 3),
        ])
    return rows


def worst_pose(config) -> tuple[float, float]:
    """The pose of the lowest safety factor over the configured sweep."""
    from pipeline.fea_report import run_fea

    _, result_sweep = run_fea(config)
    return result_sweep.worst.CD, result_sweep.worst.DG


def verification(config, pose, levels: int = 3, solid_parts=None, progress: bool = False) -> dict:
    """Continuum verification at ``pose`` as plain data: JSON summary, Markdown tables, VTU bytes.

    Plain data so that it can be computed in another process while the report does the rest.
    ``solid_parts`` defaults to SOLID_PARTS, or none when ``fea.solid_verification`` is off.
    """
    from pipeline.continuum_verification import continuum_verification, markdown_tables, summary, vtu_bytes

    if solid_parts is None:
        solid_parts = SOLID_PARTS if config.fea.solid_verification else ()

    data = continuum_verification(config, pose, levels, solid_parts, progress)
    fields = {f"{part}_{kind}.vtu": vtu_bytes(result)
              for kind, results in (("2d", data["plane"]), ("3d", data["solid"]))
              for part, result in results.items()}
    return {"summary": summary(data), "markdown": markdown_tables(data), "fields": fields,
            "solid_parts": list(solid_parts)}


def hole_kt(config, pose) -> dict:
    from pipeline.continuum_verification import hole_kt_factors

    return hole_kt_factors(config, pose)


def converge_data(config, levels: int, pose=None, progress=True, continuum=True) -> dict:
    pose = tuple(pose) if pose else worst_pose(config)
    data = {"pose": {"CD": pose[0], "DG": pose[1]}, "frame": frame_convergence(config, pose, levels, progress)}
    if continuum:
        data["verification"] = verification(config, pose, progress=progress)
        data["hole_kt"] = hole_kt(config, pose)
    return data


def terminal_text(data) -> str:
    lines = [
        f"frame convergence at CD = {data['pose']['CD']:.2f}, DG = {data['pose']['DG']:.2f} mm "
        "(members subdivided into n, 2n, 4n, ... elements):",
        format_table(data["frame"]),
    ]
    if "verification" in data:
        kt = data["hole_kt"]
        lines += ["", "continuum verification (2D plane stress on each side profile; 3D P2 tetrahedra on "
                  + ", ".join(data["verification"]["solid_parts"]) + "):", data["verification"]["markdown"], "",
                  f"hole FoS (frame pin force over the net section x Kt): {kt['hole_fos']:.2f} at "
                  f"{kt['governing_hole']}; frame FoS {kt['frame_fos']:.2f}; the gate uses {kt['fos']:.2f}: {kt['uses']}"]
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


def convergence_section(config, levels: int = 4, pose=None, verified=None, kt=None) -> Section:
    """``verified``/``kt``: the verification and hole-Kt data if computed already (else computed here)."""
    pose = tuple(pose) if pose else worst_pose(config)
    data = converge_data(config, levels, pose, progress=False, continuum=False)
    data["verification"] = verified if verified is not None else verification(config, pose)
    data["hole_kt"] = kt if kt is not None else hole_kt(config, pose)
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
        "side profile (16 mm thick; pin and string loads as cosine bearing pressure on the hole half-surface) "
        + (f"and to a P2-tetrahedron model of the exported STL ({', '.join(data['verification']['solid_parts'])}; "
           "its station values are the stress averaged across the fibre's flat width). "
           if data["verification"]["solid_parts"] else "(the 3D model is off: fea.solid_verification = false). ")
        + "Von Mises at bone stations compared with the frame's beam stress there. A station is at least one "
        "bone depth from every load introduction (end disturbances decay like exp(-4.2 x / depth)) and, to count "
        "for the 3D model, 0.75 widths from a fork slot or tongue (shear lag across the width); its label is its "
        "position along the bone. Where a face is inclined (the distal's palmar edge) the frame's N, V, M are "
        "also given with the exact wedge stresses (tapered-beam column): the flexure formula misses a term of "
        "order tan(α)·V·d/M there. Differences are relative to that value and also given as a percentage of the "
        "station's larger fibre stress, since a fibre near the neutral axis carries almost none. The 2D values "
        "get a GCI from three meshes (h = 2, 1, 0.5 mm; changes below 0.1 % are re-meshing noise, bounded by "
        "3x the last change). Deflection is compared as each bone's sag (mid-bone displacement minus the chord "
        "through the points one element from the joints), which rigid-body motion does not change.",
        "",
        data["verification"]["markdown"],
        "",
        f"**Safety factor the gate uses: {kt['fos']:.2f}** ({kt['uses']}). The frame gives {kt['frame_fos']:.2f}; "
        f"the frame's pin force over the net section times the Kt measured here gives {kt['hole_fos']:.2f} "
        f"(governing: {kt['governing_hole']}). VTU fields for ParaView are in `fields/`.",
    ])
    return Section("convergence", "Convergence and verification", md, json_data(data), figures(data))
