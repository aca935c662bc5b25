"""The station rule: stress at each station with the section cut there, both sides of every step.

Independent checks: where the CAD puts the steps (cad.solids.shoulders), the lug-root
stress by hand statics (string force x lever over the rectangle's section modulus), and a mesh study
whose governing stress must not depend on the mesh."""

import math

import numpy as np
import pytest
from frame_stations import station_von_mises

from linkfinger.cad import solids
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.finger.convergence import frame_convergence
from linkfinger.pipeline.finger.load_case import analyse_pose
from linkfinger.pipeline.finger.sections import BREAK_WIDTH, finger_sections
from linkfinger.pipeline.finger.sweep import model_sections


@pytest.mark.parametrize("height", [12.0, 10.0])
def test_steps_are_found_where_the_cad_puts_them(height):
    """Every tongue shoulder and fork slot bottom is a step of the bone's section: a break within
    BREAK_WIDTH of the flat cut face the CAD reports (its fillet then ramps the section over r),
    with an element end on it. A lug is as thick as the part at its pin (full width on the
    proximal, the tongue's on the others), so no arm steps; each gets a station at its root."""
    config = load_config(overrides=[f"parts.height={height}"])
    sections = model_sections(config)
    for part, bone in sections.bones.items():
        faces = [s.x for s in solids.shoulders(config.design, part)]
        assert len(faces) == {"proximal": 1, "intermediate": 2, "distal": 1}[part]
        for x in faces:
            assert min(abs(b - x) for b in bone.breaks) < 2 * BREAK_WIDTH, (part, x, bone.breaks)
            assert min(abs(node - x) for node in bone.nodes) < 0.06, (part, x)
    for name, arm in sections.arms.items():
        assert arm.breaks == (), name
        stations = [x0 + st.x for x0, sts in zip(arm.nodes, arm.stations) for st in sts]
        assert min(abs(x - height / 2.0) for x in stations) < 1e-6, name  # the lug root


def test_a_lug_is_evaluated_at_its_root_with_the_section_cut_there(config, sections):
    """Just outside the bone the A-C arm is the lug alone: a full-width x 2 lug_radius rectangle."""
    P = config.design.parts
    arm = sections.arms["AC"]
    stations = {round(x0 + st.x, 6): st.section for x0, sts in zip(arm.nodes, arm.stations) for st in sts}
    root = stations[round(P.boss_radius, 6)]
    b, h = P.width, 2 * P.lug_radius
    assert root.A == pytest.approx(b * h, rel=1e-9)
    assert root.I == pytest.approx(b * h**3 / 12, rel=1e-9)


@pytest.mark.parametrize("pose", [(33.0, 33.0), (33.0, 40.0), (36.5, 38.0)])
def test_lug_root_stress_matches_hand_statics(config, sections, pose):
    """The A-C arm is a cantilever from the bone loaded only by the string at C: at the lug root
    N = T.axis, V = T x axis, M = (C - root) x T over the lug rectangle; von Mises over the depth from
    sigma = N/A + M y/I and the rectangle's parabola tau = 1.5 V/A (1 - 4 y^2/h^2) (a short lug
    peaks at its middle, from the shear)."""
    r = analyse_pose(config, sections, *pose)
    P = config.design.parts
    pts = r.model.pose.points
    a, c, d = (np.asarray(pts[k], dtype=float) for k in "ACD")
    axis = (c - a) / np.linalg.norm(c - a)
    tension = r.string_forces["CD"] * (d - c) / np.linalg.norm(d - c)
    lever = c - (a + P.boss_radius * axis)
    moment = lever[0] * tension[1] - lever[1] * tension[0]
    shear = axis[0] * tension[1] - axis[1] * tension[0]
    b, h = P.width, 2 * P.lug_radius  # the proximal's lugs are full width
    y = np.linspace(-h / 2, h / 2, 200001)
    sigma = np.dot(tension, axis) / (b * h) + moment * y / (b * h**3 / 12)
    tau = 1.5 * shear / (b * h) * (1 - 4 * y**2 / h**2)
    hand = np.sqrt(sigma**2 + 3 * tau**2).max()
    assert station_von_mises(r, "AC", P.boss_radius) == pytest.approx(hand, rel=1e-6)


def test_governing_stress_does_not_depend_on_the_mesh(config):
    """`converge` at the worst pose: GCI < 1 % for max von Mises and FoS, and the default mesh
    (level 1 of the study) within 1 % of the extrapolate."""
    study = frame_convergence(config, (33.0, 40.0), levels=4, progress=False)
    for name in ("max von Mises", "FoS"):
        q = study[name]
        assert q.gci_fine is not None and abs(q.gci_fine) < 0.01, name
        assert q.values[1] == pytest.approx(q.extrapolated, rel=0.01), name


def test_refining_only_the_arms_leaves_the_peak_where_it_is(config):
    """The issue's check: elements_per_arm 8 / 16 / 64 once gave 26.35 / 23.1 / 21.5 MPa."""
    values = [analyse_pose(config, finger_sections(config.design, 8, n), 33.0, 33.0).max_von_mises
              for n in (8, 16, 64)]
    assert max(values) == pytest.approx(min(values), rel=1e-3)


def test_no_station_sits_in_the_tip_contact_patch(config, sections):
    from linkfinger.pipeline.finger.frame import TIP_PATCH

    tip = sections.tip
    last = max(x0 + st.x for x0, sts in zip(tip.nodes, tip.stations) for st in sts)
    assert last <= tip.length - TIP_PATCH + 1e-9
    # and a very fine tip mesh does not find a tiny section near K (it once gave FoS 0.12)
    fine = analyse_pose(config, finger_sections(config.design, 8, 2000), 33.0, 40.0)
    coarse = analyse_pose(config, sections, 33.0, 40.0)
    assert fine.fos == pytest.approx(coarse.fos, rel=1e-3)
    assert math.isfinite(fine.fos)


def test_a_lug_the_pad_swallows_has_no_corner_station():
    """With the tip point K 250 mm palmar of J the distal's pad covers its string lug G: the lug has no
    re-entrant corner, so no root (cad.solids.lug_roots), no corner station and no fillet. Its station
    had been put at the pin, inside the hole, and the gate stopped there."""
    from linkfinger.pipeline.finger.sections import corner_stations

    far = load_config(overrides=["linkage.JK=250"]).design
    roots = {r.point: r for r in solids.lug_roots(far, "distal")}
    assert "G" not in roots and len(roots["I"].corners) == 2
    names = [s.name for s in corner_stations(far)]
    assert "distal G lug root" not in names and "distal I lug root" in names
    default = [s.name for s in corner_stations(load_config().design)]
    assert "distal G lug root" in default and len(default) == len(names) + 1
