"""Rendered pictures of the phalanges and of the assembled finger, without a display.

Each mesh is drawn as a matplotlib Poly3DCollection whose faces are Lambert-shaded by their
normals (a fixed light a little above and to the left of the camera), on axes whose limits are
the mesh bounds and whose box aspect equals those extents, so millimetres are equal on all axes.
Only ``matplotlib.figure.Figure`` is used (no pyplot), so nothing touches global state.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from linkfinger.cad import export
from linkfinger.cad.solids_profiles import PART_NAMES
from linkfinger.pipeline.output import figure_png
from linkfinger.pipeline.report.model import Section

PART_COLOURS = {"proximal": "#4e79a7", "intermediate": "#f28e2b", "distal": "#59a14f"}
AMBIENT = 0.35  # share of the colour a face keeps when it faces away from the light
# Looking down the pin axis z, tilted so the width of the parts shows; x runs to the right.
VIEW = {"elev": 62.0, "azim": -72.0, "vertical_axis": "z"}
# Fixed margins: constrained layout measures every 3D tick label and took ~40 % of the render time.
_MARGINS = {"left": 0.0, "right": 0.97, "bottom": 0.03, "top": 0.86, "wspace": 0.08}
MAX_FACES = 20000  # matplotlib sorts and paints every polygon; beyond this a picture gets slow


def view_direction(elev_deg: float, azim_deg: float, vertical_axis: str = "z") -> np.ndarray:
    """Unit vector from the scene towards the camera for a matplotlib 3D view."""
    elev, azim = np.radians(elev_deg), np.radians(azim_deg)
    towards = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])
    # as Axes3D.get_proj: the vertical axis takes the part z plays when vertical_axis = "z"
    return np.roll(towards, "xyz".index(vertical_axis) - 2)


def lambert_colours(normals: np.ndarray, colour, light: np.ndarray) -> np.ndarray:
    """(n, 3) RGB per face: ambient + diffuse * max(0, n . l)."""
    light = np.asarray(light, dtype=float) / np.linalg.norm(light)
    diffuse = np.clip(np.asarray(normals, dtype=float) @ light, 0.0, 1.0)
    intensity = AMBIENT + (1.0 - AMBIENT) * diffuse
    return np.clip(intensity[:, None] * np.asarray(to_rgb(colour))[None, :], 0.0, 1.0)


def _light(view: dict) -> np.ndarray:
    """A light from the camera, raised and moved left a little, so facing faces are bright."""
    eye = view_direction(view["elev"] + 25.0, view["azim"] - 30.0, view.get("vertical_axis", "z"))
    return eye / np.linalg.norm(eye)


def draw_meshes(ax, meshes: list, colours: list, view: dict = VIEW) -> None:
    """Paint the trimesh ``meshes`` on 3D axes ``ax``, shaded, with equal-scale mm axes."""
    faces = sum(len(m.faces) for m in meshes)
    if faces > MAX_FACES:
        raise ValueError(f"meshes: {faces} faces to draw; at most {MAX_FACES} (lower parts.segments)")
    light = _light(view)
    for mesh, colour in zip(meshes, colours):
        shaded = lambert_colours(mesh.face_normals, colour, light)
        polygons = Poly3DCollection(mesh.vertices[mesh.faces], facecolors=shaded, edgecolors=shaded,
                                    linewidths=0.15)
        ax.add_collection3d(polygons)
    lo = np.min([m.bounds[0] for m in meshes], axis=0)
    hi = np.max([m.bounds[1] for m in meshes], axis=0)
    ax.view_init(**view)  # first: set_box_aspect reads the vertical axis of the current view
    set_equal_limits(ax, lo, hi)


def set_equal_limits(ax, lo, hi, pad: float = 1.0) -> None:
    """Axis limits = the bounds plus ``pad`` mm; the box aspect makes one mm equal on all axes."""
    lo, hi = np.asarray(lo, dtype=float) - pad, np.asarray(hi, dtype=float) + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo)
    ax.set_xlabel("x (mm)", labelpad=2)
    ax.set_ylabel("y (mm)", labelpad=2)
    ax.set_zlabel("z (mm)", labelpad=2)
    for axis, ticks in ((ax.xaxis, 6), (ax.yaxis, 5), (ax.zaxis, 3)):  # z is thin: few ticks stay legible
        axis.set_major_locator(MaxNLocator(ticks))
    ax.tick_params(labelsize=7, pad=0)


def part_figure(mesh, title: str, colour: str = "#4e79a7", view: dict = VIEW) -> Figure:
    """One shaded 3D view of one mesh; ``view`` holds Axes3D.view_init arguments."""
    fig = Figure(figsize=(5, 3.6))
    fig.subplots_adjust(left=0.0, right=0.95, bottom=0.02, top=0.92)
    ax = fig.add_subplot(projection="3d")
    draw_meshes(ax, [mesh], [colour], view)
    ax.set_title(title, fontsize=10)
    return fig


def phalanges_figure(design) -> Figure:
    """The three phalanges side by side, each in its own frame (pin axis along z)."""
    fig = Figure(figsize=(12, 3.9))
    fig.subplots_adjust(**_MARGINS)
    for index, part in enumerate(PART_NAMES, start=1):
        ax = fig.add_subplot(1, len(PART_NAMES), index, projection="3d")
        mesh = export.part_mesh(design, part)
        draw_meshes(ax, [mesh], [PART_COLOURS[part]])
        extent = mesh.extents
        ax.set_title(f"{part} phalanx, {extent[0]:.1f} x {extent[1]:.1f} x {extent[2]:.1f} mm", fontsize=10)
    fig.suptitle("Phalanges in their part frames (x along the bone, y palmar, z along the pin)", fontsize=11)
    return fig


def pose_ends(design) -> dict[str, tuple[float, float]]:
    """(CD, DG) of the straight (longest strings) and fully flexed (shortest strings) poses."""
    (cd_lo, cd_hi), (dg_lo, dg_hi) = design.linkage.range_of("CD"), design.linkage.range_of("DG")
    return {"straight": (cd_hi, dg_hi), "flexed": (cd_lo, dg_lo)}


def assembly_figure(design) -> Figure:
    """The assembled finger straight and fully flexed, on the same mm scale."""
    poses = pose_ends(design)
    placed = {name: {part: export.to_trimesh(solid) for part, solid in export.assembly(design, cd, dg).items()}
              for name, (cd, dg) in poses.items()}
    fig = Figure(figsize=(12, 4.6))
    fig.subplots_adjust(**_MARGINS)
    for index, (name, meshes) in enumerate(placed.items(), start=1):
        ax = fig.add_subplot(1, len(placed), index, projection="3d")
        draw_meshes(ax, list(meshes.values()), [PART_COLOURS[p] for p in meshes])
        cd, dg = poses[name]
        ax.set_title(f"{name}: CD = {cd:.2f} mm, DG = {dg:.2f} mm", fontsize=10)
    fig.suptitle("Assembled finger (MCP joint A at the origin; proximal blue, intermediate orange, "
                 "distal green)", fontsize=11)
    return fig


def part_pictures(design) -> dict[str, bytes]:
    """PNG bytes by file name: the three phalanges and the assembly at both pose ends."""
    return {
        "parts_phalanges.png": figure_png(phalanges_figure(design)),
        "parts_assembly.png": figure_png(assembly_figure(design)),
    }


def pictures_section(config) -> Section:
    """A report section holding the part pictures (no pass/fail claim)."""
    figures = part_pictures(config.design)
    md = "\n".join([
        "Rendered from the exported meshes (the same solids as the STL files).",
        "",
        "![The three phalanges](figures/parts_phalanges.png)",
        "",
        "![The assembled finger, straight and fully flexed](figures/parts_assembly.png)",
    ])
    poses = {name: {"CD": cd, "DG": dg} for name, (cd, dg) in pose_ends(config.design).items()}
    return Section("pictures", "Part pictures", md, {"poses": poses}, figures)
