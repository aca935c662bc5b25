"""Which single parameter to change, and to what, for a design to pass: sensitivities, the search
for each parameter's passing value, and the full re-run that checks it.

1. Sensitivities: every parameter of ``DESIGN_PARAMETERS`` stepped forward by ``FD_STEP`` of its
   value (1 for an integer; backward when forward leaves its valid range; a fraction of the value,
   not of the declared range, which for a strength reaches 1e5 MPa), each mode of the governing cases
   re-evaluated on the fast gate (``advice.fast``): dFoS/dp of each mode and of the gate's FoS.
2. A linear estimate per parameter: the smallest change, up or down, that lifts every mode below the
   target to it without pushing another below it (each mode to first order). None: this parameter
   alone cannot (no mode below the target moves the right way, or the estimate leaves its range).
3. For the ``SOLVED`` parameters with the smallest relative estimate, a secant search on the fast
   gate (bracketed, then regula falsi) for the value where the gate's FoS reaches the target, kept
   inside the declared range and the design's cross-field limits (``parameters.valid_limit``).
4. The best candidates by relative change (and the best of each other config section) are re-run
   through the full gate (``verdict.evaluate``: every case, the whole stroke box, the Kt measured
   again, print readiness): a run that still falls short is stepped further (at least
   ``STEP_FURTHER`` x the change, or the secant through the full runs), at most ``RERUNS`` times.
   Only a re-run's FoS is reported as what the change gives.

The target is ``check.min_fos`` for a design that fails, ``MARGIN`` x it for one that passes with
less margin (``verdict.MARGIN``).
"""

from __future__ import annotations

import math
import time

from linkfinger.pipeline.advice.fast import FastGate, mode_key
from linkfinger.pipeline.advice.parameters import (
    DESIGN_PARAMETERS,
    MAX_FACTOR,
    REFUSED,
    parameter,
    valid_limit,
    with_value,
)
from linkfinger.pipeline.progress import progress_bar
from linkfinger.pipeline.verdict import MARGIN, evaluate

FD_STEP = 0.02  # the finite-difference step, of the parameter's value
NO_EFFECT = 1e-4  # a FoS moving by less than this fraction over a step does not move (the section cuts' round-off)
AIM = 0.005  # the fast search aims this far above the target, the full gate's Kt moving a little
SOLVED = 5  # parameters searched on the fast gate (the smallest linear estimates)
ITERATIONS = 5  # fast evaluations per searched parameter
VERIFIED = 3  # candidates re-run through the full gate
RERUNS = 3  # full runs per candidate
STEP_FURTHER = 1.05
# With every parameter within MAX_FACTOR of its value, one change lifts a FoS by about MAX_FACTOR^2 at
# most (a section's bending strength goes as its width x depth^2, a pin's shear as its diameter^2): a
# design further from its target is not searched (it takes more than one change).
HOPELESS = MAX_FACTOR ** 2


def _rows(gate, config) -> dict:
    return {mode_key(r): r for r in gate.modes(config)}


def _lowest(rows: dict) -> float:
    return min(r.fos for r in rows.values())


def _sensitivity(gate, config, p, base: dict) -> dict:
    """dFoS/dp of the gate's FoS and of every mode (forward difference on the fast gate)."""
    step = 1.0 if p.integer else FD_STEP * p.scale
    entry = {"parameter": p.key, "value": p.value, "unit": p.unit, "automatic": p.automatic,
             "range": list(p.declared), "searched": [p.low, p.high], "step": None, "dfos_dp": None, "slopes": {},
             "status": ""}
    for h in (step, -step):
        if not p.low <= p.value + h <= p.high:
            continue
        changed, why = with_value(config, p, p.value + h)
        if changed is None:
            entry["status"] = why
            continue
        try:
            rows = _rows(gate, changed)
        except REFUSED as exc:
            entry["status"] = str(exc)
            continue
        slopes = {k: (rows[k].fos - r.fos) / h for k, r in base.items()
                  if k in rows and math.isfinite(r.fos) and math.isfinite(rows[k].fos)
                  and abs(rows[k].fos - r.fos) > NO_EFFECT * r.fos}
        moved = _lowest(rows) - _lowest(base)
        entry.update(step=h, dfos_dp=moved / h if abs(moved) > NO_EFFECT * _lowest(base) else 0.0, status="",
                     slopes=slopes)
        return entry
    entry["status"] = entry["status"] or "no valid step inside the declared range"
    return entry


def _linear_change(entry: dict, base: dict, target: float, p) -> tuple[float | None, str]:
    """(the smallest change, signed, that takes every mode to ``target`` to first order, "") or
    (None, why this parameter alone cannot)."""
    best, why = None, []
    for sign in (1.0, -1.0):
        lower, upper, first = 0.0, math.inf, None
        for key, row in base.items():
            slope = sign * entry["slopes"].get(key, 0.0)
            if row.fos < target:
                if slope <= 0.0:
                    verb = "raising" if sign > 0 else "lowering"
                    why.append(f"{verb} it does not raise {row.mode} at {row.location} ({row.load_case} case)")
                    break
                lower = max(lower, (target - row.fos) / slope)
            elif slope < 0.0 and math.isfinite(row.fos) and (row.fos - target) / -slope < upper:
                upper, first = (row.fos - target) / -slope, row
        else:
            value = p.value + sign * lower
            if lower > upper:
                why.append(f"{'raising' if sign > 0 else 'lowering'} it takes {first.mode} at {first.location} "
                           f"({first.load_case} case) below FoS {target:g} first")
            elif not p.low <= value <= p.high:
                why.append(f"it would take {value:.4g}{' ' + p.unit if p.unit else ''}, beyond {p.low:g} to {p.high:g} "
                           f"(its range within a factor {MAX_FACTOR:g} of its value)")
            elif best is None or lower < abs(best):
                best = sign * lower
    if best is not None:
        return best, ""
    return None, "cannot pass by this alone: " + "; ".join(dict.fromkeys(why))


class _Search:
    """The fast gate's FoS along one parameter, each value evaluated once."""

    def __init__(self, gate, config, p, base_fos: float):
        self.gate, self.config, self.p = gate, config, p
        self.seen = {p.value: base_fos}
        self.limit = None  # (the valid limit met, why beyond it is not valid)

    def fos(self, value: float) -> float | None:
        """The fast FoS at ``value``; None when the design there is not valid or not analysable."""
        if value not in self.seen:
            changed, _ = with_value(self.config, self.p, value)
            try:
                self.seen[value] = None if changed is None else _lowest(_rows(self.gate, changed))
            except REFUSED:
                self.seen[value] = None
        return self.seen[value]

    def reachable(self, value: float) -> float:
        """``value``, or the valid design nearest it on the way from the base value (its limit
        and why are kept in ``limit``)."""
        if with_value(self.config, self.p, value)[0] is not None:
            return value
        limit, why = valid_limit(self.config, self.p, value)
        self.limit = (limit, why)
        return limit


def _solve(gate, config, p, change: float, base_fos: float, target: float) -> tuple[float | None, float | None, str]:
    """(value, fast FoS, "") where the fast gate's FoS first reaches ``target`` in the direction of
    ``change`` (the linear estimate), or (None, best FoS found, why) when it does not within range."""
    search = _Search(gate, config, p, base_fos)
    sign = 1.0 if change > 0 else -1.0
    aim = target * (1.0 + AIM)
    if p.integer:
        value = p.value + sign * max(1, math.ceil(abs(change) - 1e-9))
        for _ in range(ITERATIONS):
            if not p.low <= value <= p.high:
                break
            fos = search.fos(value)
            if fos is None:
                break
            if fos >= target:
                return value, fos
            value += sign
        return None, max(v for v in search.seen.values() if v is not None), ""
    low, high = (p.value, base_fos), None  # the nearest value known below the target, the first above

    def clipped(v):
        return search.reachable(min(max(v, p.low), p.high))

    value = clipped(p.value + change * (1.0 + AIM))
    for _ in range(ITERATIONS):
        fos = search.fos(value) if value != low[0] else None
        if fos is None:
            break
        if fos >= target:
            high = (value, fos)
            if fos <= target * (1.0 + 3 * AIM):
                break
        else:
            previous, low = low, (value, fos)
        if high is None:  # not bracketed yet: the secant through the last two, onwards
            slope = (low[1] - previous[1]) / (low[0] - previous[0])
            if slope * sign <= 0.0:
                break
            value = clipped(low[0] + (aim - low[1]) / slope)
        else:  # regula falsi inside the bracket
            value = low[0] + (aim - low[1]) * (high[0] - low[0]) / (high[1] - low[1])
            if abs(value - high[0]) < 1e-6 * p.scale:
                break
    if high is None:
        why = "" if search.limit is None else (f"; it cannot go beyond {search.limit[0]:.4g}"
                                               f"{' ' + p.unit if p.unit else ''}: {search.limit[1]}")
        return None, max(v for v in search.seen.values() if v is not None), why
    return high[0], high[1], ""


def _nice(p, value: float) -> float:
    """``value`` rounded away from the base value to two significant digits of the change (what is
    printed is what is re-run)."""
    if p.integer:
        return float(round(value))
    change = value - p.value
    if change == 0.0:
        return value
    unit = 10.0 ** (math.floor(math.log10(abs(change))) - 1)
    rounded = (math.ceil(value / unit) if change > 0 else math.floor(value / unit)) * unit
    rounded = float(f"{rounded:.12g}")
    return rounded if p.low <= rounded <= p.high else value


def _text(p, value: float, before: float, after: float) -> str:
    verb = "raise" if value > p.value else "lower"
    unit = f" {p.unit}" if p.unit else ""
    auto = " (automatic)" if p.automatic else ""
    return f"{verb} {p.key} from {p.value:g}{auto} to {value:g}{unit}: FoS {before:.2f} -> {after:.2f}"


def _verify(config, verdict, p, value: float, target: float, tick) -> dict:
    """The candidate re-run through the full gate, stepped further while it falls short."""
    runs = []
    aim = target * (1.0 + AIM)
    for _ in range(RERUNS):
        changed, why = with_value(config, p, value)
        if changed is None:
            runs.append({"value": value, "fos": None, "why": why})
            break
        try:
            full = evaluate(changed)
        except REFUSED as exc:
            runs.append({"value": value, "fos": None, "why": str(exc)})
            break
        finally:
            tick()
        new_print = verdict.print_ready is True and full.print_ready is False
        runs.append({"value": value, "fos": full.fos, "passed": full.passed, "print_ready": full.print_ready,
                     "why": "; ".join(full.print_reasons) if new_print else ""})
        if full.fos >= target and full.strength_passed and not new_print:
            text = _text(p, value, verdict.fos, full.fos)
            return {"parameter": p.key, "from": p.value, "to": value, "unit": p.unit, "fos_before": verdict.fos,
                    "fos_after": full.fos, "passed": full.passed, "print_ready": full.print_ready,
                    "verified": True, "text": f"{text} (re-run of the full gate)", "runs": runs}
        if new_print:
            break
        change = value - p.value
        ratio = (aim - verdict.fos) / (full.fos - verdict.fos) if full.fos > verdict.fos else 0.0
        further = p.value + change * min(max(STEP_FURTHER, ratio), 2.0)
        further = _nice(p, min(max(further, p.low), p.high))
        if p.integer and further == value:
            further = value + (1.0 if change > 0 else -1.0)
        if further == value or not p.low <= further <= p.high:
            break
        value = further
    return {"parameter": p.key, "from": p.value, "to": value, "unit": p.unit, "verified": False, "runs": runs}


def advise(config, verdict, progress: bool = False, keys=DESIGN_PARAMETERS) -> dict | None:
    """What to change for ``verdict`` (of ``config``) to pass, or None when it passes with margin.

    {"target_fos", "base_fos", "text", "suggestion": {"parameter", "from", "to", "unit", "fos_before",
    "fos_after" (the full re-run's), "passed", "print_ready", "text", "runs"} or None, "alternatives"
    (other verified changes), "sensitivities": [{"parameter", "value", "unit", "dfos_dp", "step",
    "estimate", "status", "modes"}], "fast_gate", "full_runs", "seconds"}."""
    if not verdict.marginal:
        return None
    start = time.perf_counter()
    target = verdict.min_fos if not verdict.strength_passed else MARGIN * verdict.min_fos
    out = {"target_fos": target, "base_fos": verdict.fos, "suggestion": None, "alternatives": [],
           "sensitivities": [], "fast_gate": None, "full_runs": 0, "seconds": {}}
    sharp = [c["name"] for c in verdict.corners if c["kt"] is None]
    if sharp:
        out["text"] = (f"set parts.corner_fillet_radius > 0: {', '.join(sharp)} are sharp (no Kt exists), so no "
                       "other change can make the gate pass")
        return out
    if verdict.fos <= 0.0:
        # a mode that carries nothing (a joint with no stop for its load): scaling a parameter scales zero
        unmodelled = "" if config.fea.joint_stops else "; fea.joint_stops = false leaves the CAD's joint stops out"
        out["text"] = (f"FoS 0 ({verdict.governs}): a capacity of zero, which no parameter's value raises; the "
                       f"design or the model must change (not searched){unmodelled}")
        return out
    if not verdict.fos * HOPELESS >= target:
        out["text"] = (f"FoS {verdict.fos:.3g} would have to rise {target / verdict.fos:.3g} x to {target:g}: "
                       f"more than one parameter changed by up to a factor {MAX_FACTOR:g} gives (about "
                       f"{HOPELESS:g} x at most); it takes several changes (not searched)")
        return out
    params = [parameter(config, key) for key in keys]
    with progress_bar("what to change", len(params) + SOLVED * 2 + VERIFIED * 2, quiet=not progress) as tick:
        gate = FastGate(config, verdict, MARGIN * target)
        base = _rows(gate, config)
        base_fos = _lowest(base)
        entries = []
        for p in params:
            entry = _sensitivity(gate, config, p, base)
            change, why = _linear_change(entry, base, target, p) if entry["step"] is not None else (None, "")
            if entry["step"] is not None:
                entry["status"] = "no effect" if not entry["slopes"] else why
            entry["estimate"] = None if change is None else {"value": p.value + change, "change": change,
                                                             "relative": abs(change) / p.scale}
            entries.append((p, entry))
            tick()
        seconds = {"sensitivities": time.perf_counter() - start}
        candidates = sorted((e for e in entries if e[1]["estimate"]), key=lambda e: e[1]["estimate"]["relative"])
        for p, entry in candidates[:SOLVED]:
            value, fos, why = _solve(gate, config, p, entry["estimate"]["change"], base_fos, target)
            entry["estimate"]["fast_fos"] = fos
            if value is None:
                entry["status"] = f"cannot pass by this alone: the fast gate reaches FoS {fos:.2f} at most{why}"
                entry["estimate"] = None
            else:
                value = _nice(p, value)
                change = float(f"{value - p.value:.12g}")
                entry["estimate"].update(value=value, change=change, relative=abs(change) / p.scale, solved=True)
                entry["status"] = "found on the fast gate (not re-run)"
            tick()
            tick()
        for _, entry in candidates[SOLVED:]:
            entry["status"] = "linear estimate (not searched)"
        seconds["search"] = time.perf_counter() - start - seconds["sensitivities"]
        ranked = sorted((e for e in entries if e[1]["estimate"] and e[1]["estimate"].get("solved")),
                        key=lambda e: e[1]["estimate"]["relative"])
        # the best that the full gate confirms, then the best of each other section (a designer who
        # cannot change the material may change the geometry)
        verified, confirmed, tried = [], set(), 0
        for p, entry in ranked:
            section = p.key.split(".")[0]
            if tried >= VERIFIED:
                break
            if section in confirmed:
                continue
            result = _verify(config, verdict, p, entry["estimate"]["value"], target, tick)
            tried += 1
            out["full_runs"] += len(result["runs"])
            entry["verified"] = result
            if result["verified"]:
                verified.append((entry["estimate"]["relative"], result))
                confirmed.add(section)
                entry["status"] = "verified"
            else:
                entry["status"] = "the full gate did not confirm it: " + "; ".join(
                    f"{r['value']:g} gives {'no result' if r['fos'] is None else format(r['fos'], '.3f')}"
                    + (f" ({r['why']})" if r.get("why") else "") for r in result["runs"])
    verified.sort(key=lambda v: v[0])
    if verified:
        out["suggestion"], out["alternatives"] = verified[0][1], [v[1] for v in verified[1:]]
        out["text"] = out["suggestion"]["text"]
    elif ranked:
        out["text"] = ("no single change that the fast gate found passing was confirmed by the full gate (tried "
                       + ", ".join(e["parameter"] for _, e in ranked[:tried]) + "; see the sensitivities)")
    else:
        helpful = sorted((e for _, e in entries if e["dfos_dp"]), key=lambda e: -abs(e["dfos_dp"] * e["value"]))
        most = "; the most sensitive: " + ", ".join(f"{e['parameter']} (dFoS/dp {e['dfos_dp']:.3g}"
                                                  f"{' per ' + e['unit'] if e['unit'] else ''})" for e in helpful[:3])
        out["text"] = (f"no single change of {', '.join(sorted({k.split('.')[0] + '.*' for k in keys}))} reaches "
                       f"FoS {target:g} within its valid range" + (most if helpful else ""))
    out["sensitivities"] = [_public(p, entry, base) for p, entry in entries]
    out["fast_gate"] = {"cases": list(gate.cases), "poses": {c: len(v) for c, v in gate.poses.items()},
                        "base_fos": base_fos, "evaluations": gate.calls}
    seconds["verification"] = time.perf_counter() - start - seconds["sensitivities"] - seconds["search"]
    out["seconds"] = {**seconds, "total": time.perf_counter() - start}
    return out


def _public(p, entry: dict, base: dict) -> dict:
    """The JSON form: the slopes of the modes below the target by name instead of by key."""
    modes = [{"mode": row.mode, "location": row.location, "load_case": row.load_case, "fos": row.fos,
              "dfos_dp": entry["slopes"].get(key, 0.0)}
             for key, row in sorted(base.items(), key=lambda kv: kv[1].fos)[:3]]
    return {"parameter": p.key, "value": p.value, "unit": p.unit, "automatic": p.automatic, "range": entry["range"],
            "searched": entry["searched"], "step": entry["step"], "dfos_dp": entry["dfos_dp"], "modes": modes,
            "estimate": entry["estimate"], "status": entry["status"], "verified": entry.get("verified")}
