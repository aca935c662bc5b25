"""`linkfinger check`: the CI gate. Fails on a low worst-case safety factor or an unprintable part."""

from __future__ import annotations

from linkfinger.pipeline.continuum.hole_kt import hole_kt_factors
from linkfinger.pipeline.finger.load_case import run_fea
from linkfinger.pipeline.parts.readiness import failure_reasons, readiness
from linkfinger.pipeline.progress import progress_bar


def run_gate(config, progress: bool = True) -> dict:
    """{"passed", "lines" (one per failure, or the verdict), "fos", "min_fos", "reasons"}."""
    reasons = []
    with progress_bar("check: pose sweep", config.fea.sweep_poses, quiet=not progress) as tick:
        detail, result_sweep = run_fea(config, None, None, tick)
    worst = result_sweep.worst
    kt = hole_kt_factors(config, (worst.CD, worst.DG))
    fos = kt["fos"]
    yield_strength = config.material.resolve().yield_strength
    if not fos >= config.check.min_fos:
        where = (f"max von Mises {worst.max_von_mises:.2f} MPa in {worst.worst.element} ({worst.worst.part})"
                 if kt["fos"] == kt["frame_fos"] else
                 f"pin-hole stress {kt['hole_stress_MPa']:.2f} MPa at {kt['governing_hole']} (frame x Kt)")
        reasons.append(
            f"FoS {fos:.2f} < check.min_fos {config.check.min_fos:g}: {where} at PIP "
            f"{worst.pip_deg:.1f}°, DIP {worst.dip_deg:.1f}° (yield {yield_strength:g} MPa)"
        )
    ready_reasons = []
    if config.check.require_print_ready:
        ready_reasons = failure_reasons(readiness(config, progress=progress))
        reasons += ready_reasons
    summary = (
        f"worst-case FoS {fos:.2f} (required {config.check.min_fos:g}; {kt['uses']}) at PIP {worst.pip_deg:.1f}°, "
        f"DIP {worst.dip_deg:.1f}° over {len(result_sweep.poses)} poses; "
        + ("print readiness not required" if not config.check.require_print_ready
           else "all parts print-ready" if not ready_reasons else f"{len(ready_reasons)} print-readiness failure(s)")
    )
    passed = not reasons
    lines = [("PASS: " if passed else "FAIL: ") + summary] + [f"FAIL: {r}" for r in reasons]
    return {"passed": passed, "fos": fos, "frame_fos": worst.fos, "hole_fos": kt["hole_fos"], "fos_uses": kt["uses"],
            "min_fos": config.check.min_fos, "reasons": reasons, "lines": lines,
            "worst_pose": {"CD": worst.CD, "DG": worst.DG}}
