"""The FEA section: load case, one pose in detail, the sweep over the range of motion."""

from __future__ import annotations

from linkfinger.pipeline.finger.load_case import materials
from linkfinger.pipeline.modes.strength import member_allowable
from linkfinger.pipeline.output import figure_png
from linkfinger.pipeline.report.fea_figures import deformed_figure, sweep_figure
from linkfinger.pipeline.report.model import Section, markdown_table, text_table

MEMBER_HEADERS = ["member", "part", "max von Mises MPa", "FoS", "at mm", "fibre", "N (N)", "V (N)", "M (N mm)"]


def load_case_text(config) -> str:
    loads, material = config.loads, materials(config)[0]
    return (
        f"Tip force {loads.tip_N:g} N at K, at {loads.tip_angle:g}° from the distal axis "
        f"(-90° = normal to the pad, pressing it dorsally); strings C-D and D-G tension-only, "
        f"pretension {loads.string_N:g} N, Ø{loads.string_diameter:g} mm {loads.string_material}, "
        f"E = {loads.resolved_string_modulus:g} MPa; "
        f"rubber loops E-F and F-I {loads.rubber_N:g} N with the finger straight, k = {loads.rubber_stiffness:g} N/mm "
        "(their force at a pose grows with their stretch since); "
        f"MCP (A) clamped, pins at PIP (B) and DIP (H). Material {material.name}: E = {material.E:g} MPa, "
        f"allowable {material.yield_strength:g} MPa: {member_allowable(config)[1]}; {config.fea.theory} beams."
    )


def member_rows(result, yield_strength):
    rows = []
    for m in sorted(result.members, key=lambda m: -m.max_von_mises):
        fos = yield_strength / m.max_von_mises if m.max_von_mises > 0 else float("inf")
        rows.append([m.element, m.part, m.max_von_mises, fos, m.station, m.fibre, m.N, m.V, m.M])
    return rows


def sweep_text(result_sweep) -> str:
    w = result_sweep.worst
    n, m = result_sweep.shape
    return (f"sweep over the (CD, DG) stroke box, {n} x {m} grid + {len(result_sweep.refined)} refinement poses: "
            f"worst frame FoS {w.fos:.2f} at CD {w.CD:.2f}, DG {w.DG:.2f} mm (PIP {w.pip_deg:.1f}°, "
            f"DIP {w.dip_deg:.1f}°) in {w.worst.element} ({w.worst.part})")


SWEEP_ROWS = 10  # lowest grid poses listed under the map


def corner_table(corners) -> str:
    """The corner stress concentrations the gate applies (Markdown)."""
    def fmt(v):
        return "—" if v is None else f"{v:.3g}"

    rows = [[c["name"], c["member"], f"{c['position']:.3f}", f"{c['fillet_radius']:g}", fmt(c["peak_MPa"]),
             fmt(c["station_MPa"]), fmt(c["kt"]), c["note"]] for c in corners]
    return ("Re-entrant corners: the gate multiplies the frame's stress at each corner's station by its factor "
            "at every pose (a lug root: the 2D model's peak at its fillets, scaled to the real thickness, over "
            "the frame's stress there at the worst pose; a tongue shoulder or slot bottom: the stepped or slotted "
            "bar's Kt).\n\n"
            + markdown_table(["corner", "member", "station mm", "fillet r mm", "peak MPa", "frame MPa", "factor",
                              "note"],
                             rows, ".3g"))


def geometry_text(detail) -> str:
    """Linear theory's validity at the pose and the large-rotation answer beside it."""
    linear, large = detail.geometry.get("linear"), detail.geometry.get("large_rotations")
    if not linear:
        return ""
    text = (f"linear theory: largest member rotation {linear['max_rotation_rad']:.3g} rad "
            + ("(within" if linear["within"] else "(OUTSIDE") + f" its {linear['limit_rad']:g} rad limit)")
    if large and not large.get("converged", True):
        text += f"; {large['error']}"
    elif large:
        tip = large["tip_displacement_mm"]
        text += (f"; in large rotations: tip moves ({tip[0]:.3f}, {tip[1]:.3f}) mm against the linear "
                 f"({detail.tip_displacement[0]:.3f}, {detail.tip_displacement[1]:.3f}), max von Mises "
                 f"{large['max_von_mises_MPa']:.2f} MPa (FoS {large['fos']:.2f}), strings "
                 + ", ".join(f"{k} {v:.1f} N" for k, v in large["string_forces_N"].items()))
    elif not linear["within"]:
        text += '; set fea.geometry = "nonlinear" for the large-rotation answer'
    return text


def fea_data(config, detail, result_sweep, verdict) -> dict:
    """What `fea --json` prints and the report's FEA section holds; ``passed`` is the verdict's."""
    material = materials(config)[0]
    return {
        "load_case": {**{k: getattr(config.loads, k) for k in vars(config.loads)}, "material": material.name,
                      "allowable_MPa": material.yield_strength, "allowable_basis": member_allowable(config)[1],
                      "as_printed": config.material.as_printed, "theory": config.fea.theory},
        "pose": detail.to_dict(),
        "sweep": result_sweep.to_dict(),
        "min_fos": config.check.min_fos,
        "verdict": verdict.to_dict(),
        "passed": verdict.passed,
    }


def terminal_text(config, detail, result_sweep, verdict) -> str:
    material = materials(config)[0]
    w = detail.worst
    lines = [
        load_case_text(config),
        "",
        f"pose CD = {detail.CD:.2f} mm, DG = {detail.DG:.2f} mm "
        f"(PIP {detail.pip_deg:.1f}°, DIP {detail.dip_deg:.1f}°):",
        f"  max von Mises {detail.max_von_mises:.2f} MPa in {w.element} ({w.part}) at {w.station:.2f} mm, "
        f"{w.fibre} fibre; FoS {detail.fos:.2f}",
        f"  max displacement {detail.max_displacement:.3f} mm at {detail.max_displacement_node}; "
        f"string forces " + ", ".join(f"{k} {v:.1f} N" for k, v in detail.string_forces.items())
        + (f" (slack: {', '.join(detail.slack_strings)})" if detail.slack_strings else ""),
        f"  MCP reaction fx {detail.mcp_reaction['fx_N']:.2f} N, fy {detail.mcp_reaction['fy_N']:.2f} N, "
        f"mz {detail.mcp_reaction['mz_Nmm']:.1f} N mm; condition estimate {detail.condition_estimate:.2e}",
        f"  {geometry_text(detail)}",
        "",
        text_table(MEMBER_HEADERS, member_rows(detail, material.yield_strength)[:10], ".2f"),
        "",
        sweep_text(result_sweep),
        "",
        *verdict.lines,
    ]
    return "\n".join(lines)


def fea_section(config, detail, result_sweep, kt: dict, verdict) -> Section:
    """The FEA section at the sweep's worst pose ``detail``; ``kt`` is the hole Kt there. Its pass/fail
    claim is the verdict's strength part (print readiness is the parts section's)."""
    material = materials(config)[0]
    data = fea_data(config, detail, result_sweep, verdict)
    lowest = sorted(result_sweep.grid, key=lambda p: p.fos)[:SWEEP_ROWS]
    sweep_rows = [[p.pip_deg, p.dip_deg, p.CD, p.DG, p.max_von_mises, p.fos, p.member,
                   *[p.string_forces.get(s, 0.0) for s in ("CD", "DG")]] for p in lowest]
    md = "\n".join(
        [
            f"**Load case.** {load_case_text(config)}",
            "",
            f"**Worst pose** (PIP {detail.pip_deg:.1f}°, DIP {detail.dip_deg:.1f}°): max von Mises "
            f"**{detail.max_von_mises:.2f} MPa** in {detail.worst.element} ({detail.worst.part}), "
            f"safety factor **{detail.fos:.2f}** against the allowable {material.yield_strength:g} MPa "
            f"(required {config.check.min_fos:g}); max displacement {detail.max_displacement:.3f} mm.",
            "",
            "String forces equilibrium needs: " + ", ".join(f"{k} {v:.1f} N" for k, v in detail.string_forces.items())
            + f" (pretension {config.loads.string_N:g} N); rubber loops "
            + ", ".join(f"{k} {v:.2f} N" for k, v in detail.spring_forces.items()) + ".",
            f"MCP reactions: fx {detail.mcp_reaction['fx_N']:.2f} N, fy {detail.mcp_reaction['fy_N']:.2f} N, "
            f"mz {detail.mcp_reaction['mz_Nmm']:.1f} N mm.",
            "",
            f"**Geometry.** {geometry_text(detail)[0].upper() + geometry_text(detail)[1:]}.",
            "",
            "![Deformed finger](figures/fea_deformed.png)",
            "",
            markdown_table(MEMBER_HEADERS, member_rows(detail, material.yield_strength), ".2f"),
            "",
            "### Every reachable pose",
            "",
            "The finger is underactuated: an object that stops one phalanx lets the other close on, so "
            "every pair of string lengths (CD, DG) in the stroke box is reachable. "
            + sweep_text(result_sweep)[0].upper() + sweep_text(result_sweep)[1:] + ".",
            "",
            "![Frame safety factor of the paper's load case over every reachable pose](figures/fea_sweep.png)",
            "",
            f"The {len(lowest)} lowest poses of the grid:",
            "",
            markdown_table(["PIP °", "DIP °", "CD mm", "DG mm", "max σvm MPa", "FoS", "member", "T_CD N", "T_DG N"],
                           sweep_rows, ".2f"),
        ]
    )
    figures = {
        "fea_deformed.png": figure_png(deformed_figure(detail, material.yield_strength)),
        "fea_sweep.png": figure_png(sweep_figure(result_sweep, config.check.min_fos)),
    }
    data.update(gate_fos=verdict.fos, fos_uses=verdict.governs, hole_fos=verdict.hole_fos)
    # governs names places like "the intermediate bone B-H" and modes like "member stress (lateral)":
    # it is said after a colon, not inside brackets of its own
    md += (f"\n\n**Safety factor the gate uses: {verdict.fos:.2f}**, from {verdict.governs}. Beam stress alone "
           f"gives {verdict.frame_fos:.2f}, with the corner Kt {verdict.corner_fos:.2f}; the pin holes measured in "
           f"the continuum verification give {verdict.hole_fos:.2f} at {kt['governing_hole']}.")
    md += "\n\n" + corner_table(verdict.corners)
    strength_ok = not verdict.strength_reasons
    return Section("fea", "Frame FEA of the load case", md, data, figures, strength_ok,
                   list(verdict.strength_reasons))
