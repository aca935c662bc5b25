"""The report's figures as a reader sees them, measured on the drawn figure: every text inside the
figure, no legend over a drawn curve, segment or point, the deformed shape's magnification a 1-2-5
number read back from the drawn members, said in the title, and the stress label away from them."""

from __future__ import annotations

import math
import re
from unittest import mock

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import Collection
from matplotlib.legend import Legend
from matplotlib.text import Text

from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.finger.load_case import materials
from linkfinger.pipeline.finger.sweep import run_fea
from linkfinger.pipeline.report.fea_figures import deformed_figure, sweep_figure
from linkfinger.pipeline.report.kinematics_figures import coordinates_figure, trajectories_figure


@pytest.fixture(scope="module")
def config():
    return load_config()


@pytest.fixture(scope="module")
def fea(config):
    detail, result_sweep = run_fea(config, None, 7)
    return detail, result_sweep


@pytest.fixture(scope="module")
def figures(config, fea):
    detail, result_sweep = fea
    return {"fea_deformed": deformed_figure(detail, materials(config)[0].yield_strength),
            "fea_sweep": sweep_figure(result_sweep, config.check.min_fos),
            "kinematics_coordinates": coordinates_figure(config.design.linkage),
            "kinematics_trajectories": trajectories_figure(config.design.linkage)}


def _renderer(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _drawn_texts(fig) -> list[tuple[str, object]]:
    """(text, window extent) of every text the figure draws (tick labels outside the view are
    kept by matplotlib but not drawn: recorded at the draw, not found in the tree)."""
    drawn, draw = [], Text.draw

    def recording(self, renderer):
        draw(self, renderer)
        if self.get_visible() and self.get_text().strip():
            drawn.append((self.get_text(), self.get_window_extent(renderer)))

    with mock.patch.object(Text, "draw", recording):
        _renderer(fig)
    return drawn


def _legends(fig):
    return [a for a in fig.findobj(Legend) if a.get_visible()]


def _drawn_points(ax, legends) -> np.ndarray:
    """Display coordinates of what an axes draws: lines (each segment sampled at 20 points), markers,
    scatter points and line-collection segments; legend artists excluded."""
    own = {id(a) for legend in legends for a in legend.findobj()}
    chunks = []
    for line in ax.get_lines():
        if id(line) in own or not line.get_visible():
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
        if len(xy) > 1 and line.get_linestyle() not in ("None", "none", ""):
            t = np.linspace(0.0, 1.0, 20)[:, None, None]
            xy = (xy[:-1][None] * (1 - t) + xy[1:][None] * t).reshape(-1, 2)
        chunks.append(xy)
    for collection in ax.findobj(Collection):
        if id(collection) in own or not collection.get_visible():
            continue
        offsets = collection.get_offsets()
        if len(offsets) and collection.get_offset_transform() is not None and not collection.get_paths()[1:] \
                and type(collection).__name__ == "PathCollection":
            chunks.append(collection.get_offset_transform().transform(np.asarray(offsets, float)))
        elif type(collection).__name__ == "LineCollection":
            for path in collection.get_paths():
                xy = collection.get_transform().transform(path.vertices)
                t = np.linspace(0.0, 1.0, 20)[:, None, None]
                chunks.append((xy[:-1][None] * (1 - t) + xy[1:][None] * t).reshape(-1, 2))
        elif type(collection).__name__.endswith("ContourSet"):  # contour lines: dense vertices already
            chunks += [collection.get_transform().transform(path.vertices) for path in collection.get_paths()
                       if len(path.vertices)]
    points = np.vstack(chunks) if chunks else np.empty((0, 2))
    box = ax.get_window_extent()
    inside = ((points[:, 0] >= box.x0) & (points[:, 0] <= box.x1) & (points[:, 1] >= box.y0)
              & (points[:, 1] <= box.y1))
    return points[inside]  # the rest is clipped away, not drawn


@pytest.mark.parametrize("name", ["fea_deformed", "fea_sweep", "kinematics_coordinates",
                                  "kinematics_trajectories"])
def test_every_text_lies_inside_the_figure(figures, name):
    fig = figures[name]
    texts = _drawn_texts(fig)
    assert len(texts) > 10, name  # titles, axis labels, tick labels, legend entries
    page = fig.bbox
    for text, box in texts:
        assert (box.x0 >= page.x0 - 0.5 and box.x1 <= page.x1 + 0.5 and box.y0 >= page.y0 - 0.5
                and box.y1 <= page.y1 + 0.5), (name, text, box.bounds, page.bounds)


@pytest.mark.parametrize("name", ["fea_deformed", "fea_sweep", "kinematics_coordinates",
                                  "kinematics_trajectories"])
def test_no_legend_covers_anything_drawn(figures, name):
    fig = figures[name]
    renderer = _renderer(fig)
    legends = _legends(fig)
    assert legends, name
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            points = _drawn_points(ax, legends)
            covered = points[(points[:, 0] >= box.x0) & (points[:, 0] <= box.x1) & (points[:, 1] >= box.y0)
                             & (points[:, 1] <= box.y1)]
            assert len(covered) == 0, (name, ax.get_title(), covered[:3])


def test_the_detector_sees_a_legend_over_a_curve():
    """The check above, on a legend put on purpose over a line: it must find it."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3))
    ax = fig.subplots()
    ax.plot([0, 1], [0.5, 0.5], label="a long label for a wide legend box")
    ax.legend(loc="center")
    _renderer(fig)
    box = ax.get_legend().get_window_extent()
    points = _drawn_points(ax, _legends(fig))
    assert ((points[:, 0] >= box.x0) & (points[:, 0] <= box.x1) & (points[:, 1] >= box.y0)
            & (points[:, 1] <= box.y1)).any()


def test_the_magnification_is_a_round_fraction_of_the_finger_and_in_the_title(figures, fea):
    """Read back from the drawn members (unloaded dashed, deformed in colour): the drawn displacement
    over the computed one is the title's factor, a 1-2-5 number, and the largest drawn displacement
    is 4-10 % of the finger (10 % rounded down to 1, 2 or 5)."""
    detail, _ = fea
    fig = figures["fea_deformed"]
    ax = fig.axes[0]
    unloaded, beams = ax.collections[0], ax.collections[1]
    frame = detail.model.frame
    for path, member in zip(unloaded.get_paths(), frame.members.values()):  # drawn where the nodes are
        start, end = frame.nodes[member.start], frame.nodes[member.end]
        assert np.allclose(path.vertices, [[start.x, start.y], [end.x, end.y]])
    drawn = []
    beam_paths = beams.get_paths()
    beam_names = [n for n in frame.members if n in {s.element for s in detail.members}]
    assert len(beam_paths) == len(beam_names)
    for path, name in zip(beam_paths, beam_names):
        member = frame.members[name]
        for end, node in ((0, member.start), (1, member.end)):
            p = frame.nodes[node]
            u = np.array(detail.displacements[node][:2])
            if np.linalg.norm(u) > 1e-3 * detail.max_displacement:
                drawn.append(np.linalg.norm(path.vertices[end] - [p.x, p.y]) / np.linalg.norm(u))
    scale = float(np.median(drawn))
    assert np.allclose(drawn, scale, rtol=1e-9)
    mantissa = scale / 10 ** math.floor(math.log10(scale))
    assert min(abs(mantissa - m) for m in (1, 2, 5)) < 1e-9, scale
    title = re.search(r"displacements × ([0-9.e+]+)", ax.get_title())
    assert title and float(title.group(1)) == pytest.approx(scale)
    size = np.ptp(np.array(list(detail.model.pose.points.values())), axis=0).max()
    assert 0.04 <= scale * detail.max_displacement / size <= 0.10


def test_the_stress_label_is_off_the_members(figures, fea):
    """The largest stress and its FoS are said in a legend entry outside the axes (never on a member);
    a ring marks the place on the worst member, at the station of the maximum."""
    detail, _ = fea
    fig = figures["fea_deformed"]
    renderer = _renderer(fig)
    ax = fig.axes[0]
    legend = ax.get_legend()
    label = next(t for t in legend.get_texts() if t.get_text().startswith("max "))
    assert f"{detail.worst.max_von_mises:.1f} MPa" in label.get_text() and f"{detail.fos:.2f}" in label.get_text()
    assert not label.get_window_extent(renderer).overlaps(ax.get_window_extent(renderer))
    for path in ax.collections[1].get_paths():  # the coloured members
        member_box = path.get_extents(ax.collections[1].get_transform())
        assert not label.get_window_extent(renderer).overlaps(member_box)
    assert not [t for t in ax.texts if t.get_text().strip()]  # no free text in the plot area


def test_the_sweep_map_says_it_is_the_frame_fos_and_marks_its_lowest_pose(fea, figures):
    """The map is the beam-stress FoS of the paper's case (the verdict's FoS adds the Kt and the other
    cases, so it is lower): the title and colour bar say so, and the marked worst is the sweep's lowest
    pose (grid and refinement)."""
    _, result_sweep = fea
    fig = figures["fea_sweep"]
    ax = fig.axes[0]
    assert ax.get_title().startswith("Frame safety factor of the paper's load case")
    assert fig.axes[1].get_ylabel().startswith("frame safety factor")
    lowest = min(p.fos for p in [*result_sweep.grid, *result_sweep.refined])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert f"worst frame FoS {lowest:.2f} at CD {result_sweep.worst.CD:.2f}" in " ".join(labels)
