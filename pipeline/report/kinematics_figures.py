"""Figures 8 and 9 of the paper, redrawn from our kinematics (matplotlib, no display needed)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from linkfinger.cad import kinematics

_CHAIN = ("E", "A", "C", "A", "B", "D", "B", "F", "B", "H", "G", "H", "I", "H", "J", "K", "J", "L")


def coordinates_figure(linkage, n: int = 61, n_curves: int = 5) -> Figure:
    """Figure 8: x and y of D (vs CD), G and K (vs DG, one curve per CD value)."""
    cd = np.linspace(*linkage.range_of("CD"), n)
    dg = np.linspace(*linkage.range_of("DG"), n)
    cd_levels = np.linspace(*linkage.range_of("CD"), n_curves)
    fig = Figure(figsize=(12, 7.5), layout="constrained")
    axes = fig.subplots(2, 3).T.ravel()
    d = np.array([kinematics.pose(linkage, c, dg[-1]).points["D"] for c in cd])
    labels = iter("abcdef")
    for axis_index, ax in enumerate(axes[:2]):
        ax.plot(cd, d[:, axis_index], color="C0", lw=2)
        ax.set_xlabel("CD (mm)")
        ax.set_ylabel(f"{'xy'[axis_index]} of D (mm)")
        ax.set_title(f"({next(labels)}) {'XY'[axis_index]} coordinate of point D")
    for point, pair in (("G", axes[2:4]), ("K", axes[4:6])):
        for axis_index, ax in enumerate(pair):
            for j, c in enumerate(cd_levels):
                values = np.array([kinematics.pose(linkage, c, g).points[point] for g in dg])
                ax.plot(dg, values[:, axis_index], color=f"C{j}", label=f"CD = {c:.1f} mm")
            ax.set_xlabel("DG (mm)")
            ax.set_ylabel(f"{'xy'[axis_index]} of {point} (mm)")
            ax.set_title(f"({next(labels)}) {'XY'[axis_index]} coordinate of point {point}")
    # one legend for panels (c)-(f), which share the colours, outside them all: inside any panel it
    # covers a curve
    handles, names = axes[2].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncol=n_curves, fontsize=9,
               title="curves in (c)-(f): one per proximal string length", title_fontsize=9)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("Coordinates of D, G and K against the string lengths (cf. Figure 8)")
    return fig


def trajectories_figure(linkage, n: int = 41, grid: int = 29) -> Figure:
    """Figure 9: trajectories of D, G, K and the configuration space of K, origin at the MCP."""
    fig = Figure(figsize=(8.5, 7), layout="constrained")
    ax = fig.subplots()
    space = kinematics.configuration_space(linkage, grid, grid)["K"].reshape(-1, 2)
    ax.scatter(space[:, 0], space[:, 1], s=4, color="0.75", label="configuration space of K (CD x DG)")
    for index, (name, path) in enumerate(kinematics.trajectories(linkage, n).items()):
        ax.plot(path[:, 0], path[:, 1], lw=2.2, color=f"C{index + 1}", label=f"trajectory of {name}")
    for s, (cd, dg) in zip((0.0, 0.5, 1.0), kinematics.coupled_path(linkage, 3)):
        pts = kinematics.pose(linkage, cd, dg).points
        chain = np.array([pts[p] for p in _CHAIN])
        ax.plot(chain[:, 0], chain[:, 1], "-o", ms=3, lw=1, color=str(0.1 + 0.5 * s),
                label=f"linkage at CD = {cd:.1f}, DG = {dg:.1f} mm")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm), along the proximal phalanx")
    ax.set_ylabel("y (mm), towards the palm")
    ax.set_title("Trajectories and configuration space (cf. Figure 9), origin at the MCP joint A")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return fig
