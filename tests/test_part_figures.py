"""Part pictures: shading against Lambert's cosine law, the camera direction against matplotlib's
own projection, axes that hold the meshes (and the fingertip from the kinematics), real pixels."""

from __future__ import annotations

import io

import numpy as np
import pytest
import trimesh
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import proj3d
from PIL import Image

from linkfinger.cad import export, kinematics
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.output import figure_png
from linkfinger.pipeline.report import part_figures as pf

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def design():
    return load_config().design


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def test_lambert_shading_follows_the_cosine_law():
    box = trimesh.creation.box(extents=(2.0, 2.0, 2.0))
    light = np.array([0.0, 0.0, 3.0])  # not unit length on purpose
    colours = pf.lambert_colours(box.face_normals, "#4080c0", light)
    base = np.array(to_rgb("#4080c0"))
    up = box.face_normals[:, 2] > 0.5
    side = np.abs(box.face_normals[:, 2]) < 1e-9
    np.testing.assert_allclose(colours[up], np.tile(base, (up.sum(), 1)))
    np.testing.assert_allclose(colours[~up], np.tile(pf.AMBIENT * base, ((~up).sum(), 1)))
    assert side.sum() == 8
    tilted = pf.lambert_colours(np.array([[np.sin(np.pi / 3), 0.0, np.cos(np.pi / 3)]]), "#ffffff", light)
    np.testing.assert_allclose(tilted[0], pf.AMBIENT + (1 - pf.AMBIENT) * 0.5)


@pytest.mark.parametrize("vertical_axis", ["z", "y", "x"])
def test_view_direction_is_matplotlibs_line_of_sight(design, vertical_axis):
    mesh = export.part_mesh(design, "distal")
    fig = pf.part_figure(mesh, "distal", view={"elev": 31.0, "azim": -47.0, "vertical_axis": vertical_axis})
    ax = fig.axes[0]
    ranges = np.array([np.subtract(*reversed(ax.get_xlim())), np.subtract(*reversed(ax.get_ylim())),
                       np.subtract(*reversed(ax.get_zlim()))])
    centre = np.array([np.mean(ax.get_xlim()), np.mean(ax.get_ylim()), np.mean(ax.get_zlim())])
    direction = pf.view_direction(31.0, -47.0, vertical_axis)
    projection = ax.get_proj()

    def screen(point):
        return np.array(proj3d.proj_transform(*point, projection)[:2])

    # with equal mm scaling, points along the line of sight through the centre land on one pixel
    np.testing.assert_allclose(screen(centre + 0.2 * ranges.max() * direction), screen(centre), atol=1e-9)
    sideways = np.cross(direction, [0.3, 0.5, 0.8])
    assert np.linalg.norm(screen(centre + 5.0 * sideways) - screen(centre)) > 1e-3


def test_part_figure_is_a_real_picture_with_axes_around_the_mesh(design):
    mesh = export.part_mesh(design, "proximal")
    fig = pf.part_figure(mesh, "proximal", colour="#4e79a7")
    ax = fig.axes[0]
    lo, hi = mesh.bounds
    for (low, high), a, b in zip((ax.get_xlim(), ax.get_ylim(), ax.get_zlim()), lo, hi):
        assert low <= a and high >= b
        assert high - low <= (b - a) + 2.5  # tight: the bounds plus the pad only
    extents = np.array([np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())])
    box = np.asarray(ax.get_box_aspect())
    np.testing.assert_allclose(box / box[0], extents / extents[0], rtol=1e-9)  # one mm, one length
    assert [ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()] == ["x (mm)", "y (mm)", "z (mm)"]
    png = figure_png(fig)
    assert png.startswith(PNG_SIGNATURE)
    pixels = _pixels(png)
    assert pixels.shape[:2] == (round(3.6 * 120), 5 * 120)
    assert pixels.std() > 20.0
    # Lambert shading only scales the part colour: count pixels that are a multiple of it
    base = np.array(to_rgb("#4e79a7")) * 255
    scale = (pixels @ base) / (base @ base)
    on_part = (np.linalg.norm(pixels - scale[..., None] * base, axis=-1) < 6.0) & (scale > 0.3) & (scale < 1.02)
    assert on_part.mean() > 0.08


def test_assembly_figure_spans_the_fingertip_at_both_pose_ends(design):
    fig = pf.assembly_figure(design)
    ends = pf.pose_ends(design)
    assert ends["straight"] == (design.linkage.range_of("CD")[1], design.linkage.range_of("DG")[1])
    assert ends["flexed"] == (design.linkage.range_of("CD")[0], design.linkage.range_of("DG")[0])
    assert len(fig.axes) == 2
    for ax, (cd, dg) in zip(fig.axes, ends.values()):
        tip = kinematics.pose(design.linkage, cd, dg).points["K"]
        assert ax.get_xlim()[0] <= tip[0] <= ax.get_xlim()[1]
        assert ax.get_ylim()[0] <= tip[1] <= ax.get_ylim()[1]
        assert ax.get_xlim()[0] <= 0.0 and ax.get_ylim()[0] <= 0.0  # the MCP pin A at the origin
    straight, flexed = fig.axes
    assert np.ptp(straight.get_xlim()) > np.ptp(flexed.get_xlim()) + 20.0  # flexing pulls the tip in
    assert np.ptp(flexed.get_ylim()) > np.ptp(straight.get_ylim()) + 20.0  # and towards the palm


def test_part_pictures_and_section(design):
    config = load_config()
    section = pf.pictures_section(config)
    assert section.key == "pictures" and section.passed is None
    assert set(section.figures) == {"parts_phalanges.png", "parts_assembly.png"}
    for name, png in section.figures.items():
        assert png.startswith(PNG_SIGNATURE)
        assert f"(figures/{name})" in section.markdown
        pixels = _pixels(png)
        assert pixels.shape[1] == 12 * 120 and pixels.std() > 20.0
        for colour in pf.PART_COLOURS.values():  # every part shows up in its colour
            base = np.array(to_rgb(colour)) * 255
            scale = (pixels @ base) / (base @ base)
            assert ((np.linalg.norm(pixels - scale[..., None] * base, axis=-1) < 6.0) & (scale > 0.5)).mean() > 0.01


def test_too_many_faces_is_refused_with_a_clear_message():
    mesh = trimesh.creation.icosphere(subdivisions=6)  # 81,920 faces
    fig = Figure()
    ax = fig.add_subplot(projection="3d")
    with pytest.raises(ValueError, match=r"meshes: 81920 faces to draw; at most 20000"):
        pf.draw_meshes(ax, [mesh], ["#808080"])
