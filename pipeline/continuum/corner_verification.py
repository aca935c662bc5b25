"""Mesh studies of the corner stress concentrations: does each peak the gate uses converge?

- lug roots: the fillet peak in the part's plane-model study (global h halving, the fillet mesh
  with it: r/4, r/8, r/16 at h = 2, 1, 0.5 mm);
- thickness steps: ``shoulder_kt_study`` of the stepped or slotted bar (fillet mesh r/6, r/12, r/24).

Each is judged by ``fea.convergence.judge_peak`` / ``peak_convergence``: converged (GCI < 5 %),
singular (a sharp corner: the peak grows at every refinement, no Kt exists) or unresolved.
"""

from __future__ import annotations

from functools import partial

from linkfinger.cad.solids_joint_cuts import FORK_SLOT_BOTTOM
from linkfinger.fea.continuum.stepped_bar import shoulder_kt_study
from linkfinger.fea.convergence import judge_peak
from linkfinger.pipeline import cache
from linkfinger.pipeline.continuum.corner_kt import bar, corner_kts
from linkfinger.pipeline.finger.sections import LUG_ROOT, corner_stations


@cache.persistent("step-study")
def step_study(kind: str, wide: float, narrow: float, r: float):
    """The stepped or slotted bar's mesh study; on disk (it depends on the step's geometry alone, not
    on the pose or the loads), so the report's worker reads what the main process computed."""
    return shoulder_kt_study(bar(kind, wide, narrow, r), "tension")


def step_study_steps(design) -> list:
    """Every thickness step's study of ``design``, each as a call that computes it (into the caches)."""
    return [partial(step_study, *corner.step, corner.geometry.fillet_radius)
            for corner in corner_stations(design) if corner.step is not None]


def corner_rows(config, pose, studies, key) -> list[dict]:
    """One row per corner: the model, its peak or Kt on the finest level, whether it converged, and
    the factors the gate applies at its stations."""
    rows, seen = [], set()
    gates = corner_kts(config, tuple(pose))
    for gate in gates:
        if gate.name in seen:
            continue
        seen.add(gate.name)
        factors = ", ".join(f"{g.member} {g.position:.2f} mm: {g.kt:.3g}" for g in gates
                            if g.name == gate.name and g.kt is not None) or "—"
        if gate.kind == LUG_ROOT:
            name = key(gate.part, gate.name.split()[1])
            if name not in studies[gate.part].names:  # no inside corner: the plane model has none to study
                continue
            q = studies[gate.part][name]
            verdict = judge_peak(q)
            model, value = "2D part model (x-y), peak MPa", q.values[-1]
        else:
            study = step_study(*gate.step, gate.fillet_radius)
            verdict = study.verdict
            model = ("slotted bar (x-z), Kt" if gate.kind == FORK_SLOT_BOTTOM else "stepped bar (x-z), Kt")
            value = study.levels[-1].kt
        status = verdict.status.value
        if gate.fillet_radius <= 0.0 and not verdict.converged:
            # a sharp re-entrant corner is singular in elasticity (Williams); the study shows it, or that
            # its peak has not settled, and either way it is never a number the gate uses
            status = "singular"
        rows.append({"corner": gate.name, "kind": gate.kind, "part": gate.part, "model": model,
                     "fillet_radius_mm": gate.fillet_radius, "value": value, "status": status,
                     "gci_pct": None if verdict.gci is None else 100.0 * verdict.gci, "reason": verdict.reason,
                     "gate_factors": factors})
    return rows
