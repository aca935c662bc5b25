"""Continuum verification of the finger frame: loads from the frame, 2D/3D models against beam theory."""

from __future__ import annotations

import math

import meshio
import numpy as np
import pytest

from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.continuum import gate_models, hole_kt, plane, sag
from linkfinger.pipeline.continuum import loads as continuum_loads
from linkfinger.pipeline.continuum import stations as st
from linkfinger.pipeline.continuum import verification as cv

POSE = (33.0, 33.0)  # full flexion: the default design's worst pose
# The design before the strength change (12 mm deep parts, 6 mm tongue, 3 mm lugs, a nylon string,
# on the then default 16 mm width and 0.3 mm axial clearance, pinned since the lateral case widened
# the default to 20 mm with 0.15 mm): the acceptance numbers below that depend on the geometry (the
# 3D-comparable stretch of a 12 mm deep proximal, the distal's palmar slope and its sag within 5 %,
# the 3D levels' DOF calibration) were measured on it. The continuum models and their frame are
# solid whatever the print settings (``frame_state``), so those are left at their defaults.
PRE_STRENGTH = ("parts.height=12", "parts.width=16", "parts.tongue_width=6", "parts.axial_clearance=0.3",
                "parts.lug_radius=3", "loads.string_material=nylon_monofilament")


def _state(overrides=()):
    config = load_config(overrides=list(overrides))
    result, frame_result, loads = continuum_loads.frame_state(config, POSE)
    return config, result, frame_result, loads


@pytest.fixture(scope="module")
def state():
    return _state()


@pytest.fixture(scope="module")
def pre_strength_state():
    return _state(PRE_STRENGTH)


def test_part_loads_balance_and_match_the_frame(state):
    config, result, _, loads = state
    for part, pl in loads.items():
        assert pl.imbalance < 1e-9, part
    # independent: the proximal's A load is the frame's MCP reaction, its C load the string force
    a = loads["proximal"]["A"]
    assert a.force == pytest.approx((result.mcp_reaction["fx_N"], result.mcp_reaction["fy_N"]), rel=1e-9)
    assert a.moment == pytest.approx(result.mcp_reaction["mz_Nmm"], rel=1e-9)
    assert loads["proximal"]["C"].magnitude == pytest.approx(result.string_forces["CD"], rel=1e-9)
    assert loads["distal"]["K"].magnitude == pytest.approx(config.loads.tip_N, rel=1e-9)
    # the pin force is action and reaction between neighbours (same magnitude in both frames)
    assert loads["proximal"]["B"].magnitude == pytest.approx(loads["intermediate"]["B"].magnitude, rel=1e-9)


def test_plane_model_supports_carry_nothing_and_holes_concentrate(state):
    config, _, _, loads = state
    material = continuum_loads.part_material(config)
    for part in ("proximal", "distal"):
        geometry = plane.plane_geometry(config.design, part)
        res = plane.solve_part(config.design, geometry, loads[part], material, gate_models.H_GATE)
        largest = max(p.magnitude for p in loads[part].loads)
        for name, (rx, ry) in res.reactions.items():
            assert math.hypot(rx, ry) < 1e-6 * largest, (part, name)
        for hole, p in plane.loaded_holes(geometry, loads[part]):
            peak = res.peak_von_mises(hole.center, hole.radius + plane.PEAK_RING).value
            assert peak / plane.nominal_stress(hole, p.magnitude, geometry.thickness) > 1.0, (part, hole.name)


def test_sag_ignores_rigid_body_motion_and_sees_bending():
    x = (5.0, 20.0, 35.0)
    assert sag._chord_sag(x, [0.3 + 0.01 * xi for xi in x]) == pytest.approx(0.0, abs=1e-15)
    # a simply supported span's parabola v = c x (L - x) sags by c (L/2)^2 relative to its chord at 0, L
    c, L = 1e-5, 40.0
    assert sag._chord_sag((0.0, 20.0, 40.0), [c * xi * (L - xi) for xi in (0.0, 20.0, 40.0)]) == pytest.approx(c * 400)


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_frame_deflection_between_nodes_is_the_beam_solution(theory):
    """A one-element cantilever (the bone of a frame with fea.elements_per_bone = 1) with a tip
    load: the deflection inside the element is the closed form v = -P x^2 (3L - x) / (6 EI)
    - P x / (kappa G A) (no shear term for Euler-Bernoulli)."""
    from types import SimpleNamespace

    from frame_stand_ins import Material, Section

    from linkfinger.fea import Frame
    from linkfinger.fea.solver import solve

    sec, mat, P, L = Section(A=80.0, I=640.0), Material(E=3500.0), 25.0, 40.0
    frame = Frame(theory=theory)
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", L, 0.0)
    frame.add_beam("AB", "A", "B", sec, mat)
    frame.add_nodal_load("B", fy=-P)
    model = SimpleNamespace(frame=frame, bone_elements={"proximal": ["AB"]})
    x = np.array([5.0, 13.0, 20.0, 31.0])
    kga = sec.kappa * mat.G * sec.A if theory == "timoshenko" else math.inf
    exact = -P * x**2 * (3 * L - x) / (6 * mat.E * sec.I) - P * x / kga
    np.testing.assert_allclose(sag.frame_deflection(model, solve(frame), "proximal", x), exact, rtol=1e-10)


def test_frame_deflection_slope_meets_the_next_node_and_sag_needs_no_inner_node():
    """On the finger with 3 elements a bone, the field's rotation theta1 + int M / EI at the end of
    every element equals the frame's rotation of its end node (the sign of M and EI checked against
    the solver); with 1 element a bone the sag still comes out, at the same points."""
    config = load_config(overrides=["fea.elements_per_bone=3"])
    result, frame_result, _ = continuum_loads.frame_state(config, POSE)
    model = result.model
    compiled = model.frame.compile()
    EI = dict(zip(compiled.beam_names, compiled.beam_EI))
    checked = 0
    for names in model.bone_elements.values():
        for name in names[:-1]:  # the last element of a bone ends at a pin (a moment release)
            member, L = model.frame.members[name], model.frame.length(name)
            M0, ML = frame_result.member_forces(name, [0.0, L]).M
            end = frame_result.displacement(member.start).rz + 0.5 * (M0 + ML) * L / EI[name]
            assert end == pytest.approx(frame_result.displacement(member.end).rz, rel=1e-8, abs=1e-12), name
            checked += 1
    assert checked >= 6  # 3 a bone, and one more on each side of every step of its section
    one = load_config(overrides=["fea.elements_per_bone=1"])
    r1, f1, _ = continuum_loads.frame_state(one, POSE)
    for part in ("proximal", "intermediate", "distal"):
        s1, s3 = (sag.frame_sag(c.design, r.model, f, part)
                  for c, r, f in ((one, r1, f1), (config, result, frame_result)))
        assert s1["x_mm"] == s3["x_mm"] and math.isfinite(s1["sag_mm"]) and s1["sag_mm"] != 0.0


@pytest.mark.parametrize("overrides", [(), PRE_STRENGTH], ids=["default", "pre-strength"])
def test_stations_keep_clear_of_loads_and_of_forks(overrides):
    design = load_config(overrides=list(overrides)).design
    from linkfinger.cad import solids, solids_sections

    for part in ("proximal", "intermediate", "distal"):
        stations = st.stations(design, part)
        assert stations, part
        loads = [h.point[0] for h in solids.holes(design, part)] + ([design.linkage.HJ] if part == "distal" else [])
        x0, x1 = st.full_width_run(design, part)
        for s in stations:
            assert x0 <= s.x <= x1
            assert min(abs(s.x - x) for x in loads) >= st.SAINT_VENANT_DEPTHS * (s.depth - 1.0), (part, s)
            if s.solid_comparable:  # a full width of bone on both sides, far from any slot
                lag = st.SHEAR_LAG_WIDTHS * design.parts.width
                for dx in (-lag, lag):
                    (cut,) = solids_sections.cross_sections(design, part, [s.x + 0.999 * dx])
                    spans = [r.outer[:, 1].max() - r.outer[:, 1].min() for r in cut.regions]
                    assert max(spans) >= design.parts.width - 1e-6, (part, s, dx)
    # the proximal bone (40 mm, 12 deep) has a stretch comparable in 3D (14 deep it has none: no
    # station is then far enough from both its lugs and its fork slot); the distal is stubby
    if overrides == PRE_STRENGTH:
        assert design.parts.height == 12.0
        assert any(s.solid_comparable for s in st.stations(design, "proximal"))
    assert len({s.x for s in st.stations(design, "proximal")}) == 3
    assert len({s.x for s in st.stations(design, "distal")}) == 1


def _plane_stations_match_beam_theory(config, result, frame_result, loads):
    material = continuum_loads.part_material(config)
    for part in ("proximal", "intermediate", "distal"):
        stations = st.stations(config.design, part)
        geometry = plane.plane_geometry(config.design, part)
        res = plane.solve_part(config.design, geometry, loads[part], material, gate_models.H_GATE)
        frame = cv.frame_station_stresses(config.design, result.model, frame_result, stations)
        for s in stations:
            scale = max(frame[(s.x, fib)]["von_mises_tapered"] for fib in ("top", "bottom"))
            v = float(res.von_mises_at(cv._probe(s, 2))[0])
            assert abs(v - frame[(s.x, s.fibre)]["von_mises_tapered"]) / scale < 0.10, (part, s, v)
            if s.slope == 0.0 and part != "distal":
                assert frame[(s.x, s.fibre)]["von_mises_tapered"] == frame[(s.x, s.fibre)]["von_mises"]


def test_plane_model_matches_beam_theory_at_every_station(state, pre_strength_state):
    """Acceptance: 2D von Mises within 10 % (of the station's larger fibre stress) of the frame's
    beam stress, with the tapered-beam term on the distal's inclined palmar face: at every station of
    the default design and of the pre-strength one; the distal's sag and palmar slope on the latter
    (the 14 mm deep, stubbier distal sags 7 % more in 2D than in the frame, its face rises ~0.067)."""
    _plane_stations_match_beam_theory(*state)
    config, result, frame_result, loads = pre_strength_state
    _plane_stations_match_beam_theory(config, result, frame_result, loads)
    material = continuum_loads.part_material(config)
    # deflection: the distal (full width but for its short tongue) sags in 2D as in the frame
    frame_sag = sag.frame_sag(config.design, result.model, frame_result, "distal")
    geometry = plane.plane_geometry(config.design, "distal")
    res = plane.solve_part(config.design, geometry, loads["distal"], material, gate_models.H_GATE)
    assert sag.continuum_sag(res, frame_sag["x_mm"], config.design.parts.width) == pytest.approx(
        frame_sag["sag_mm"], rel=0.05)
    # on the distal the flexure formula alone is 11 % off at the inclined face; the wedge term fixes it
    (top,) = [s for s in st.stations(config.design, "distal") if s.fibre == "top"]
    assert top.slope == pytest.approx(0.1, abs=0.005)
    f = cv.frame_station_stresses(config.design, result.model, frame_result, st.stations(config.design, "distal"))
    assert f[(top.x, "top")]["von_mises_tapered"] < 0.97 * f[(top.x, "top")]["von_mises"]


def test_plane_study_gci_of_every_station_is_below_one_percent(state):
    config, _, _, loads = state
    for part in ("distal", "intermediate"):
        stations = st.stations(config.design, part)
        study, _, _ = cv.plane_study(config, part, loads[part], stations, levels=3)
        for s in stations:
            q = study[f"{part} {s.label} {s.fibre}"]
            assert q.gci_fine is not None and q.gci_fine < 0.01, (part, s, q.values, q.label)


def test_solid_model_of_proximal_agrees_converges_and_writes_vtu(pre_strength_state, tmp_path):
    """Acceptance: the width-averaged 3D stress (beam theory's quantity) at every proximal station
    within 10 % of the frame's, from a three-level TetGen study with GCI < 2 % (1 % until the
    study was cut to ~120k DOF to fit the report in ~1 GB: its unnested meshes now move station
    values by up to 0.4 % between levels, bounded at 3 times that). On the pre-strength
    design: a 14 mm deep proximal has no station comparable in 3D, and with 4 mm lugs the sag's
    first point (5 mm from A) is where the lug-root fillets end."""
    config, result, frame_result, loads = pre_strength_state
    stations = st.stations(config.design, "proximal")
    frame_sag = sag.frame_sag(config.design, result.model, frame_result, "proximal")
    study, res = cv.solid_study(config, "proximal", loads["proximal"], stations,
                                bone=(frame_sag["x_mm"], config.design.parts.width))
    # deflection: the bone's sag (free of rigid-body motion) in 3D against the frame's
    q = study["proximal bone sag (mm)"]
    assert q.gci_fine is not None and q.gci_fine < 0.02, q.values
    # 10 %: the sag's first point (an eighth of the bone from A) sits 1 mm from the root fillets of
    # the proximal's full-width lugs, whose local bending the beam does not have (3D 9 % more sag)
    assert q.values[-1] == pytest.approx(frame_sag["sag_mm"], rel=0.10)
    # Celik: ratios above 1.3 ideally. The proximal's small features (the square-edged bands round
    # A, the fillets) set the mesh size at every level, so the representative h of the levels are
    # only ~6-9 % apart: the 3D GCI is the less reliable for it
    assert study.h[0] / study.h[1] > 1.05 and study.h[1] / study.h[2] > 1.05
    largest = max(p.magnitude for p in loads["proximal"].loads)
    assert np.linalg.norm(res.reactions["support patch"]) < 1e-6 * largest
    frame = {(s.label, s.fibre): st.frame_stress(config.design, result.model, frame_result, s)["von_mises"]
             for s in stations}
    for s in stations:
        assert s.solid_comparable
        q = study[f"proximal {s.label} {s.fibre}"]
        assert q.gci_fine is not None and q.gci_fine < 0.02, (s, q.values, q.label)
        scale = max(frame[(s.label, "top")], frame[(s.label, "bottom")])
        assert abs(q.values[-1] - frame[(s.label, s.fibre)]) / scale < 0.10, s
    # and the 3D and 2D models agree with each other where both hold
    plane_res = plane.solve_part(config.design, plane.plane_geometry(config.design, "proximal"), loads["proximal"],
                                 continuum_loads.part_material(config), gate_models.H_GATE)
    for s in stations:
        scale = max(frame[(s.label, "top")], frame[(s.label, "bottom")])
        v2 = float(plane_res.von_mises_at(cv._probe(s, 2))[0])
        assert abs(study[f"proximal {s.label} {s.fibre}"].values[-1] - v2) / scale < 0.06, s
    path = cv.write_vtu(res, tmp_path / "proximal_3d.vtu")
    back = meshio.read(path)
    # the whole part: the half model's vertices first, then the mirror images of those off the plane
    n = res.mesh.p.shape[1]
    on_plane = np.abs(res.mesh.p[2]) < 1e-9
    assert back.points.shape[0] == 2 * n - on_plane.sum() and len(back.cells_dict["tetra"]) == 2 * res.mesh.t.shape[1]
    assert np.allclose(back.point_data["displacement"][:n], res.displacement)
    assert np.allclose(back.points[n:, 2], -res.mesh.p[2, ~on_plane])
    with pytest.raises(ValueError, match="path="):
        cv.write_vtu(res, tmp_path / "x.vtk")


def test_hole_kt_factors_and_switch(state):
    config = state[0]
    on = hole_kt.hole_kt_factors(config, POSE)
    assert on["frame_fos"] == pytest.approx(state[1].fos, rel=1e-12)
    assert on["fos"] == min(on["frame_fos"], on["hole_fos"])
    for part in ("proximal", "intermediate", "distal"):
        assert on["parts"][part]["kt"] > 1.0
    off = hole_kt.hole_kt_factors(config.__class__(**{**vars(config), "fea": config.fea.__class__(
        **{**vars(config.fea), "hole_kt": False})}), POSE)
    assert off["fos"] == off["frame_fos"] and "false" in off["uses"]


def test_deep_bone_coarse_3d_level_is_held_by_its_support_patch():
    """Issue 10: with parts.height = 14 mm the coarsest 3D level (h = 4 mm) once had no boundary-face
    centroid within SUPPORT_RADIUS of the back of the boss; the support patch holds anyway (the faces
    round the nearest surface vertex), carries only the loads' imbalance, and the model's stations
    agree with the frame's beam stress. The design is the one this was written on: the 16 mm wide
    parts of the time (8 mm tongue, 0.3 mm axial clearance), pinned since the lateral case widened
    the default to 20 mm. (On the 20 mm part the A-hole wall selection also takes four tiny end-face
    slivers at the hole's rim, ~2.4e-4 mm^2, whose share of the A clamp torque leaves a 7.8e-4 N
    imbalance on the patch: a wall-selection matter, not the patch's.)"""
    from linkfinger.pipeline.continuum import solid

    config = load_config(overrides=["parts.height=14", "parts.width=16", "parts.tongue_width=8",
                                    "parts.axial_clearance=0.3"])
    result, frame_result, loads = continuum_loads.frame_state(config, POSE)
    geometry = plane.plane_geometry(config.design, "proximal")
    res = solid.solve_part_3d(config.design, geometry, loads["proximal"], continuum_loads.part_material(config),
                              cv.SOLID_LEVELS_H[0])
    largest = max(p.magnitude for p in loads["proximal"].loads)
    assert np.linalg.norm(res.reactions["support patch"]) < 1e-6 * largest
    stations = st.stations(config.design, "proximal")
    frame = cv.frame_station_stresses(config.design, result.model, frame_result, stations)
    values, _ = cv.measure_solid(res, geometry, loads["proximal"], stations, config.design.parts)
    # the rule of the 3D comparison (with a 14 mm bone no station is far enough from the fork slot)
    for s in (s for s in stations if s.solid_comparable):
        scale = max(frame[(s.x, fib)]["von_mises_tapered"] for fib in ("top", "bottom"))
        v3 = values[f"proximal {s.label} {s.fibre}"]
        assert abs(v3 - frame[(s.x, s.fibre)]["von_mises_tapered"]) / scale < 0.10, s


def test_solid_levels_coarsen_only_parts_too_big_for_the_dof_budget():
    """The default proximal (the part the constants were measured on) keeps the documented levels,
    and the DOF-per-volume constant of the estimate is its finest mesh's (of its model, the half);
    parts too big for the budget, 40 mm wide and a 1000 mm long one, get all three levels coarsened
    by one factor, so that their ratios stay and the estimated finest DOF is the budget."""
    from linkfinger.fea.continuum import p2_basis
    from linkfinger.pipeline.continuum import solid

    design = load_config().design
    assert cv.solid_levels(design, "proximal") == cv.SOLID_LEVELS_H
    h = cv.SOLID_LEVELS_H[-1]
    dofs = 3 * p2_basis(solid.mesh_solid(design, "proximal", h)).N
    assert dofs < cv.MAX_SOLID_DOFS  # it fits: nothing to coarsen
    assert cv.SOLID_DOFS_PER_VOLUME * solid.model_volume(design, "proximal") / h**3 == pytest.approx(dofs, rel=0.01)
    for overrides, least in ((["parts.width=40"], 1.03), (["linkage.AB=1000"], 2.0)):
        big = load_config(overrides=overrides).design
        unscaled = cv.SOLID_DOFS_PER_VOLUME * solid.model_volume(big, "proximal") / h**3
        assert unscaled > least**3 * cv.MAX_SOLID_DOFS, overrides  # too big for the budget at the finest h
        levels = np.array(cv.solid_levels(big, "proximal"))
        np.testing.assert_allclose(levels / levels[-1], np.array(cv.SOLID_LEVELS_H) / h, rtol=1e-12)
        assert levels[-1] > least * h, overrides
        estimate = cv.SOLID_DOFS_PER_VOLUME * solid.model_volume(big, "proximal") / levels[-1] ** 3
        assert estimate == pytest.approx(cv.MAX_SOLID_DOFS, rel=1e-9), overrides

def test_half_model_of_the_proximal_gives_the_whole_parts_stations(monkeypatch):
    """Every part is its own mirror image about z = 0 and its loads lie in that plane, so its 3D
    model is the half z >= 0 (half the DOF). At the study's finest level the half's bone stations and
    sag agree with the whole part's model (another mesh: to the remesh noise, < 2 % of the station's
    scale) and both models balance their loads."""
    from linkfinger.cad.solids import build_part, mid_plane_half
    from linkfinger.pipeline.continuum import solid

    config = load_config()
    _, _, loads = continuum_loads.frame_state(config, POSE)
    geometry = plane.plane_geometry(config.design, "proximal")
    stations = st.stations(config.design, "proximal")
    bone = (sag.sag_points(config.design, config.design.linkage.AB), config.design.parts.width)
    h, n = cv.SOLID_LEVELS_H[-1], cv.SOLID_LEVELS_SEGMENTS[-1]
    material = continuum_loads.part_material(config)
    assert solid.model_surface(config.design, "proximal", n)[1] is not None
    assert solid.model_volume(config.design, "proximal", n) == pytest.approx(
        build_part(config.design, "proximal", n).volume() / 2, rel=1e-9)
    half = solid.solve_part_3d(config.design, geometry, loads["proximal"], material, h, n)
    monkeypatch.setattr(solid, "mid_plane_half", lambda part: None)
    solid.model_surface.cache_clear()
    solid.mesh_solid.cache_clear()
    try:
        whole = solid.solve_part_3d(config.design, geometry, loads["proximal"], material, h, n)
    finally:
        solid.model_surface.cache_clear()
        solid.mesh_solid.cache_clear()
    assert whole.mirror is None and half.mirror is not None
    assert half.u.size < 0.55 * whole.u.size
    largest = max(p.magnitude for p in loads["proximal"].loads)
    for result in (half, whole):
        assert np.linalg.norm(result.reactions["support patch"]) < 1e-4 * largest
    (v_half, _), (v_whole, _) = (cv.measure_solid(r, geometry, loads["proximal"], stations, config.design.parts, bone)
                                 for r in (half, whole))
    scale = max(abs(v) for v in v_whole.values())
    for key, value in v_whole.items():
        if key == "proximal bone sag (mm)":
            assert v_half[key] == pytest.approx(value, rel=0.03), key
        else:
            assert abs(v_half[key] - value) < 0.02 * scale, key
    assert mid_plane_half(build_part(config.design, "proximal", n).translate((0.0, 0.0, 0.5))) is None
