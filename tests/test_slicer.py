"""PrusaSlicer wrapper: parsing against known G-code text, failure reporting, a real slice."""
import math
import stat

import manifold3d as m3
import numpy as np
import pytest
import trimesh

import linkfinger.cad.slicer as slicer
from linkfinger.cad.printability import PrintSettings
from linkfinger.cad.slicer import (
    SlicerError,
    feature_extrusion,
    mass_by_feature,
    parse_duration,
    parse_gcode_figures,
    slice_mesh,
    slice_stl,
)

GCODE_TAIL = """G1 X10 Y10
; filament used [mm] = 1365.87
; filament used [cm3] = 3.29
; filament used [g] = 4.07, 0.50
; estimated printing time (normal mode) = 1h 18m 14s
; estimated first layer printing time (normal mode) = 1m 2s
"""


# PrusaSlicer's pattern: absolute E (M82) reset by G92 E0 per layer, a retraction (E-only, negative)
# and its re-prime (E-only, positive) between features, travel moves without E.
FEATURE_GCODE = """M82 ; use absolute distances for extrusion
G92 E0
;TYPE:Skirt/Brim
G1 X10 Y10 E1.5
G1 E-0.8 F2100 ; retract
G92 E0
G1 X20 Y10 F9000 ; travel
G1 E0.8 F2100 ; re-prime
;TYPE:External perimeter
G1 X30 Y10 E3.8
G1 X30 Y20 E6.8 ; comment E99
;TYPE:Support material
G1 X40 Y20 E8.0
G1 X40.5 Y20 E7.5 ; a wipe retracts while moving: not extrusion
G92 E0
;TYPE:Internal infill
M83 ; relative from here
G1 X41 Y21 E0.25
G1 Z0.4 E1.0 ; E with no X/Y: a re-prime in relative mode
G1 X42 Y22 E.75
;TYPE:Support material interface
G1 X43 Y22 E0.5
"""


def test_feature_extrusion_of_hand_written_gcode():
    # skirt 1.5; perimeter 3.8 - 0.8 + 3.0 = 6.0 (measured from the re-primed 0.8); support 1.2 + 0.5;
    # infill 0.25 + 0.75 (relative)
    assert feature_extrusion(FEATURE_GCODE) == pytest.approx({
        "Skirt/Brim": 1.5, "External perimeter": 6.0, "Support material": 1.2, "Internal infill": 1.0,
        "Support material interface": 0.5})
    # split in proportion to length: 10.2 mm in all, 2 g -> part 7 mm, support 1.7 mm, skirt 1.5 mm
    split = mass_by_feature(FEATURE_GCODE, 2.0, 10.2)
    assert split == pytest.approx({"part_mass": 2.0 * 7.0 / 10.2, "support_mass": 2.0 * 1.7 / 10.2,
                                   "other_mass": 2.0 * 1.5 / 10.2})
    # features that do not add up to the slicer's own total, or no features at all: no split
    assert mass_by_feature(FEATURE_GCODE, 2.0, 12.0) is None
    assert mass_by_feature("G92 E0\nG1 X1 Y1 E2\n", 1.0, 2.0) is None


def cube_mesh(side=20.0) -> trimesh.Trimesh:
    mesh = m3.Manifold.cube((side, side, side)).to_mesh64()
    return trimesh.Trimesh(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts), process=False)


def test_parse_figures_and_durations():
    figures = parse_gcode_figures(GCODE_TAIL)
    assert figures == pytest.approx({"filament_length": 1365.87, "filament_volume": 3.29,
                                     "filament_mass": 4.57, "print_time": 3600 + 18 * 60 + 14})
    assert parse_duration("2d 3s") == 2 * 86400 + 3
    assert parse_duration("45s") == 45
    with pytest.raises(SlicerError, match="print time = 'soon'"):
        parse_duration("soon")
    assert parse_gcode_figures("G28\n") == {}


def test_missing_slicer_is_a_result_not_an_exception(monkeypatch, tmp_path):
    monkeypatch.setattr(slicer.shutil, "which", lambda name: None)
    stl = tmp_path / "cube.stl"
    cube_mesh().export(stl)
    result = slice_stl(stl)
    assert not result.available and not result.ok and "not found on PATH" in result.message
    assert result.filament_mass is None


def _fake_slicer(tmp_path, body: str) -> str:
    script = tmp_path / "fake-slicer"
    script.write_text("#!/bin/sh\n" + body + "\n")
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    return str(script)


def test_failure_and_timeout_are_reported(monkeypatch, tmp_path):
    stl = tmp_path / "cube.stl"
    cube_mesh().export(stl)
    failing = _fake_slicer(tmp_path, "echo 'Error: mesh is broken' >&2; exit 3")
    monkeypatch.setattr(slicer, "find_prusa_slicer", lambda: failing)
    result = slice_stl(stl)
    assert result.available and not result.ok and "exit code 3" in result.message and "broken" in result.message
    sleeping = _fake_slicer(tmp_path, "sleep 5")
    monkeypatch.setattr(slicer, "find_prusa_slicer", lambda: sleeping)
    result = slice_stl(stl, timeout=0.3)
    assert not result.ok and "timed out after 0.3 s" in result.message
    with pytest.raises(SlicerError, match="timeout = -1"):
        slice_stl(stl, timeout=-1)
    with pytest.raises(SlicerError, match="stl_path = .*missing.stl"):
        slice_stl(tmp_path / "missing.stl")


@pytest.mark.skipif(slicer.find_prusa_slicer() is None, reason="prusa-slicer is not on PATH")
@pytest.mark.parametrize("infill, plastic", [
    (0.2, 3136.0),  # hand: shell 2400 mm^2 x 0.8 mm + 20 % of the remaining 6080 mm^3 = 3136 mm^3 of PLA
    (1.0, 8000.0),  # solid (the default): the whole cube, sliced with lines (gyroid refuses 100 %)
])
def test_slice_20mm_cube_matches_hand_estimate(infill, plastic):
    settings = PrintSettings(infill_fraction=infill)
    result = slice_mesh(cube_mesh(20.0), settings, timeout=60)
    assert result.ok, result.message
    hand_mass = plastic * 1.24 / 1000.0
    assert result.filament_mass == pytest.approx(hand_mass, rel=0.20)
    # the slicer's own figures agree with each other: length x filament cross-section x density
    from_length = result.filament_length * math.pi * (1.75 / 2) ** 2 * 1.24 / 1000.0
    assert result.filament_mass == pytest.approx(from_length, rel=0.01)
    assert 60.0 < result.print_time < 3 * 3600.0


@pytest.mark.skipif(slicer.find_prusa_slicer() is None, reason="prusa-slicer is not on PATH")
@pytest.mark.parametrize("part", ("proximal", "intermediate", "distal"))
def test_prusaslicer_slices_each_default_part(part):
    """G-code is exported for every default phalanx in its print orientation, with support."""
    from linkfinger.cad import export
    from linkfinger.cad.design import Design
    from linkfinger.cad.orientation import posed
    from linkfinger.cad.printability import check_printability_in_best_orientation, estimate_material

    mesh = export.part_mesh(Design(), part)
    choice, _ = check_printability_in_best_orientation(mesh)
    result = slice_mesh(posed(mesh, choice.transform), PrintSettings(), timeout=120,
                        extra_args=("--support-material",))
    assert result.ok, result.message
    # the slicer's mass is of the same order as our shell + infill estimate (support adds to it)
    ours = estimate_material(mesh, PrintSettings())
    assert 0.8 * ours.mass < result.filament_mass < 2.5 * ours.mass
    assert result.print_time > 60.0
    # its total is the part, the support and the skirt
    assert result.part_mass + result.support_mass + result.other_mass == pytest.approx(result.filament_mass)
    assert result.support_mass > 0.0


@pytest.mark.skipif(slicer.find_prusa_slicer() is None, reason="prusa-slicer is not on PATH")
def test_part_and_support_split_agrees_with_a_slice_without_support():
    """The G-code's feature split against a second, independent slice of the proximal phalanx
    without support: the part-only mass is the same, and the support is the difference of totals."""
    from linkfinger.cad import export
    from linkfinger.cad.design import Design
    from linkfinger.cad.orientation import posed
    from linkfinger.cad.printability import check_printability_in_best_orientation, estimate_material

    mesh = export.part_mesh(Design(), "proximal")
    choice, _ = check_printability_in_best_orientation(mesh)
    part = posed(mesh, choice.transform)
    with_support = slice_mesh(part, PrintSettings(), timeout=120, extra_args=("--support-material",))
    without = slice_mesh(part, PrintSettings(), timeout=120)
    assert with_support.ok and without.ok, (with_support.message, without.message)
    assert without.support_mass == 0.0 and with_support.support_mass > 0.5
    # the slicer rounds its grams to 0.01 g: the figures agree to that
    assert with_support.part_mass == pytest.approx(without.part_mass, abs=0.02)
    skirt_change = with_support.other_mass - without.other_mass  # the skirt goes round the support too
    assert with_support.support_mass == pytest.approx(
        with_support.filament_mass - without.filament_mass - skirt_change, abs=0.02)
    # our estimate is of the part alone: it compares with the part-only figure (solid infill)
    ours = estimate_material(mesh, PrintSettings()).mass
    assert ours == pytest.approx(with_support.part_mass, rel=0.05)
    assert abs(ours - with_support.part_mass) < abs(ours - with_support.filament_mass)


@pytest.mark.skipif(slicer.find_prusa_slicer() is None, reason="prusa-slicer is not on PATH")
def test_slicing_one_part_at_a_time_gives_the_parallel_runs_figures():
    """The report slices one part at a time (its memory peak): the same G-code figures as the three
    slicer processes at once (to the slicer's rounding)."""
    from linkfinger.pipeline.config.loader import load_config
    from linkfinger.pipeline.parts.readiness import readiness

    config = load_config(None)
    parallel = readiness(config, slice_parts=True)
    one_at_a_time = readiness(config, slice_parts=True, slicers_at_once=1)
    for part, entry in parallel["parts"].items():
        a, b = entry["slicer"], one_at_a_time["parts"][part]["slicer"]
        assert a.ok and b.ok, (a.message, b.message)
        assert a.filament_mass > 0.5 and a.print_time > 60.0
        # PrusaSlicer's own runs of one input differ: by its rounding of the grams (0.01 g), and its
        # print time by a few seconds (1 s and 3 s of ~70-80 min seen, in runs one after the other)
        assert b.filament_mass == pytest.approx(a.filament_mass, abs=0.011)
        assert b.print_time == pytest.approx(a.print_time, rel=2e-3)
        assert (b.part_mass, b.support_mass) == pytest.approx((a.part_mass, a.support_mass), abs=0.011)
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="slicers_at_once"):
            readiness(config, slice_parts=True, slicers_at_once=bad)


def test_a_stopped_readiness_slices_no_further_part(monkeypatch):
    """The report runs the readiness in a thread beside its strength analysis; when that fails, the
    readiness is stopped: the slicer run under way ends, the queued ones never start."""
    import threading
    import time

    import linkfinger.pipeline.parts.readiness as readiness_module
    from linkfinger.pipeline.config.loader import load_config

    stop, started = threading.Event(), []

    def slow_slice(mesh, settings, extra_args=()):
        started.append(time.perf_counter())
        stop.set()  # the caller fails while the first part is being sliced
        time.sleep(0.5)
        return slicer.SliceResult(True, True, "sliced")

    monkeypatch.setattr(readiness_module, "slice_mesh", slow_slice)
    config = load_config(None)
    with pytest.raises(readiness_module.ReadinessStopped):
        readiness_module.readiness(config, slice_parts=True, slicers_at_once=1, stop=stop)
    assert len(started) == 1
    # not stopped: every part is sliced
    stop, started = threading.Event(), []
    monkeypatch.setattr(readiness_module, "slice_mesh", lambda mesh, settings, extra_args=():
                        started.append(1) or slicer.SliceResult(True, True, "sliced"))
    done = readiness_module.readiness(config, slice_parts=True, slicers_at_once=1, stop=stop)
    assert len(started) == 3 and all(e["slicer"].ok for e in done["parts"].values())


def test_a_report_that_fails_in_its_strength_stops_its_readiness(monkeypatch, tmp_path):
    """build_sections sets the readiness thread's stop event when the strength analysis raises."""
    import threading

    import linkfinger.pipeline.report.document as document
    from linkfinger.pipeline.config.loader import load_config
    from linkfinger.pipeline.errors import AnalysisError
    from linkfinger.pipeline.parts.readiness import ReadinessStopped

    seen = {}

    def readiness_waiting_for_stop(config, slice_parts=False, progress=False, slicers_at_once=None, stop=None):
        seen["stopped"] = stop.wait(30.0)
        raise ReadinessStopped("stopped")

    def failing_strength(config, sweep):
        raise AnalysisError("strength failed")

    class Worker:
        def verify(self, pose):
            pass

    monkeypatch.setattr(document, "cached_readiness", readiness_waiting_for_stop)
    monkeypatch.setattr(document, "cached_strength", failing_strength)
    config = load_config(overrides=["fea.sweep_grid=3"])
    with pytest.raises(AnalysisError, match="strength failed"):
        document.build_sections(config, tmp_path, worker=Worker())
    assert seen["stopped"] is True and not any(t.name.startswith("ThreadPoolExecutor") and t.is_alive()
                                               for t in threading.enumerate())
