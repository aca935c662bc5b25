"""TOML frame format: the documented example solves to closed-form numbers; bad files are
refused with messages that name the problem."""

import json
import re

import pytest

import linkfinger.fea.frame_toml as frame_toml
from linkfinger.fea import FrameInputError
from linkfinger.fea.frame_toml import load_frame, loads_frame, result_to_dict
from linkfinger.fea.solver import solve


def docstring_example() -> str:
    lines = frame_toml.__doc__.split("::", 1)[1].split("\n")
    body = [line[4:] for line in lines if line.startswith("    ") or not line.strip()]
    return "\n".join(body).split("Unknown keys")[0]


def test_documented_example_matches_closed_form(tmp_path):
    """Cantilever AB released at B; the cord B-C is pushed, so it goes slack; spring A-C joins
    two supports and carries exactly its preload."""
    path = tmp_path / "frame.toml"
    path.write_text(docstring_example())
    definition = load_frame(path)
    result = solve(definition.frame)
    E, I, L, a = 3500.0, 640.0, 60.0, 30.0
    tip = -(10.0 * L**3 / (3 * E * I) + 5.0 * a**2 * (3 * L - a) / (6 * E * I))
    assert result.displacement("B").uy == pytest.approx(tip, rel=1e-9)
    assert result.slack_strings == ["cord"]
    spring = 2.0 / (60.0**2 + 40.0**2) ** 0.5      # the preloaded spring pulls A towards C
    assert result.reaction("A").fy == pytest.approx(15.0 + 40.0 * spring, rel=1e-9)
    assert result.reaction("A").fx == pytest.approx(-60.0 * spring, rel=1e-9)
    assert result.reaction("A").mz == pytest.approx(10.0 * L + 5.0 * a, rel=1e-9)
    assert result.spring_forces["k1"] == pytest.approx(2.0, rel=1e-12)
    assert definition.materials["PLA"].yield_strength == 50.0
    assert "tee" in definition.sections

    out = result_to_dict(result, von_mises=lambda name: 1.5 if name == "AB" else None)
    json.dumps(out)
    assert out["nodes"]["B"]["uy"] == pytest.approx(tip, rel=1e-9)
    assert set(out["supports"]) == {"A", "C"}
    assert out["elements"]["AB"]["M_start"] == pytest.approx(-(10.0 * L + 5.0 * a), rel=1e-9)
    assert out["elements"]["AB"]["max_von_mises"] == 1.5 and out["elements"]["k1"]["kind"] == "spring"
    assert out["strings"]["cord"] == {"force": 0.0, "slack": True}
    assert out["iterations"] == 2 and out["equilibrium"]["relative"] < 1e-12


def test_polygon_section_cantilever():
    sections = pytest.importorskip("linkfinger.fea.sections")
    if not hasattr(sections, "polygon_section"):
        pytest.skip("fea.sections.polygon_section not available")
    text = """
    [[material]]
    name = "m"
    E = 2000.0
    nu = 0.25
    [[section]]
    name = "rect"
    polygon = [[0, 0], [8, 0], [8, 10], [0, 10]]
    [[node]]
    name = "A"
    x = 0
    y = 0
    fix = ["x", "y", "rz"]
    [[node]]
    name = "B"
    x = 0
    y = 50
    [[element]]
    name = "AB"
    kind = "beam"
    nodes = ["A", "B"]
    section = "rect"
    material = "m"
    [[load]]
    node = "B"
    fx = 7.0
    """
    result = solve(loads_frame(text).frame)
    b, h, E, G, L, P = 8.0, 10.0, 2000.0, 2000.0 / 2.5, 50.0, 7.0
    expected = P * L**3 / (3 * E * b * h**3 / 12) + P * L / (5 / 6 * G * b * h)
    assert result.displacement("B").ux == pytest.approx(expected, rel=1e-9)


BASE = """
[[material]]
name = "m"
E = 1000.0
[[section]]
name = "s"
A = 10.0
I = 8.0
depth = 3.0
[[node]]
name = "A"
x = 0
y = 0
fix = ["x", "y", "rz"]
[[node]]
name = "B"
x = 10
y = 0
"""
BEAM = """
[[element]]
name = "AB"
kind = "beam"
nodes = ["A", "B"]
section = "s"
material = "m"
"""


@pytest.mark.parametrize("extra, message", [
    ("[[nodes]]\nname = 'C'\n", "unknown key 'nodes'; did you mean 'node'?"),
    (BEAM.replace('section = "s"', 'sectoin = "s"'), "unknown key 'sectoin'; did you mean 'section'?"),
    (BEAM.replace('kind = "beam"', 'kind = "bem"'), "kind = 'bem' is not an element kind; did you mean 'beam'?"),
    (BEAM + "pretension = 3.0\n", "unknown key 'pretension'"),
    (BEAM.replace('section = "s"', 'section = "nope"'), "unknown section 'nope' (known: s)"),
    (BEAM.replace('material = "m"', 'material = "steel"'), "unknown material 'steel' (known: m)"),
    (BEAM.replace('["A", "B"]', '["A", "Q"]'), "unknown node 'Q'"),
    (BEAM + "[[load]]\nnode = 'B'\nfyy = 3.0\n", "unknown key 'fyy'; did you mean 'fy'?"),
    (BEAM + "[[load]]\nnode = 'B'\nelement = 'AB'\n", "exactly one of 'node' or 'element'"),
    (BEAM + "[[load]]\nelement = 'AB'\nat = 11.0\nfy = 1.0\n", "at = 11 of load on 'AB' must be in [0, 10]"),
    (BEAM + "[[load]]\nnode = 'B'\nfy = 'ten'\n", "fy = 'ten' must be a finite number"),
    (BEAM.replace('nodes = ["A", "B"]', 'nodes = ["A", "B"]\nrelease = ["middle"]'), "release 'middle'"),
    ("[model]\ntheory = 'bernoulli'\n", "theory = 'bernoulli'"),
    ("x = = 3", "does not parse"),
])
def test_bad_files_are_refused_with_a_named_reason(extra, message):
    with pytest.raises(FrameInputError, match=re.escape(message)):
        loads_frame(BASE + extra)


def test_bad_material_value_is_named():
    with pytest.raises(FrameInputError, match=re.escape("[[material]] #1 ('m'): E = -1000.0 must be > 0")):
        loads_frame(BASE.replace("E = 1000.0", "E = -1000.0") + BEAM)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(FrameInputError, match="cannot read frame TOML"):
        load_frame(tmp_path / "absent.toml")
