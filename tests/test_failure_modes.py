"""The gate takes the minimum over every failure mode of the printed finger (issue 12).

Each mode's number is checked against an independent value: a second solve of the frame, a hand
calculation with the published method's numbers, or the table's published breaking load. Weakening
one thing lowers exactly the modes it should.
"""

import io
import json
import math
from contextlib import redirect_stdout
from functools import cache

import pytest

from linkfinger.pipeline.cli.main import main
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.continuum.loads import frame_state
from linkfinger.pipeline.finger.load_case import analyse_pose
from linkfinger.pipeline.finger.sweep import model_sections
from linkfinger.pipeline.modes.strength import build_directions
from linkfinger.pipeline.verdict import evaluate

QUICK = ("check.require_print_ready=false",)


@cache
def verdict_of(*overrides):
    return evaluate(load_config(overrides=list(QUICK + overrides)))


def rows(verdict, mode=None, location=None, case=None):
    return [m for m in verdict.modes
            if (mode is None or m.mode == mode) and (location is None or location in m.location)
            and (case is None or m.load_case == case)]


def one(verdict, mode, location, case="pinch"):
    """the row of ``mode`` at ``location`` in one load case (the second methods below solve the pinch)"""
    (row,) = rows(verdict, mode, location, case)
    return row


def test_check_json_has_every_mode_and_takes_their_minimum():
    out = io.StringIO()
    with redirect_stdout(out):
        code = main(["check", "--json"])
    data = json.loads(out.getvalue())
    assert code == 0 and data["passed"] is True  # the default design passes every mode as printed
    modes = data["modes"]
    assert {"member stress x corner Kt", "hole peak (Kt)", "pin shear", "pin bending", "plate tension at hole",
            "plate shear-out", "plate bearing", "string tension"} <= {m["mode"] for m in modes}
    assert {m["load_case"] for m in modes} == {case for case, entry in data["cases"].items() if entry["modes"]}
    for m in modes:
        assert set(m) >= {"mode", "location", "pose", "demand", "capacity", "unit", "fos", "load_case"}
        assert set(m["pose"]) == {"CD", "DG", "pip_deg", "dip_deg"}
        if m["fos"] is None:  # JSON has no inf: a mode carrying nothing (the dorsal case's slack strings)
            assert m["demand"] == 0.0 and m["capacity"] > 0, m
        else:
            assert m["fos"] == pytest.approx(m["capacity"] / m["demand"], rel=1e-12)
    fos = [math.inf if m["fos"] is None else m["fos"] for m in modes]
    assert data["fos"] == min(fos) >= 2.0
    assert data["governing"] == modes[0]
    assert fos == sorted(fos)
    assert "AC." not in json.dumps([m["location"] for m in modes])  # places in a designer's words


def test_default_parts_are_printed_flat():
    directions = build_directions(load_config())
    assert all(abs(abs(d[2]) - 1.0) < 1e-12 for d in directions.values())


def test_string_tension_against_a_second_solve_and_the_published_breaking_load():
    verdict = verdict_of()
    config = load_config(overrides=list(QUICK))
    for name in ("CD", "DG"):
        row = one(verdict, "string tension", f"string {name[0]}-{name[1]}")
        pose = analyse_pose(config, model_sections(config), row.pose["CD"], row.pose["DG"])  # single-pose solve
        assert row.demand == pytest.approx(pose.string_forces[name], rel=1e-9)
        # FAA AC 43.13-1B table 7-3: 7x19 corrosion-resistant cable, 3/32 in, 920 lbf; per unit of
        # d^2 for the 1 mm string, times the 92.5 % of a pressed-sleeve termination
        assert row.capacity == pytest.approx(920 * 4.4482216 * (1.0 / (3 / 32 * 25.4)) ** 2 * 0.925, rel=2e-3)
    # the string's tension is largest where C-D is shortest and D-G longest (the grid's corner)
    cd = one(verdict, "string tension", "string C-D")
    lo, hi = config.design.linkage.range_of("CD")[0], config.design.linkage.range_of("DG")[1]
    corner = analyse_pose(config, model_sections(config), lo, hi).string_forces["CD"]
    assert cd.demand >= corner * (1 - 1e-9)


def test_pin_modes_against_the_part_loads_and_the_clevis_formulas():
    verdict = verdict_of()
    config = load_config(overrides=list(QUICK))
    P = config.design.parts
    shear = one(verdict, "pin shear", "PIP pin B")
    _, _, loads = frame_state(config, (shear.pose["CD"], shear.pose["DG"]))
    force = loads["intermediate"]["B"].magnitude  # what the pin exerts on the tongue: a second method
    assert shear.demand == pytest.approx(force / (2 * math.pi * P.pin_diameter**2 / 4), rel=1e-6)
    bending = one(verdict, "pin bending", "PIP pin B")
    b, a, g = P.tongue_width, P.cheek_thickness, P.axial_clearance
    moment = force * (b + 2 * a + 4 * g) / 8
    assert bending.demand == pytest.approx(32 * moment / (math.pi * P.pin_diameter**3), rel=1e-6)


def test_lug_tension_through_the_hole_by_hand_bth1():
    verdict = verdict_of()
    config = load_config(overrides=list(QUICK))
    P = config.design.parts
    row = one(verdict, "plate tension at hole", "PIP pin hole B of the intermediate")
    # ASME BTH-1 eq. 3-45..3-48 by hand: the tongue (parts.tongue_width, solid infill) around the pin
    # hole in the boss of diameter parts.height (a 48-gon: its flats at cos(pi/48) of the radius);
    # printed PLA in-layer strength 33 MPa for both Fu and Fy
    t, dh, dp, fu = P.tongue_width, P.pin_hole_diameter, P.pin_diameter, 33.0
    be = P.height / 2 * math.cos(math.pi / P.segments) - dh / 2
    beff = min(be, 4 * t, 0.6 * 1.0 * math.sqrt(dh / be) * be)
    cr = 1 - 0.275 * math.sqrt(1 - dp**2 / dh**2)
    assert row.capacity == pytest.approx(cr * fu * 2 * t * beff / 1.20, rel=1e-3)


def fos_map(verdict) -> dict:
    """(load case, mode, place without the hardware in brackets) -> FoS; a member-stress mode is one
    mode of its case wherever its governing station is (the lowest over every station)"""
    found = {(m.load_case, m.mode, "" if m.mode.startswith("member stress") else m.location.split(" (")[0]): m.fos
             for m in verdict.modes}
    assert len(found) == len(verdict.modes)
    return found


PRINTED_PART_MODES = {"member stress", "member stress x corner Kt", "member stress (lateral)", "hole peak (Kt)",
                      "plate tension at hole", "plate fracture beyond hole", "plate shear-out", "plate bearing"}
# the lateral case's member stress is against min(X, sqrt(3) S) (README "Load cases"), printed PLA's
# in-layer X 33 and interlayer shear S 16 MPa: X = 20 lowers it by 20 / min(33, sqrt(3) 16)
LATERAL_FACTOR = {"member stress (lateral)": min(20, math.sqrt(3) * 16) / min(33, math.sqrt(3) * 16)}


@pytest.mark.parametrize("override, lowered, factor", [
    ("material.in_layer_strength=20", PRINTED_PART_MODES, 20 / 33),  # the printed part's capacities alone
    ("loads.string_diameter=0.7", {"string tension"}, 0.6),  # ~0.49 x the string's capacity
    ("parts.pin_diameter=2.5", {"pin shear", "pin bending"}, 0.8),
])
def test_weakening_one_thing_lowers_exactly_its_modes(override, lowered, factor):
    base, weak = fos_map(verdict_of()), fos_map(verdict_of(override))
    assert set(weak) == set(base)
    assert {key[0] for key in base} == {"pinch", "grasp", "dorsal", "lateral"}  # each case's modes, per case
    for key, fos in base.items():
        if fos > 1e9 and weak[key] > 1e9:  # round-off alone (the MCP hole of the empty finger at its stops: the
            continue  # strings, loops and stops are internal, nothing reaches A)
        if key[1] in lowered:
            if math.isinf(fos):  # a mode that carries nothing (the dorsal case's slack strings) still does not
                assert math.isinf(weak[key]), key
            elif override.startswith("material."):
                expected = LATERAL_FACTOR.get(key[1], factor) if override == "material.in_layer_strength=20" \
                    else factor
                assert weak[key] == pytest.approx(fos * expected, rel=1e-9), key
            else:
                assert weak[key] < factor * fos, key
        elif key[1] in {"pin shear", "pin bending", "string tension"} or not override.startswith("parts."):
            # a thinner string stretches more, which moves the forces a little
            assert weak[key] == pytest.approx(fos, rel=0.03), key


def lowest(verdict, mode) -> float:
    return min(m.fos for m in verdict.modes if m.mode == mode)  # over every load case


@pytest.mark.parametrize("override, mode", [
    ("material.pin=PLA_filament", "pin bending"),
    ("loads.string_material=nylon_monofilament", "string tension"),
])
def test_one_weak_choice_fails_the_gate_naming_its_mode(override, mode):
    verdict = verdict_of(override)
    assert not verdict.passed and lowest(verdict, mode) < 2.0
    assert any(mode in reason for reason in verdict.reasons), verdict.reasons


def test_sparse_infill_fails_the_printed_parts_modes_only():
    sparse, base = verdict_of("print.infill_fraction=0.2"), verdict_of()
    assert not sparse.passed and sparse.governing.mode in PRINTED_PART_MODES
    for mode in ("pin shear", "pin bending", "string tension"):
        assert lowest(sparse, mode) == pytest.approx(lowest(base, mode), rel=0.03)
    for mode in ("member stress x corner Kt", "member stress (lateral)", "hole peak (Kt)", "plate tension at hole",
                 "plate bearing"):
        assert lowest(sparse, mode) < lowest(base, mode)


def test_fewer_perimeters_lower_the_member_stress_mode_of_sparse_parts():
    two = verdict_of("print.infill_fraction=0.2")
    one_loop = verdict_of("print.infill_fraction=0.2", "print.perimeters=1")
    member = [m for m in two.modes if m.mode.startswith("member")][0]
    weaker = [m for m in one_loop.modes if m.mode.startswith("member")][0]
    assert weaker.fos < member.fos


def test_the_papers_solid_bulk_criterion_stays_reproducible():
    solid = verdict_of("material.as_printed=false")
    members = [m for m in solid.modes if m.mode.startswith("member")]
    assert {m.load_case for m in members} == {"pinch", "grasp", "dorsal", "lateral"}
    assert all(m.capacity == 70.0 for m in members)  # Herath et al. (2018), section 6: PLA yield 70 MPa
    assert one(solid, "plate tension at hole", "PIP pin hole B of the intermediate").capacity > \
        one(verdict_of(), "plate tension at hole", "PIP pin hole B of the intermediate").capacity
