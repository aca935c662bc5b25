"""The one pass/fail decision: `linkfinger check` exits on it, `fea` and `report` show it.

A design passes when the safety factor the gate uses is at least ``check.min_fos`` and, when
``check.require_print_ready`` is set, every part is print-ready and no two parts collide. The safety
factor is the lowest over every failure mode (``pipeline.modes``), each at its worst reachable pose
(the sweep over the (CD, DG) stroke box):
- member stress: the frame's stress on the as-printed sections, each re-entrant corner's station
  multiplied by its Kt (``continuum.corner_kt``), against the printed allowable;
- with ``fea.hole_kt``, each pin and loop hole's peak (its Kt from the 2D continuum model times the
  net-section stress of its largest force);
- each pin in shear and bending, each pin and loop hole as a pin-connected plate (tension, tear-out,
  bearing; ASME BTH-1), each string against its breaking strength at the knot.
A sharp corner (no Kt) fails.

:func:`decide` turns what the analyses found into a :class:`Verdict`; :func:`evaluate` runs the
analyses it is not given. Nothing else compares a FoS with its limit.

:meth:`Verdict.box` is the verdict as everything shows it: the lines `check`, `fea` and `report`
print (:attr:`Verdict.lines`), the box that opens report.md and report.html, and ``"box"`` in the
JSON all render that one dict. A design that fails on strength, or passes with less than ``MARGIN``
times the required FoS, is marginal enough to ask what to change: ``pipeline.advice`` answers it and
the answer rides on the verdict (:meth:`Verdict.with_advice`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace

from linkfinger.cad.slicer import find_prusa_slicer
from linkfinger.pipeline import cache
from linkfinger.pipeline.cases.catalog import TITLES, active_cases
from linkfinger.pipeline.cases.gates import case_modes, in_plane_modes, merged_modes, nonlinear_modes
from linkfinger.pipeline.continuum.corner_kt import corner_factors, corner_kts, merged_corners
from linkfinger.pipeline.continuum.hole_kt import hole_kt_factors
from linkfinger.pipeline.errors import AnalysisError
from linkfinger.pipeline.finger.sweep import SWEEP_STEPS, model_sections, run_fea, sweep
from linkfinger.pipeline.modes.rows import most_critical_first
from linkfinger.pipeline.modes.strings import actuator
from linkfinger.pipeline.parts.readiness import failure_reasons, readiness
from linkfinger.pipeline.progress import progress_bar

# Below MARGIN x check.min_fos a passing design is marginal: the verdict says what would give it
# the margin back. 1.1 leaves a tenth of the limit for what the gate does not model (print-to-print
# scatter of the strength, the parts' tolerances).
MARGIN = 1.1


@dataclass(frozen=True)
class Verdict:
    fos: float  # the safety factor the gate uses (inf: the finger carries no stress)
    min_fos: float
    governs: str  # which safety factor governs and why
    where: str  # the governing stress and its location
    worst_pose: dict  # {"CD", "DG", "pip_deg", "dip_deg"} of the lowest FoS
    poses: int  # poses in the sweep
    frame_fos: float  # beam stress alone, over every pose
    hole_fos: float
    corner_fos: float  # beam stress with the corner Kt, over every pose
    corners: tuple[dict, ...]  # every corner's Kt (CornerKt.to_dict())
    modes: tuple  # every ModeRow, most critical first
    actuator: dict  # the string tensions and travel the pinch case needs
    cases: dict  # case -> {"title", "fos", "governing" (its lowest mode), "modes" (count)}
    print_ready: bool | None  # None: print readiness is not required (check.require_print_ready = false)
    strength_reasons: tuple[str, ...]  # the FoS failure, if any
    print_reasons: tuple[str, ...]  # one per print-readiness or clearance failure
    hole_kts: dict = field(default_factory=dict)  # part -> hole -> the Kt the gate applied there
    advice: dict | None = None  # what to change (pipeline.advice), when it was asked for

    @property
    def strength_passed(self) -> bool:
        return not self.strength_reasons

    @property
    def marginal(self) -> bool:
        """Failing on strength, or passing it with less than MARGIN x the required FoS: worth advice."""
        return not self.strength_passed or not self.fos >= MARGIN * self.min_fos

    def with_advice(self, advice: dict | None) -> Verdict:
        return replace(self, advice=advice)

    @property
    def passed(self) -> bool:
        return not self.reasons

    @property
    def reasons(self) -> tuple[str, ...]:
        """One line per failure; empty when the design passes."""
        return self.strength_reasons + self.print_reasons

    @property
    def governing(self):
        """The ModeRow with the lowest FoS (None: no mode carries load)."""
        return self.modes[0] if self.modes else None

    def box(self) -> dict:
        """The verdict box: what stdout, report.md, report.html and the JSON all show.

        {"status": "PASS"|"FAIL", "passed", "fos", "min_fos", "ratio" (fos / min_fos), "marginal",
        "governing": {"mode", "location", "load_case", "text", "where"} or None, "worst_pose" (with
        "text"), "poses", "print_ready", "reasons", "change": {"needed", "text", "suggestion",
        "alternatives"}, "summary"} (``change`` from the advice, when it was computed)."""
        g = self.governing
        pose = dict(self.worst_pose)
        box = {
            "status": "PASS" if self.passed else "FAIL", "passed": self.passed, "fos": self.fos,
            "min_fos": self.min_fos, "ratio": self.fos / self.min_fos, "marginal": self.marginal,
            "governing": None if g is None else {"mode": g.mode, "location": g.location, "load_case": g.load_case,
                                                 "text": self.governs, "where": self.where},
            "worst_pose": {**pose, "text": pose_text(pose)}, "poses": self.poses,
            "print_ready": self.print_ready, "reasons": list(self.reasons), "change": self._change(),
        }
        box["summary"] = _summary(box, len(self.print_reasons))
        return box

    def _change(self) -> dict:
        none = {"needed": False, "suggestion": None, "alternatives": []}
        if self.advice is not None:
            return {"needed": self.marginal, "text": self.advice["text"], "suggestion": self.advice["suggestion"],
                    "alternatives": list(self.advice["alternatives"])}
        if self.marginal:
            return {**none, "needed": True, "text": "not looked for here: `linkfinger check` (without "
                    "`--no-advice`) finds the single parameter change that gives the required FoS"}
        margin = f"FoS {_fos_text(self.fos)} is {self.fos / self.min_fos:.2f} x the required {self.min_fos:g}"
        if self.print_reasons:
            return {**none, "needed": True, "text": f"{margin}: the strength needs no change; the print-readiness "
                    "failures above do"}
        return {**none, "text": f"no change needed: {margin} (at least {MARGIN:g} x: not marginal)"}

    @property
    def summary(self) -> str:
        """The verdict in one line, e.g. 'PASS: worst-case FoS 2.66 (required 2) at ...; governing: ...'.

        The governing mode and place come after the pose, not in brackets: they have brackets of
        their own ("member stress (lateral)")."""
        return self.box()["summary"]

    @property
    def lines(self) -> list[str]:
        """What `check`, `fea` and `report` print: the summary, one 'FAIL: ...' line per reason, then
        what to change."""
        return box_lines(self.box())

    def to_dict(self) -> dict:
        box = self.box()
        return {"passed": self.passed, "fos": self.fos, "min_fos": self.min_fos, "governs": self.governs,
                "where": self.where, "worst_pose": dict(self.worst_pose), "poses": self.poses,
                "frame_fos": self.frame_fos, "hole_fos": self.hole_fos, "corner_fos": self.corner_fos,
                "corners": [dict(c) for c in self.corners],
                "governing": self.governing.to_dict() if self.governing else None,
                "modes": [m.to_dict() for m in self.modes], "actuator": dict(self.actuator),
                "cases": {k: dict(v) for k, v in self.cases.items()},
                "print_ready": self.print_ready, "hole_kts": {p: dict(h) for p, h in self.hole_kts.items()},
                "reasons": list(self.reasons), "summary": box["summary"], "lines": box_lines(box), "box": box,
                "advice": self.advice}


def pose_text(pose: dict) -> str:
    """'CD 33.00, DG 40.00 mm (PIP 134.5°, DIP 180.0°)'"""
    return (f"CD {pose['CD']:.2f}, DG {pose['DG']:.2f} mm (PIP {pose['pip_deg']:.1f}°, "
            f"DIP {pose['dip_deg']:.1f}°)")


def _fos_text(fos: float) -> str:
    return "inf (no stress)" if math.isinf(fos) else f"{fos:.2f}"


def _summary(box: dict, print_failures: int) -> str:
    ready = {None: "print readiness not required", True: "all parts print-ready"}.get(
        box["print_ready"], f"{print_failures} print-readiness failure(s)")
    governs = box["governing"]["text"] if box["governing"] else "no mode carries load"
    return (f"{box['status']}: worst-case FoS {_fos_text(box['fos'])} (required {box['min_fos']:g}) at "
            f"{box['worst_pose']['text']}, the lowest of {box['poses']} poses over the stroke box; "
            f"governing: {governs}; {ready}")


def box_lines(box: dict) -> list[str]:
    """The verdict box as terminal lines: the summary, one 'FAIL: ...' per reason, what to change
    (and the other verified changes)."""
    lines = [box["summary"]] + [f"FAIL: {reason}" for reason in box["reasons"]]
    change = box["change"]
    lines.append(f"what to change: {change['text']}")
    lines += [f"  or: {other['text']}" for other in change["alternatives"]]
    return lines


@dataclass(frozen=True)
class StrengthInputs:
    """What the strength part of the verdict needs besides the beam sweep."""

    hole_kt: dict  # hole_kt_factors at the beam sweep's worst pose
    corners: tuple  # CornerKt of every re-entrant corner, measured there
    gate: object  # SweepResult of the (pinch) sweep with the corner Kt applied
    case_modes: dict = field(default_factory=dict)  # case -> its ModeRows, for the cases other than pinch
    case_notes: dict = field(default_factory=dict)  # case -> why it has no modes (a grasp that does not hold)


def strength_inputs(config, sweep_result, progress=None) -> StrengthInputs:
    """The hole and corner Kt at the beam sweep's worst pose, the sweep again with the corner Kt, and
    the failure modes of every other load case of ``check.cases``.

    A lug root's factor is measured at one pose; if the sweep with the factors finds its worst pose
    elsewhere, the factors are measured there too and the larger of the two kept at each station."""
    pose = (sweep_result.worst.CD, sweep_result.worst.DG)
    sections = model_sections(config)
    corners = corner_kts(config, pose)
    gate = sweep(config, sections, None, progress, corner_factors(corners), forces=True)
    there = (gate.lowest.CD, gate.lowest.DG)
    if there != pose:
        corners = merged_corners(corners, corner_kts(config, there))
        gate = sweep(config, sections, None, None, corner_factors(corners), forces=True)
    hole_kt = hole_kt_factors(config, pose)
    notes = {}
    others = {case: case_modes(config, case, sections, corners, hole_kt, gate, notes)
              for case in active_cases(config) if case != "pinch"}
    if "pinch" in active_cases(config):
        others["pinch"] = nonlinear_modes(config, "pinch", sections, corners, hole_kt, gate)
    return StrengthInputs(hole_kt, corners, gate, others, notes)


def gate_modes(config, strength: StrengthInputs) -> list:
    """Every failure mode of every case of ``check.cases``, most critical first: the pinch sweep's (the
    lower of linear and large rotations) and each other case's."""
    cases = active_cases(config)
    rows = merged_modes(in_plane_modes(config, strength.gate, strength.corners, strength.hole_kt),
                        strength.case_modes.get("pinch", [])) if "pinch" in cases else []
    for case in cases:
        if case != "pinch":
            rows += strength.case_modes.get(case, [])
    if not rows:  # every case has a zero load
        raise AnalysisError("no load case to check: every case of check.cases has a zero load")
    return most_critical_first(rows)


def decide(config, sweep_result, strength: StrengthInputs, ready: dict | None) -> Verdict:
    """The verdict from the beam sweep (its worst pose analysed in full), the corner and hole Kt
    (:func:`strength_inputs`) and the print readiness (None when ``check.require_print_ready`` is false)."""
    worst, hole_kt, gate = sweep_result.worst, strength.hole_kt, strength.gate
    if (hole_kt["pose"]["CD"], hole_kt["pose"]["DG"]) != (worst.CD, worst.DG):
        raise ValueError("hole_kt was measured at another pose than the sweep's worst")  # a caller's bug
    min_fos = config.check.min_fos
    low = gate.lowest
    cases = active_cases(config)
    modes = gate_modes(config, strength)
    governing = modes[0]
    fos, pose = governing.fos, dict(governing.pose)
    governs = f"{governing.mode} at {governing.location}, {governing.load_case} case"
    where = (f"{governing.mode}: {governing.demand:.4g} {governing.unit} against {governing.capacity:.4g} "
             f"{governing.unit} at {governing.location}, {governing.load_case} case")
    if not config.fea.hole_kt:
        governs += "; fea.hole_kt = false"
    reasons = []
    if not fos >= min_fos:  # NaN fails too
        reasons.append(f"FoS {_fos_text(fos)} < check.min_fos {min_fos:g}: {where}, at {pose_text(pose)}")
    # every other mode below the limit, one line each, so a designer sees all that must change
    reasons += [f"{m.mode} at {m.location}, {m.load_case} case: FoS {_fos_text(m.fos)} < check.min_fos "
                f"{min_fos:g}: {m.demand:.4g} {m.unit} against {m.capacity:.4g} {m.unit} at {pose_text(m.pose)}"
                for m in modes[1:] if not m.fos >= min_fos]
    reasons += [f"{c.name}: {c.note}; set parts.corner_fillet_radius > 0" for c in strength.corners if c.kt is None]
    print_ready, printing = None, []
    if config.check.require_print_ready:
        if ready is None:
            raise ValueError("check.require_print_ready is set but no print readiness was given")  # a caller's bug
        printing = failure_reasons(ready)
        print_ready = not printing
    by_case = {}
    for case in cases:
        own = [m for m in modes if m.load_case == case]
        by_case[case] = {"title": TITLES[case], "fos": own[0].fos if own else math.inf,
                         "governing": own[0].to_dict() if own else None, "modes": len(own),
                         "note": strength.case_notes.get(case, "")}
    return Verdict(
        fos=fos, min_fos=min_fos, governs=governs, where=where, worst_pose=pose,
        poses=len(sweep_result.poses) + len(gate.poses), frame_fos=worst.fos, hole_fos=hole_kt["hole_fos"],
        corner_fos=low.fos, corners=tuple(c.to_dict() for c in strength.corners), modes=tuple(modes),
        actuator=actuator(config, gate), cases=by_case,
        print_ready=print_ready, strength_reasons=tuple(reasons), print_reasons=tuple(printing),
        hole_kts={part: {name: h["kt"] for name, h in entry["holes"].items()}
                  for part, entry in hole_kt["parts"].items()},
    )


def cached_pose_sweep(config, tick=None):
    """``run_fea(config)``: (the worst pose's result, the sweep), from the disk cache (pipeline.cache)
    when this configuration was swept before; it is a pure function of the configuration."""
    return cache.cached("pose-sweep", repr(config), lambda: run_fea(config, None, None, tick))


def cached_strength(config, sweep_result, tick=None) -> StrengthInputs:
    """:func:`strength_inputs` of the configuration's own sweep, from the disk cache when computed before."""
    return cache.cached("strength", repr(config), lambda: strength_inputs(config, sweep_result, tick))


def slicer_identity() -> str:
    """Which PrusaSlicer the readiness would run (path, size, modification time), or 'none'."""
    path = find_prusa_slicer()
    if path is None:
        return "none"
    stat = os.stat(path)
    return f"{path}:{stat.st_size}:{stat.st_mtime_ns}"


def cached_readiness(config, slice_parts: bool = False, progress: bool = False,
                     slicers_at_once: int | None = None, stop=None) -> dict:
    """:func:`readiness`, from the disk cache when computed before. Keyed by the parts, their printing
    and their material (its density) only, and by the slicer when it is run: a changed load reads it back.
    A stopped readiness (``stop``) raises and stores nothing."""
    key = (config.design, config.printer, config.material) + ((slicer_identity(),) if slice_parts else ())
    return cache.cached("readiness-sliced" if slice_parts else "readiness", repr(key),
                        lambda: readiness(config, slice_parts=slice_parts, progress=progress,
                                          slicers_at_once=slicers_at_once, stop=stop))


def evaluate(config, progress: bool = False, sweep_result=None, ready: dict | None = None) -> Verdict:
    """The verdict on ``config``, running what is not given: the sweep over the ``fea.sweep_grid`` grid
    (a ``sweep_result`` of another sweep would change the answer, so pass only the configured one),
    the corner and hole Kt at its worst pose, the sweep with the corner Kt, and the print readiness
    when it is required."""
    with progress_bar("verdict: pose sweeps", 2 * SWEEP_STEPS, quiet=not progress) as tick:
        if sweep_result is None:
            # pure functions of the configuration: an unchanged design is read from the disk cache
            _, sweep_result = cached_pose_sweep(config, tick)
        elif sweep_result.shape != (config.fea.sweep_grid,) * 2:
            raise ValueError(f"sweep_result has a {sweep_result.shape} grid, the verdict's sweep "
                             f"{config.fea.sweep_grid} per axis")  # a caller's bug
        strength = cached_strength(config, sweep_result, tick)
    if ready is None and config.check.require_print_ready:
        ready = cached_readiness(config, progress=progress)
    return decide(config, sweep_result, strength, ready)
