"""The gate, cut down to what a small change of one parameter moves, for the what-to-change search.

Measured on the default design (warm, 2 cores): the full gate (``verdict.evaluate``) takes ~7-9 s:
the beam sweep ~1.3 s, the 2D part models for the corner and hole Kt ~1.4-1.9 s (``gate_models``),
the sweep again with the corner Kt ~0.9 s, the lateral case ~2 s (its own sweep of out-of-plane
solves), the large-rotation solves ~0.4 s, print readiness ~0.8-1 s; cutting the sections of a
changed geometry ~0.7 s and finding its joint stops ~0.85 s come on top of the first two. The fast
gate keeps what a change of the design moves directly and holds the rest at the base design's:

- the lug roots' Kt (2D part models) and every hole's Kt at the full gate's values (the thickness
  steps' Kt are geometric and recomputed; a station follows its corner by name);
- only the load cases that come near the limit (a mode below ``window``);
- each case at the poses the full gate found critical (each mode's worst pose), not over the whole
  stroke box: the lowest FoS over the box moves with a parameter as the FoS at its argmin does (the
  envelope theorem), and where it moves more, the full re-run of the candidate catches it;
- no print readiness.

What is left per changed geometry is ~0.7 s of sections, ~0.85 s of joint stops and a few tenths of
solves; a material change reuses both (~0.3 s).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from linkfinger.pipeline.cases.catalog import active_cases
from linkfinger.pipeline.cases.gates import case_modes, lateral_modes, nonlinear_modes
from linkfinger.pipeline.cases.lateral import lateral_at
from linkfinger.pipeline.continuum.corner_kt import CornerKt, corner_factors, step_kt
from linkfinger.pipeline.finger.sections import LUG_ROOT, corner_stations
from linkfinger.pipeline.finger.sweep import FORCES, PoseEvaluator, SweepResult, model_sections, sweep
from linkfinger.pipeline.verdict import StrengthInputs, gate_modes


def mode_key(row) -> tuple:
    """A mode's identity across designs: the member-stress mode of a case is one mode wherever its
    station is (the lowest over every station), every other mode is its kind at its place."""
    if row.mode.startswith("member stress"):
        return row.load_case, "member stress", ""
    return row.load_case, row.mode, row.location


class FastGate:
    """The gate's failure modes of a changed design, the slow parts held at ``verdict``'s (module
    docstring). ``calls`` counts the evaluations."""

    def __init__(self, config, verdict, window: float):
        self.config = config
        self.cases = tuple(case for case in active_cases(config)
                           if any(m.load_case == case and m.fos < window for m in verdict.modes))
        self.poses = {}
        for m in verdict.modes:
            if m.load_case in self.cases:
                pose = (m.pose["CD"], m.pose["DG"], m.pose["pip_deg"], m.pose["dip_deg"])
                self.poses.setdefault(m.load_case, {})[pose] = None
        self.lug_kts = {c["name"]: c["kt"] for c in verdict.corners if c["kind"] == LUG_ROOT}
        self.hole_kt = {"parts": {part: {"kt": max(holes.values(), default=1.0),
                                         "holes": {name: {"kt": kt} for name, kt in holes.items()}}
                                  for part, holes in verdict.hole_kts.items()}}
        self.calls = 0

    def corners(self, config) -> tuple[CornerKt, ...]:
        out = []
        for st in corner_stations(config.design):
            r = st.geometry.fillet_radius
            if st.kind == LUG_ROOT:
                step, kt = None, (self.lug_kts.get(st.name) or 1.0) if r > 0 else None
            else:
                step = (st.kind, st.geometry.wide_thickness, st.geometry.narrow_thickness)
                kt = step_kt(*step, r) if r > 0 else None
            out.append(CornerKt(st.name, st.kind, st.part, st.member, st.position, r, None, None, kt, step))
        return tuple(out)

    def _pinch(self, config, sections, factors):
        """The pinch case at its critical poses (the whole box when the gate has none: grasp alone)."""
        poses = list(self.poses.get("pinch", ()))
        if not poses:
            return sweep(config, sections, None, None, factors, forces=True, detail=False)
        found = PoseEvaluator(config, sections, factors)(np.array([p[0] for p in poses]),
                                                         np.array([p[1] for p in poses]))
        return SweepResult(found, (len(found), 1), [], min(found, key=lambda p: p.fos), None,
                           {name: max(found, key=lambda p: p.forces[name]) for name in FORCES})

    def modes(self, config) -> list:
        """Every failure mode of the governing cases of ``config``, most critical first."""
        self.calls += 1
        config = replace(config, check=replace(config.check, cases=self.cases, require_print_ready=False))
        sections = model_sections(config)
        corners = self.corners(config)
        factors = corner_factors(corners)
        gate = self._pinch(config, sections, factors) if {"pinch", "grasp"} & set(self.cases) else None
        notes, others = {}, {}
        for case in self.cases:
            if case == "pinch":
                others[case] = nonlinear_modes(config, case, sections, corners, self.hole_kt, gate)
            elif case == "lateral":
                angles = [(math.pi - math.radians(p[2]), math.pi - math.radians(p[3])) for p in self.poses[case]]
                others[case] = lateral_modes(config, lateral_at(config, sections, factors, angles), corners,
                                             self.hole_kt)
            else:
                others[case] = case_modes(config, case, sections, corners, self.hole_kt, gate, notes)
        return gate_modes(config, StrengthInputs(self.hole_kt, corners, gate, others, notes))
