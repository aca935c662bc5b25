"""The parts section and terminal tables: print-readiness checks, joint clearance, slicer estimates."""

from __future__ import annotations

from pathlib import Path

from linkfinger.cad.slicer import find_prusa_slicer
from linkfinger.pipeline.parts.readiness import failure_reasons, readiness_data, write_part_files
from linkfinger.pipeline.report.model import Section, markdown_table, text_table

CHECK_HEADERS = ["part", "check", "value", "limit", "unit", "pass"]


def slicer_rows(ready: dict) -> list[list]:
    rows = []
    for part, entry in ready["parts"].items():
        result = entry.get("slicer")
        if result is None:
            continue
        if result.ok:
            rows.append([part, f"{result.print_time / 60:.1f} min", f"{result.filament_mass:.2f} g",
                         f"{result.filament_length / 1000:.3f} m"])
        else:
            rows.append([part, result.message, "-", "-"])
    return rows


def slicer_status(ready: dict) -> str:
    if not ready.get("sliced"):
        return "PrusaSlicer not run (use --slice)."
    if find_prusa_slicer() is None:
        return "PrusaSlicer is not on PATH: no slicer estimates (install the Debian package prusa-slicer)."
    return "PrusaSlicer estimates (support where the part overhangs):"


def check_rows(ready: dict) -> list[list]:
    rows = []
    for part, entry in ready["parts"].items():
        for c in entry["report"].checks:
            rows.append([part, c.name, "-" if c.value is None else c.value,
                         "-" if c.limit is None else c.limit, c.unit, "yes" if c.passed else "NO"])
    return rows


def terminal_text(ready: dict) -> str:
    reasons = failure_reasons(ready)
    verdict = "all parts print-ready" if not reasons else "\n".join(f"FAIL: {r}" for r in reasons)
    c = ready["clearance"]
    lines = [
        text_table(CHECK_HEADERS, check_rows(ready), ".3f"),
        "",
        f"joint clearance: smallest gap {c.min_gap:.3f} mm ({'collides' if c.collides else 'free'})",
    ]
    if ready.get("sliced"):
        lines += ["", slicer_status(ready)]
        if slicer_rows(ready):
            lines.append(text_table(["part", "print time", "filament", "length"], slicer_rows(ready)))
    return "\n".join(lines + [verdict])


def parts_section(config, out: Path, ready: dict) -> Section:
    """The parts section for the print readiness ``ready`` (parts.readiness.readiness); writes the part
    files to ``out/parts``. It claims pass/fail only when the gate requires print readiness."""
    write_part_files(config, out / "parts")
    data = readiness_data(ready)
    c = ready["clearance"]
    md = "\n".join([
        "STL of each part and a 3MF of all three are in `parts/`; the checks run in each part's chosen "
        "print orientation.",
        "",
        markdown_table(CHECK_HEADERS, check_rows(ready), ".3f"),
        "",
        f"Joint clearance: smallest radial/axial/range-of-motion gap {c.min_gap:.3f} mm "
        f"({'parts collide' if c.collides else 'no collision'} over the CD x DG range).",
        "",
        slicer_status(ready),
        "",
        markdown_table(["part", "print time", "filament", "length"], slicer_rows(ready)) if slicer_rows(ready)
        else "",
    ])
    claim = data["passed"] if config.check.require_print_ready else None
    return Section("parts", "Parts and print readiness", md, data, {}, claim, data["reasons"])
