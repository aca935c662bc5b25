"""Print-readiness checks against deliberately broken meshes and hand-computed geometry."""
import json
import math
import sys
import time

import manifold3d as m3
import numpy as np
import pytest
import trimesh

from linkfinger.cad.orientation import (
    OrientationError,
    OrientationWeights,
    candidate_rotations,
    choose_orientation,
    posed,
)
from linkfinger.cad.printability import (
    MeshInputError,
    PrintSettings,
    PrintSettingsError,
    check_build_volume,
    check_closed,
    check_degenerate_faces,
    check_first_layer,
    check_manifold_edges,
    check_material,
    check_min_hole,
    check_overhang,
    check_positive_volume,
    check_printability,
    check_printability_in_best_orientation,
    check_single_shell,
    check_wall_thickness,
    check_winding,
    measure_wall_thickness,
)

SETTINGS = PrintSettings()
# the orientation chooser over every candidate pose (the default "flat" keeps only the two z poses)
AUTO = PrintSettings(orientation="auto")


def to_trimesh(solid: m3.Manifold) -> trimesh.Trimesh:
    mesh = solid.to_mesh64()
    return trimesh.Trimesh(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts), process=False)


def box(x, y, z, at=(0.0, 0.0, 0.0)) -> m3.Manifold:
    return m3.Manifold.cube((x, y, z)).translate(at)


def mesh_box(x, y, z) -> trimesh.Trimesh:
    return to_trimesh(box(x, y, z))


def circumscribed_cylinder(diameter, height, segments=32) -> m3.Manifold:
    """Polygonal cylinder whose inscribed circle has the nominal diameter (see pitfalls)."""
    radius = 0.5 * diameter / math.cos(math.pi / segments)
    return m3.Manifold.cylinder(height, radius, radius, segments)


@pytest.fixture(scope="module")
def cube():
    return mesh_box(20, 20, 20)


def t_shape() -> trimesh.Trimesh:
    """Stem 10x10x20 under a 30x10x5 bar: 2 x (10 x 10) mm^2 of bar underside overhangs."""
    return to_trimesh(box(10, 10, 20, (10, 0, 0)) + box(30, 10, 5, (0, 0, 20)))


def inverted_pyramid(side, height) -> trimesh.Trimesh:
    """Square pyramid standing on its apex at z = 0, base side ``side`` at z = ``height``."""
    h = side / 2
    vertices = [[0, 0, 0], [-h, -h, height], [h, -h, height], [h, h, height], [-h, h, height]]
    faces = [[0, 2, 1], [0, 3, 2], [0, 4, 3], [0, 1, 4], [1, 2, 3], [1, 3, 4]]
    return trimesh.Trimesh(vertices, faces, process=False)


def test_settings_defaults_and_validation():
    assert SETTINGS.min_wall_thickness == pytest.approx(0.8)
    with pytest.raises(PrintSettingsError, match=r"nozzle_diameter = 0.0 .*\[0.1, 2\]"):
        PrintSettings(nozzle_diameter=0.0)
    with pytest.raises(PrintSettingsError, match="infill_fraction = nan"):
        PrintSettings(infill_fraction=float("nan"))
    with pytest.raises(PrintSettingsError,
                       match=r"layer_height = 0.5 .*0.32\] \(at most 0.8 x nozzle_diameter = 0.4 mm"):
        PrintSettings(layer_height=0.5)
    with pytest.raises(PrintSettingsError, match="perimeters = 2.5"):
        PrintSettings(perimeters=2.5)
    with pytest.raises(PrintSettingsError, match="build_volume"):
        PrintSettings(build_volume=(220, 220))
    # the bound the nozzle sets, said with its reason (the declared range starts at 0.1)
    with pytest.raises(PrintSettingsError,
                       match=r"min_hole_diameter = 0.2 .*\[0.4, 50\] \(at least nozzle_diameter = 0.4 mm"):
        PrintSettings(min_hole_diameter=0.2)
    with pytest.raises(PrintSettingsError, match=r"build_volume\[z\] = -5"):
        PrintSettings(build_volume=(220, 220, -5))
    assert issubclass(PrintSettingsError, ValueError)
    with pytest.raises(ValueError, match=r"max_samples = 0 must be an integer in \[1, 1e\+07\]"):
        measure_wall_thickness(mesh_box(1, 1, 1), 0.8, max_samples=0)


def test_bad_mesh_input_is_named():
    with pytest.raises(MeshInputError, match="trimesh.Trimesh"):
        check_closed("cube.stl")
    with pytest.raises(MeshInputError, match="0 faces"):
        check_closed(trimesh.Trimesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int), process=False))


def test_open_mesh_is_caught(cube):
    opened = trimesh.Trimesh(cube.vertices, cube.faces[1:], process=False)
    assert check_closed(cube).passed and check_manifold_edges(cube).passed
    closed = check_closed(opened)
    assert not closed.passed and closed.value == 3  # the removed triangle's three edges
    assert not check_manifold_edges(opened).passed
    assert not check_printability(opened).passed


def test_flipped_mesh_is_caught(cube):
    inside_out = trimesh.Trimesh(cube.vertices, cube.faces[:, ::-1], process=False)
    assert check_winding(cube).passed and check_positive_volume(cube).value == pytest.approx(8000.0)
    assert check_winding(inside_out).value == 0 and not check_winding(inside_out).passed
    assert check_positive_volume(inside_out).value == pytest.approx(-8000.0)
    one_flipped = cube.faces.copy()
    one_flipped[0] = one_flipped[0, ::-1]
    partly = check_winding(trimesh.Trimesh(cube.vertices, one_flipped, process=False))
    assert not partly.passed and partly.value == 3


def test_two_shells_are_caught_but_a_void_is_not(cube):
    two = to_trimesh(box(10, 10, 10) + box(10, 10, 10, (15, 0, 0)))
    hollow = to_trimesh(box(20, 20, 20) - box(10, 10, 10, (5, 5, 5)))
    assert check_single_shell(cube).passed
    result = check_single_shell(two)
    assert not result.passed and result.value == 2
    void = check_single_shell(hollow)
    assert void.passed and void.value == 1 and "1 enclosed voids" in void.detail
    inverted_void_loose = trimesh.util.concatenate([cube, trimesh.Trimesh(
        two.vertices + [100, 0, 0], two.faces[:, ::-1], process=False)])
    assert check_single_shell(inverted_void_loose).value == 3  # inside-out shells outside a body count


def test_degenerate_faces_are_caught(cube):
    midpoint = cube.vertices[cube.faces[0, :2]].mean(axis=0)
    vertices = np.vstack([cube.vertices, midpoint])
    extra = [[cube.faces[0, 0], cube.faces[0, 0], cube.faces[0, 1]],  # repeated vertex
             [cube.faces[0, 0], len(cube.vertices), cube.faces[0, 1]]]  # collinear: zero area
    broken = trimesh.Trimesh(vertices, np.vstack([cube.faces, extra]), process=False)
    assert check_degenerate_faces(cube).value == 0 and check_degenerate_faces(cube).passed
    result = check_degenerate_faces(broken)
    assert result.value == 2 and not result.passed


@pytest.mark.parametrize("thickness", [2.0, 0.3])
def test_plate_wall_thickness(thickness):
    minimum, thin = check_wall_thickness(mesh_box(30, 20, thickness), SETTINGS)
    assert minimum.value == pytest.approx(thickness, abs=0.01)
    assert minimum.passed == (thickness >= 0.8) == thin.passed
    if thickness < 0.8:  # both 30 x 20 faces are thin, the edges are not
        assert thin.value == pytest.approx(2 * 30 * 20, rel=0.03)


def test_thin_region_area_is_area_weighted():
    # 20x20x10 block with a 20x20x0.5 flange flush with its bottom: flange top + bottom = 800 mm^2
    part = to_trimesh(box(20, 20, 10) + box(20, 20, 0.5, (20, 0, 0)))
    wall = measure_wall_thickness(part, SETTINGS.min_wall_thickness)
    assert wall.engine == "embree"
    assert wall.minimum == pytest.approx(0.5, abs=0.01)
    assert wall.thin_area == pytest.approx(800.0, rel=0.03)
    assert wall.sampled_area == pytest.approx(part.area, rel=1e-6)


def test_numpy_ray_engine_fallback_agrees_with_embree(monkeypatch):
    part = to_trimesh(box(20, 20, 10) + box(20, 20, 0.5, (20, 0, 0)))
    embree = measure_wall_thickness(part, 0.8)
    monkeypatch.setitem(sys.modules, "trimesh.ray.ray_pyembree", None)  # import now fails
    fallback = measure_wall_thickness(part, 0.8)
    assert fallback.engine.startswith("numpy") and embree.engine == "embree"
    assert fallback.minimum == pytest.approx(embree.minimum, abs=1e-6)
    assert fallback.thin_area == pytest.approx(embree.thin_area, rel=0.01)


def test_hollow_sphere_wall_matches_radii_and_is_fast():
    outer = trimesh.creation.icosphere(subdivisions=6, radius=10.0)  # 81,920 faces
    inner = trimesh.creation.icosphere(subdivisions=6, radius=9.0)
    shell = trimesh.Trimesh(np.vstack([outer.vertices, inner.vertices]),
                            np.vstack([outer.faces, inner.faces[:, ::-1] + len(outer.vertices)]), process=False)
    start = time.perf_counter()
    wall = measure_wall_thickness(shell, 0.8)
    elapsed = time.perf_counter() - start
    assert wall.minimum == pytest.approx(1.0, abs=0.01) and wall.thin_area == 0.0
    assert elapsed < 10.0, f"wall thickness of {len(shell.faces)} faces took {elapsed:.1f} s"


def test_hole_diameter_from_sections():
    plate = box(20, 20, 5)

    def with_hole(d):
        return to_trimesh(plate - circumscribed_cylinder(d, 7).translate((10, 10, -1)))

    good, small = check_min_hole(with_hole(3.0)), check_min_hole(with_hole(0.6))
    assert good.passed and good.value == pytest.approx(3.0, abs=0.02)
    assert not small.passed and small.value == pytest.approx(0.6, abs=0.02)
    slot = check_min_hole(to_trimesh(plate - box(0.6, 8, 7, (9.7, 6, -1))))  # closed slot: width counts
    assert not slot.passed and slot.value == pytest.approx(0.6, abs=0.02)
    # a 2 mm pin hole along y through a 10 mm lug, measured in the y sections
    lug = to_trimesh(box(10, 10, 10) - circumscribed_cylinder(2.0, 12).rotate((90, 0, 0)).translate((5, 11, 5)))
    assert check_min_hole(lug).value == pytest.approx(2.0, abs=0.02)
    hollow = to_trimesh(box(20, 20, 20) - box(10, 10, 10, (5, 5, 5)))
    assert check_min_hole(hollow).value is None  # an enclosed void is not a hole


def test_overhang_area_of_t_shape_and_pyramids():
    tee = check_overhang(t_shape(), SETTINGS)
    assert tee.value == pytest.approx(2 * 10 * 10)
    assert tee.passed == (200.0 <= SETTINGS.max_support_area)
    assert not check_overhang(t_shape(), PrintSettings(max_support_area=0.0)).passed
    assert check_overhang(t_shape(), PrintSettings(max_support_area=200.0)).passed
    side, height = 20.0, 5.0  # faces 63.4 deg from vertical: all four overhang
    slant = math.hypot(height, side / 2)
    assert check_overhang(inverted_pyramid(side, height), SETTINGS).value == pytest.approx(4 * 0.5 * side * slant)
    assert check_overhang(inverted_pyramid(20.0, 10.0), SETTINGS).value == 0.0  # exactly 45 deg
    assert check_overhang(inverted_pyramid(20.0, 20.0), SETTINGS).passed  # 26.6 deg
    assert check_overhang(mesh_box(20, 20, 20), SETTINGS).value == 0.0  # its bottom lies on the bed


def test_first_layer_area():
    assert check_first_layer(mesh_box(20, 30, 5), SETTINGS).value == pytest.approx(600.0)
    # apex-down pyramid: a (20 x 0.1 / 5) mm square at half a layer
    tip = check_first_layer(inverted_pyramid(20.0, 5.0), SETTINGS)
    assert tip.value == pytest.approx((20.0 * 0.1 / 5.0) ** 2) and not tip.passed


def test_build_volume(cube):
    assert check_build_volume(mesh_box(219, 10, 10), SETTINGS).passed
    too_long = check_build_volume(mesh_box(230, 10, 10), SETTINGS)
    assert not too_long.passed and too_long.value == pytest.approx(230 / 220)
    assert not check_build_volume(mesh_box(10, 10, 251), SETTINGS).passed


def test_mass_of_cube_by_hand(cube):
    # 20 mm cube at 20 % infill: shell 2400 mm^2 x 0.8 mm = 1920, infill 0.2 x (8000 - 1920) = 1216 -> 3136 mm^3
    sparse = PrintSettings(infill_fraction=0.2)
    mass, length = check_material(cube, sparse)
    assert mass.value == pytest.approx(3136.0 * 1.24 / 1000.0)
    assert length.value == pytest.approx(3136.0 / (math.pi * 0.875 ** 2))
    # the default is solid (infill 1.0): all 8000 mm^3 are printed
    assert SETTINGS.infill_fraction == 1.0
    mass, length = check_material(cube, SETTINGS)
    assert mass.value == pytest.approx(8000.0 * 1.24 / 1000.0)
    assert length.value == pytest.approx(8000.0 / (math.pi * 0.875 ** 2))
    # 1 mm cube: the 4.8 mm^3 shell is capped at the 1 mm^3 volume, so it is printed solid
    assert check_material(mesh_box(1, 1, 1), sparse)[0].value == pytest.approx(1.24e-3)
    flipped = trimesh.Trimesh(cube.vertices, cube.faces[:, ::-1], process=False)
    assert check_material(flipped, SETTINGS)[0].value is None


def test_report_passes_good_part_and_serialises(cube):
    report = check_printability(cube, SETTINGS)
    assert report.passed, [c for c in report.checks if not c.passed]
    data = json.loads(json.dumps(report.to_dict(), allow_nan=False))
    assert data["passed"] and {c["name"] for c in data["checks"]} >= {
        "closed", "manifold_edges", "winding", "positive_volume", "single_shell", "degenerate_faces",
        "min_wall_thickness", "thin_wall_area", "min_hole_diameter", "overhang_area", "first_layer_area",
        "fits_build_volume", "estimated_mass", "filament_length"}
    assert report["estimated_mass"].unit == "g"


def test_orientation_lays_t_flat():
    # lying on its side the T needs no support and is 10 mm tall; upright it overhangs 200 mm^2
    tee = t_shape()
    choice = choose_orientation(tee, AUTO)
    assert choice.best.label in ("-y down", "+y down")
    assert choice.best.overhang_area == 0.0 and choice.best.height == pytest.approx(10.0)
    assert choice.best.first_layer_area == pytest.approx(10 * 20 + 30 * 5)
    placed = posed(tee, choice.transform)
    assert placed.bounds[0] == pytest.approx([0, 0, 0], abs=1e-9)
    for _, rotation in candidate_rotations(tee):
        assert np.linalg.det(rotation[:3, :3]) == pytest.approx(1.0)
    chosen, report = check_printability_in_best_orientation(tee, AUTO)
    assert report.passed and report["overhang_area"].value == 0.0 and chosen.best.label == choice.best.label
    strict = PrintSettings(max_support_area=0.0, orientation="auto")
    assert not check_printability(tee, strict).passed  # as modelled (upright) it overhangs
    assert check_printability_in_best_orientation(tee, strict)[1].passed  # lying flat it does not
    json.dumps(choice.to_dict(), allow_nan=False)


def test_flat_orientation_keeps_the_model_z_axis_vertical():
    """The default ("flat") chooses only between the two poses with the model's z axis vertical:
    the T goes on its 30 x 10 bar (no overhang, 25 mm tall), not on its side as "auto" would."""
    assert SETTINGS.orientation == "flat"
    tee = t_shape()
    choice = choose_orientation(tee, SETTINGS)
    assert sorted(p.label for p in choice.candidates) == ["+z down", "-z down"]
    assert choice.best.label == "+z down" and choice.best.overhang_area == 0.0
    assert choice.best.height == pytest.approx(25.0) and choice.best.first_layer_area == pytest.approx(30 * 10)
    upright = {p.label: p for p in choice.candidates}["-z down"]  # as modelled: the bar's underside overhangs
    assert upright.overhang_area == pytest.approx(2 * 10 * 10)
    assert choose_orientation(tee, AUTO).best.label in ("-y down", "+y down")
    # on the 30 x 2 face of a 30 x 2 x 40 plate, although lying on its side would be far better
    plate = mesh_box(30, 2, 40)
    assert choose_orientation(plate, SETTINGS).best.label in ("-z down", "+z down")
    assert choose_orientation(plate, AUTO).best.label in ("-y down", "+y down")
    chosen, report = check_printability_in_best_orientation(tee, PrintSettings(max_support_area=0.0))
    assert chosen.best.label == "+z down" and report.passed


def test_orientation_puts_pyramid_on_its_base():
    choice = choose_orientation(inverted_pyramid(20.0, 5.0), SETTINGS)
    assert choice.best.label == "+z down" and choice.best.overhang_area == 0.0
    assert choice.best.first_layer_area == pytest.approx(400.0, rel=0.05)
    with pytest.raises(OrientationError, match="first_layer = -1"):
        OrientationWeights(first_layer=-1)


def test_orientation_does_not_stand_a_part_on_too_small_a_first_layer():
    """A 40 x 2 x 2 mm bar needs no support in any axis pose; with only overhang scored they all
    tie, and standing it on its 4 mm^2 end (first in candidate order) would fail the first-layer
    check (10 mm^2): such poses rank after those with enough bed contact."""
    bar = mesh_box(40, 2, 2)
    flat = OrientationWeights(support_volume=0.0, first_layer=0.0, height=0.0)
    choice = choose_orientation(bar, AUTO, flat)
    scores = {p.label: p for p in choice.candidates}
    assert scores["-x down"].score == choice.best.score == 0.0
    assert scores["-x down"].first_layer_area == pytest.approx(4.0)
    assert choice.best.first_layer_area == pytest.approx(80.0)
    assert SETTINGS.min_first_layer_area == 10.0
    assert check_printability_in_best_orientation(bar, AUTO, flat)[1].passed
