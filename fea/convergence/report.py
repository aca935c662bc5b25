"""Plain-text tables of a convergence study."""

from __future__ import annotations

from collections.abc import Sequence

from linkfinger.fea.convergence.results import StudyResult


def _number(value: float | None, digits: int = 6) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def _percent(value: float | None) -> str:
    return "-" if value is None else f"{100.0 * value:.4g}"


def _with_unit(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


def render_table(headers: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Columns padded to their widest cell; the first column left-aligned, the rest right-aligned."""
    widths = [max(len(str(cell)) for cell in column) for column in zip(headers, *rows)]

    def line(cells):
        first, *rest = (str(c) for c in cells)
        return "  ".join([first.ljust(widths[0])] + [c.rjust(w) for c, w in zip(rest, widths[1:])])

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(headers), rule, *(line(row) for row in rows)])


def format_levels(study: StudyResult) -> str:
    headers = ["level", "N (DOF)", _with_unit("h", study.h_unit)]
    headers += [_with_unit(q.name, q.unit) for q in study.quantities]
    rows = [
        [str(k), str(study.n_dof[k]), _number(study.h[k])] + [_number(q.values[k], 8) for q in study.quantities]
        for k in range(len(study.h))
    ]
    return render_table(headers, rows)


def format_summary(study: StudyResult) -> str:
    headers = ["quantity", "convergence", "R per triplet (coarse->fine)", "p", "f_ext",
               "e_a %", "e_ext %", "GCI_fine %", "GCI_coarse %", "GCI_c/(r^p GCI_f)"]
    rows = []
    for q in study.quantities:
        t = q.estimate
        ratios = ", ".join(f"{_number(tr.convergence_ratio, 3)} ({tr.classification.value})" for tr in q.triplets)
        rows.append([
            _with_unit(q.name, q.unit), t.label, ratios, _number(t.observed_order, 4),
            _number(t.extrapolated, 8), _percent(t.approx_relative_error),
            _percent(t.extrapolated_relative_error), _percent(t.gci_fine), _percent(t.gci_coarse),
            _number(t.asymptotic_ratio, 5),
        ])
    return render_table(headers, rows)


def format_table(study: StudyResult) -> str:
    """Levels table, then one summary row per quantity (estimates from the three finest levels)."""
    notes = [f"  {q.name}: {q.estimate.note}" for q in study.quantities if q.estimate.note]
    ratios = ", ".join(f"{r:.4g}" for r in study.refinement_ratios)
    parts = [
        format_levels(study),
        "",
        f"Richardson / GCI (Celik et al. 2008), Fs = {study.safety_factor:g}, "
        f"refinement ratios {ratios}",
        format_summary(study),
    ]
    if notes:
        parts += ["notes:", *notes]
    return "\n".join(parts)
