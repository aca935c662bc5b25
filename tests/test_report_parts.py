"""The parts section's tables: failures and the tightest margins first, every check kept, the mass split."""
import re

import pytest

from linkfinger.cad.printability import CheckResult, PrintabilityReport
from linkfinger.cad.slicer import SliceResult
from linkfinger.pipeline.report import parts
from linkfinger.pipeline.report.html import render_html
from linkfinger.pipeline.report.model import Section


def check(name, value, limit, unit, passed):
    return CheckResult(name, value, limit, unit, passed, "")


def ready_dict(slicer=None):
    a = PrintabilityReport((
        check("closed", 0.0, 0.0, "edges", True),
        check("min_wall_thickness", 0.9, 0.8, "mm", True),  # +12.5 %
        check("overhang_area", 900.0, 800.0, "mm^2", False),  # -12.5 %
        check("estimated_mass", 5.0, None, "g", True),
    ))
    b = PrintabilityReport((
        check("closed", 3.0, 0.0, "edges", False),  # a count: no margin
        check("min_hole_diameter", 1.5, 1.0, "mm", True),  # +50 %
        check("first_layer_area", 11.0, 10.0, "mm^2", True),  # +10 %
        check("fits_build_volume", 0.2, 1.0, "fraction", True),  # +80 %
    ))
    entries = {"a": {"report": a, "passed": False, "orientation": {}},
               "b": {"report": b, "passed": False, "orientation": {}}}
    if slicer is not None:
        entries["a"]["slicer"] = slicer
    return {"parts": entries, "sliced": slicer is not None}


def test_failures_then_smallest_margins_and_every_row_kept(monkeypatch):
    monkeypatch.setattr(parts, "MARGIN_ROWS", 2)
    first, rest = parts.check_rows(ready_dict())
    # the count failure (no margin) first, then the overhang 12.5 % over its limit
    assert [(r[0], r[1], r[6]) for r in first] == [
        ("b", "closed", "-"), ("a", "overhang_area", "-12%"),
        # then the two passing checks nearest their limits: 10 % and 12.5 % inside
        ("b", "first_layer_area", "+10%"), ("a", "min_wall_thickness", "+12%")]
    assert all(r[5] == "yes" for r in rest)
    shown = sorted((r[0], r[1]) for r in first + rest)
    every = sorted((p, c.name) for p, e in ready_dict()["parts"].items() for c in e["report"].checks)
    assert shown == every


def test_margin_is_relative_to_the_limit():
    assert parts.margin(check("x", 1.5, 1.0, "mm", True)) == pytest.approx(0.5)
    assert parts.margin(check("x", 900.0, 800.0, "mm^2", False)) == pytest.approx(-0.125)
    assert parts.margin(check("x", 0.25, 1.0, "fraction", True)) == pytest.approx(0.75)
    for no_margin in (check("x", 0.0, 0.0, "mm^2", True), check("x", 1.0, 1.0, "shells", True),
                      check("x", 5.0, None, "g", True), check("x", None, 1.0, "mm", False)):
        assert parts.margin(no_margin) is None


def test_the_folded_table_survives_html_and_the_mass_is_split(monkeypatch):
    monkeypatch.setattr(parts, "find_prusa_slicer", lambda: "/usr/bin/prusa-slicer")
    sliced = SliceResult(True, True, "sliced", filament_mass=7.41, filament_length=2480.0,
                         filament_volume=5.98, print_time=3000.0, part_mass=5.47, support_mass=1.90,
                         other_mass=0.04)
    ready = ready_dict(sliced)
    first, rest = parts.check_rows(ready)
    md = "\n".join([parts.markdown_table(parts.CHECK_HEADERS, first), "", "### All other checks (all pass)", "",
                    parts.markdown_table(parts.CHECK_HEADERS, rest), "", parts.slicer_status(ready), "",
                    parts.markdown_table(parts.SLICER_HEADERS, parts.slicer_rows(ready))])
    page = render_html([Section("parts", "Parts", md, {})], {})
    rows = [line for line in md.splitlines() if line.startswith("|") and not re.fullmatch(r"\|(-+\|)+", line)]
    assert page.count("<tr") == len(rows)
    assert "All other checks (all pass)</h3>" in page
    # the slicer row: our estimate, the slicer's part, support, skirt and total, each in grams
    assert parts.slicer_rows(ready)[0][:6] == ["a", "5.00", "5.47", "1.90", "0.04", "7.41"]
    assert "includes the support and the skirt" in parts.slicer_status(ready)
