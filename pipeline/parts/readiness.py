"""The parts as files and as prints: STL/3MF, print-readiness per part, joint clearance, slicer runs."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from pathlib import Path

from linkfinger.cad import export
from linkfinger.cad.clearance import clearance_report
from linkfinger.cad.orientation import posed
from linkfinger.cad.printability import check_printability_in_best_orientation
from linkfinger.cad.slicer import slice_mesh
from linkfinger.cad.solids_profiles import PART_NAMES as PARTS
from linkfinger.pipeline.output import prepare_directory, write_atomic
from linkfinger.pipeline.progress import progress_bar


class ReadinessStopped(Exception):
    """:func:`readiness` was stopped by its caller (its ``stop`` event set) before it finished."""


STOP_POLL_S = 0.1  # s: how often the readiness looks at its stop event while it waits for a slicer run


def readiness(config, slice_parts: bool = False, progress: bool = False, slicers_at_once: int | None = None,
              stop=None) -> dict:
    """Print-readiness of every part in its chosen orientation, plus the joint clearances.

    With ``slice_parts``, PrusaSlicer (when on PATH) slices each part in that orientation, with
    support where the part has overhangs, for its own time and filament estimate: up to
    ``slicers_at_once`` slicer processes at a time (default one a part; ~85 MB each).
    ``stop``: a ``threading.Event``; once it is set (a caller that runs this in a thread has failed),
    no further part is checked or sliced, the slicer runs still queued are cancelled (a running one
    ends first) and :class:`ReadinessStopped` is raised.
    """
    if slicers_at_once is not None and (isinstance(slicers_at_once, bool) or not isinstance(slicers_at_once, int)
                                        or slicers_at_once < 1):
        raise ValueError(f"slicers_at_once = {slicers_at_once!r} must be an integer >= 1")  # a caller's bug
    design = config.design
    settings = config.print_settings  # the filament density resolved from the material
    parts, slicing = {}, {}

    def check_stop():
        if stop is not None and stop.is_set():
            for future in slicing.values():
                future.cancel()
            raise ReadinessStopped("print readiness stopped by its caller")

    # the slicer runs in its own processes: start each part as soon as it is checked and measure
    # the clearances meanwhile
    with ThreadPoolExecutor(max_workers=slicers_at_once or len(PARTS)) as pool, \
            progress_bar("print-readiness", len(PARTS) + 1, quiet=not progress) as tick:
        for part in PARTS:
            check_stop()
            tick()
            mesh = export.part_mesh(design, part)
            choice, report = check_printability_in_best_orientation(mesh, settings)
            parts[part] = {"orientation": choice.to_dict(), "report": report, "passed": report.passed}
            if slice_parts:
                support = ("--support-material",) if (report["overhang_area"].value or 0) > 0 else ()
                slicing[part] = pool.submit(slice_mesh, posed(mesh, choice.transform), settings,
                                            extra_args=support)
        check_stop()
        clearance = clearance_report(design)
        tick()
        for part, future in slicing.items():
            while True:
                check_stop()
                try:
                    parts[part]["slicer"] = future.result(timeout=None if stop is None else STOP_POLL_S)
                    break
                except FutureTimeout:
                    continue
    return {"parts": parts, "clearance": clearance, "sliced": slice_parts}


def failure_reasons(ready: dict) -> list[str]:
    reasons = []
    for part, entry in ready["parts"].items():
        for check in entry["report"].checks:
            if not check.passed:
                limit = "" if check.limit is None else f" (limit {check.limit:g} {check.unit})"
                value = "n/a" if check.value is None else f"{check.value:g} {check.unit}"
                reasons.append(f"part {part} is not print-ready: {check.name} = {value}{limit}; {check.detail}")
    clearance = ready["clearance"]
    if clearance.collides:
        reasons.append(
            f"parts collide or touch: smallest joint/motion gap {clearance.min_gap:.3f} mm "
            f"< {clearance.tolerance:g} mm"
        )
    return reasons


def write_part_files(config, directory: str | Path, pose=None) -> dict[str, Path]:
    """STL per part, one 3MF of the three, and an assembly STL at ``pose`` (default: straight)."""
    out = prepare_directory(directory)
    design = config.design
    written = {}
    for part in PARTS:
        written[f"{part}.stl"] = write_atomic(out / f"{part}.stl", export.part_stl(design, part))
    written["parts.3mf"] = write_atomic(out / "parts.3mf", export.parts_3mf(design))
    cd, dg = pose if pose is not None else (design.linkage.range_of("CD")[1], design.linkage.range_of("DG")[1])
    written["assembly.stl"] = write_atomic(out / "assembly.stl", export.assembly_stl(design, cd, dg))
    return written


MASS_NOTE = ("estimate_g is ours (cad.printability: shell + infill of the solid, no support, no skirt); "
             "slicer_total_g is PrusaSlicer's 'filament used', which includes the support and the skirt; "
             "slicer_part_g is its extrusion of the part alone (from the G-code's feature comments), the figure "
             "to compare the estimate with")


def mass_figures(entry: dict) -> dict:
    """One part's mass (g): our estimate, and the slicer's part, support, skirt and total when sliced."""
    estimate = entry["report"]["estimated_mass"].value
    result = entry.get("slicer")
    ok = result is not None and result.ok
    return {"estimate_g": estimate,
            "slicer_part_g": result.part_mass if ok else None,
            "slicer_support_g": result.support_mass if ok else None,
            "slicer_skirt_g": result.other_mass if ok else None,
            "slicer_total_g": result.filament_mass if ok else None}


def readiness_data(ready: dict) -> dict:
    def slicer(entry):
        result = entry.get("slicer")
        return None if result is None else {
            "available": result.available, "ok": result.ok, "message": result.message,
            "print_time_s": result.print_time, "filament_g": result.filament_mass,
            "filament_mm": result.filament_length, "part_g": result.part_mass,
            "support_g": result.support_mass, "skirt_g": result.other_mass}

    return {
        "parts": {p: {"passed": e["passed"], "orientation": e["orientation"], "checks": e["report"].to_dict(),
                      "mass": mass_figures(e), "slicer": slicer(e)}
                  for p, e in ready["parts"].items()},
        "mass_note": MASS_NOTE,
        "clearance": ready["clearance"].to_dict(),
        "passed": not failure_reasons(ready),
        "reasons": failure_reasons(ready),
    }
