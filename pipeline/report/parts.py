"""The parts section and terminal tables: print-readiness checks, joint clearance, slicer estimates."""

from __future__ import annotations

from pathlib import Path

from linkfinger.cad.slicer import find_prusa_slicer
from linkfinger.pipeline.parts.readiness import failure_reasons, mass_figures, readiness_data, write_part_files
from linkfinger.pipeline.report.model import Section, markdown_table, text_table

CHECK_HEADERS = ["part", "check", "value", "limit", "unit", "pass", "margin"]
SLICER_HEADERS = ["part", "our estimate (g)", "slicer: part (g)", "slicer: support (g)", "slicer: skirt (g)",
                  "slicer: total (g)", "print time (min)", "filament (m)"]
MASS_SENTENCE = ("Our estimate is the part alone (shell + infill of the solid). PrusaSlicer's total (its "
                 "'filament used') includes the support and the skirt; its part-only figure, read from the "
                 "G-code's feature comments, is the one to compare the estimate with.")
# Counts (open edges, shells, degenerate faces) pass or fail; a margin of a count to its limit means nothing.
_COUNT_UNITS = ("edges", "faces", "shells")
MARGIN_ROWS = 6  # passing checks with the smallest margins shown beside the failures


def _grams(value) -> str:
    return "-" if value is None else f"{value:.2f}"


def slicer_rows(ready: dict) -> list[list]:
    rows = []
    for part, entry in ready["parts"].items():
        result = entry.get("slicer")
        if result is None:
            continue
        mass = mass_figures(entry)
        if result.ok:
            rows.append([part, _grams(mass["estimate_g"]), _grams(result.part_mass), _grams(result.support_mass),
                         _grams(result.other_mass), _grams(result.filament_mass),
                         f"{result.print_time / 60:.1f}", f"{result.filament_length / 1000:.3f}"])
        else:
            rows.append([part, _grams(mass["estimate_g"]), result.message, "-", "-", "-", "-", "-"])
    return rows


def slicer_status(ready: dict) -> str:
    if not ready.get("sliced"):
        return "PrusaSlicer not run (use --slice)."
    if find_prusa_slicer() is None:
        return "PrusaSlicer is not on PATH: no slicer estimates (install the Debian package prusa-slicer)."
    return "PrusaSlicer estimates (support where the part overhangs). " + MASS_SENTENCE


def margin(check) -> float | None:
    """How far the value lies inside its limit, as a fraction of the limit (negative: outside); None
    for a count, an informational figure or a zero limit."""
    if check.value is None or not check.limit or check.unit in _COUNT_UNITS:
        return None
    distance = abs(check.value - check.limit) / abs(check.limit)
    return distance if check.passed else -distance


def _row(part, c) -> list:
    m = margin(c)
    return [part, c.name, "-" if c.value is None else c.value, "-" if c.limit is None else c.limit, c.unit,
            "yes" if c.passed else "NO", "-" if m is None else f"{100.0 * m:+.0f}%"]


def check_rows(ready: dict) -> tuple[list[list], list[list]]:
    """(the failures and the MARGIN_ROWS passing checks nearest their limits, in that order; every
    other check, all passing), each row [part, check, value, limit, unit, pass, margin]."""
    checks = [(part, c) for part, entry in ready["parts"].items() for c in entry["report"].checks]
    failed = [pc for pc in checks if not pc[1].passed]
    failed.sort(key=lambda pc: (margin(pc[1]) is not None, margin(pc[1]) or 0.0))
    graded = sorted((pc for pc in checks if pc[1].passed and margin(pc[1]) is not None),
                    key=lambda pc: margin(pc[1]))
    first = failed + graded[:MARGIN_ROWS]
    shown = {id(c) for _, c in first}
    rest = [pc for pc in checks if id(pc[1]) not in shown]
    return [_row(*pc) for pc in first], [_row(*pc) for pc in rest]


def terminal_text(ready: dict) -> str:
    reasons = failure_reasons(ready)
    verdict = "all parts print-ready" if not reasons else "\n".join(f"FAIL: {r}" for r in reasons)
    c = ready["clearance"]
    first, rest = check_rows(ready)
    lines = [
        "failures and the checks nearest their limits (margin = distance to the limit / limit):",
        text_table(CHECK_HEADERS, first, ".3f"),
        "",
    ] + (["all other checks (all pass):", text_table(CHECK_HEADERS, rest, ".3f"), ""] if rest else []) + [
        f"joint clearance: smallest gap {c.min_gap:.3f} mm ({'collides' if c.collides else 'free'})",
    ]
    if ready.get("sliced"):
        lines += ["", slicer_status(ready)]
        if slicer_rows(ready):
            lines.append(text_table(SLICER_HEADERS, slicer_rows(ready)))
    return "\n".join(lines + [verdict])


def parts_section(config, out: Path, ready: dict) -> Section:
    """The parts section for the print readiness ``ready`` (parts.readiness.readiness); writes the part
    files to ``out/parts``. It claims pass/fail only when the gate requires print readiness."""
    write_part_files(config, out / "parts")
    data = readiness_data(ready)
    c = ready["clearance"]
    first, rest = check_rows(ready)
    md = "\n".join([
        "STL of each part and a 3MF of all three are in `parts/`; the checks run in each part's chosen "
        "print orientation. Failures come first, then the checks nearest their limits (margin = distance "
        "to the limit as a fraction of the limit).",
        "",
        markdown_table(CHECK_HEADERS, first, ".3f"),
        "",
        f"Joint clearance: smallest radial/axial/range-of-motion gap {c.min_gap:.3f} mm "
        f"({'parts collide' if c.collides else 'no collision'} over the CD x DG range).",
        "",
        slicer_status(ready),
        "",
        markdown_table(SLICER_HEADERS, slicer_rows(ready)) if slicer_rows(ready) else "",
    ] + (["", "### All other checks (all pass)", "", markdown_table(CHECK_HEADERS, rest, ".3f")] if rest else []))
    claim = data["passed"] if config.check.require_print_ready else None
    return Section("parts", "Parts and print readiness", md, data, {}, claim, data["reasons"])
