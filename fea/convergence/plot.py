"""Log-log convergence plots, drawn on the Agg canvas without touching pyplot's global state."""

from __future__ import annotations

import io
import math
from collections.abc import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from linkfinger.fea.convergence.results import QuantityResult, StudyResult

from ..errors import InputError


def _axis_label(text: str, unit: str) -> str:
    return f"{text} [{unit}]" if unit else f"{text} [-]"


def _draw_quantity(ax, quantity: QuantityResult, h_unit: str) -> None:
    h = np.asarray(quantity.h)
    values = np.asarray(quantity.values)
    finest = quantity.estimate
    if finest.extrapolated is not None and finest.observed_order is not None:
        error = np.abs(values - finest.extrapolated)
        keep = error > 0.0
        ax.loglog(h[keep], error[keep], "o-", label="|f - f_ext|")
        p = finest.observed_order
        anchor_h, anchor_e = h[-1], abs(values[-1] - finest.extrapolated)
        if anchor_e > 0.0:
            guide = anchor_e * (h / anchor_h) ** p
            ax.loglog(h, guide, "--", color="0.4", label=f"slope p = {p:.3g}")
            ax.text(0.95, 0.05, f"observed p = {p:.3g}", transform=ax.transAxes, ha="right")
        ax.set_ylabel(_axis_label("|f - f_ext|", quantity.unit))
        ax.set_title(f"{quantity.name}: {finest.label}, p = {p:.3g}")
    else:
        # No extrapolate exists (divergent or exact): successive differences show the trend.
        change = np.abs(np.diff(values))
        h_mid = h[1:]
        keep = change > 0.0
        if keep.any():
            ax.loglog(h_mid[keep], change[keep], "s-", label="|f_k - f_(k-1)|")
            if keep.sum() >= 2:
                slope = np.polyfit(np.log(h_mid[keep]), np.log(change[keep]), 1)[0]
                ax.text(0.05, 0.05, f"fitted slope {slope:.3g}", transform=ax.transAxes)
        else:
            ax.set_xscale("log")
            ax.set_xlim(h.min() / 1.5, h.max() * 1.5)
            ax.text(0.5, 0.5, "all levels agree to round-off", transform=ax.transAxes,
                    ha="center", va="center")
        ax.set_ylabel(_axis_label("|f_k - f_(k-1)|", quantity.unit))
        ax.set_title(f"{quantity.name}: {finest.label}")
    ax.set_xlabel(_axis_label("element size h", h_unit))
    # Tick the levels' own h: a study rarely spans a decade, so default log ticks crowd.
    ax.set_xticks(h, [f"{value:.3g}" for value in h])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="both", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize="small")


def plot_convergence(study: StudyResult, names: Sequence[str] | None = None) -> Figure:
    """One log-log panel per quantity: |f - f_ext| against h with the observed slope drawn."""
    chosen = list(study.names if names is None else names)
    if not chosen:
        raise InputError("names must select at least one quantity, got an empty list")
    quantities = [study[name] for name in chosen]
    columns = min(len(quantities), 2)
    rows = math.ceil(len(quantities) / columns)
    figure = Figure(figsize=(5.0 * columns, 3.8 * rows), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(rows, columns, squeeze=False).ravel()
    for ax, quantity in zip(axes, quantities):
        _draw_quantity(ax, quantity, study.h_unit)
    for ax in axes[len(quantities):]:
        ax.set_visible(False)
    return figure


def convergence_png(study: StudyResult, names: Sequence[str] | None = None, dpi: int = 100) -> bytes:
    """The convergence plot as PNG bytes."""
    buffer = io.BytesIO()
    plot_convergence(study, names).savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
