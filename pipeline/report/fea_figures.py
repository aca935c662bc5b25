"""Figures of the frame FEA: deformed finger coloured by von Mises, and the pose sweep."""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure


def _scale_factor(result, target_fraction: float = 0.10) -> float:
    """A round magnification (1, 2 or 5 x 10^k) drawing the largest displacement as ~10 % of the finger
    (rounded down, so never more): enough to see the shape change, little enough to keep the shape."""
    pts = np.array(list(result.model.pose.points.values()))
    size = float(np.ptp(pts, axis=0).max())
    if result.max_displacement <= 0:
        return 1.0
    raw = target_fraction * size / result.max_displacement
    exponent = 10.0 ** np.floor(np.log10(raw))
    return float(max(step for step in (1, 2, 5) if step * exponent <= raw) * exponent)


def deformed_figure(result, yield_strength: float) -> Figure:
    """The finger before and after loading (displacements magnified), members coloured by von Mises.

    Every label is in the legend below the axes, so none can cover a member."""
    frame = result.model.frame
    disp = result.displacements
    scale = _scale_factor(result)
    segments, deformed, values = [], [], []
    stress = {m.element: m.max_von_mises for m in result.members}
    for name, member in frame.members.items():
        a, b = frame.nodes[member.start], frame.nodes[member.end]
        p0, p1 = np.array([a.x, a.y]), np.array([b.x, b.y])
        segments.append([p0, p1])
        d0, d1 = np.array(disp[member.start][:2]), np.array(disp[member.end][:2])
        deformed.append([p0 + scale * d0, p1 + scale * d1])
        values.append(stress.get(name, np.nan))
    values = np.array(values)
    fig = Figure(figsize=(9, 7), layout="constrained")
    ax = fig.subplots()
    ax.add_collection(LineCollection(segments, colors="0.8", linewidths=1.5, linestyles="--",
                                     label="unloaded"))
    beams = ~np.isnan(values)
    norm = Normalize(0.0, max(float(np.nanmax(values)) if beams.any() else 1.0, 1e-9))
    cmap = colormaps["viridis"]
    lines = LineCollection([deformed[i] for i in np.flatnonzero(beams)], cmap=cmap, norm=norm, linewidths=5)
    lines.set_array(values[beams])
    ax.add_collection(lines)
    ax.add_collection(LineCollection([deformed[i] for i in np.flatnonzero(~beams)], colors="tab:red",
                                     linewidths=1.2, label="strings and rubber loops"))
    cbar = fig.colorbar(lines, ax=ax, shrink=0.8)
    cbar.set_label("max von Mises stress in member (MPa)")
    worst = result.worst
    ends = np.array(deformed[list(frame.members).index(worst.element)])
    length = float(np.linalg.norm(ends[1] - ends[0]))
    at = ends[0] + (ends[1] - ends[0]) * (min(worst.station / length, 1.0) if length > 0 else 0.0)
    # a ring, not a label: it marks the place without hiding the member under it
    ax.plot(*at, "o", ms=16, mfc="none", mec="black", mew=2,
            label=f"max {worst.max_von_mises:.1f} MPa in {worst.element}: FoS {result.fos:.2f} "
                  f"against the allowable {yield_strength:g} MPa")
    k = np.array(result.model.pose.points["K"])
    f = result.model.tip_force
    if np.linalg.norm(f) > 0:
        arrow = 15.0 * f / np.linalg.norm(f)
        ax.annotate("", xy=k, xytext=k - arrow, arrowprops=dict(arrowstyle="->", color="tab:orange", lw=2))
        ax.update_datalim([k - arrow, k])  # annotations do not count for autoscaling: keep the arrow inside
        ax.plot([], [], color="tab:orange", lw=2, label=f"tip force {np.linalg.norm(f):g} N at K")
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm), towards the palm")
    ax.set_title(f"Deformed finger at PIP {result.pip_deg:.1f}°, DIP {result.dip_deg:.1f}°: "
                 f"displacements × {scale:g} (max {result.max_displacement:.3f} mm)")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, frameon=False)
    ax.grid(alpha=0.3)
    return fig


def sweep_figure(sweep, min_fos: float) -> Figure:
    """The safety factor as a map over the joint angles (the whole stroke box), the worst pose marked.

    PIP depends on CD alone and DIP on DG alone, so the (CD, DG) grid is a rectilinear grid in
    (PIP, DIP)."""
    n, m = sweep.shape
    pip = np.array([p.pip_deg for p in sweep.grid]).reshape(n, m)
    dip = np.array([p.dip_deg for p in sweep.grid]).reshape(n, m)
    fos = np.array([p.fos for p in sweep.grid]).reshape(n, m)
    finite = np.where(np.isfinite(fos), fos, np.nan)
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax = fig.subplots()
    mesh = ax.pcolormesh(pip, dip, finite, shading="gouraud", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="frame safety factor (allowable / max beam von Mises)")
    if np.nanmin(finite) < min_fos < np.nanmax(finite):
        ax.contour(pip, dip, finite, levels=[min_fos], colors="tab:red", linewidths=2)
        ax.plot([], [], color="tab:red", lw=2, label=f"FoS = {min_fos:g} (required)")
    worst = sweep.worst
    # the worst pose is often a corner of the box: unclipped, the marker shows whole there
    ax.plot([worst.pip_deg], [worst.dip_deg], "X", ms=14, color="tab:red", mec="white", clip_on=False, zorder=5,
            label=f"worst frame FoS {worst.fos:.2f} at CD {worst.CD:.2f}, DG {worst.DG:.2f} mm")
    ax.plot(pip.diagonal(), dip.diagonal(), ":", color="white", lw=1.5, label="strings pulled together (CD = DG)")
    ax.set_xlabel("PIP joint angle (deg; 180 = straight)")
    ax.set_ylabel("DIP joint angle (deg; 180 = straight)")
    ax.invert_xaxis()
    ax.invert_yaxis()
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)
    # the map is the paper's case in beam stress; the gate's FoS (the verdict) is lower where a Kt or
    # another load case governs: the title says which, so the two numbers do not seem to disagree
    ax.set_title(f"Frame safety factor of the paper's load case over every reachable pose\n"
                 f"({n} × {m} grid, refined at the minimum; the gate adds the Kt and the other cases)")
    return fig
