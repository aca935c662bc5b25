"""The analysis commands end to end: cad, fea, check, converge, frame."""

import json
from pathlib import Path

import pytest
import trimesh

from linkfinger.pipeline.cli.main import main

CONFIGS = Path(__file__).parent / "configs"


def run_json(capsys, *args):
    code = main([*args, "--json"])
    return code, json.loads(capsys.readouterr().out)


def test_cad_writes_reloadable_parts_and_a_passing_table(tmp_path, capsys):
    code, data = run_json(capsys, "cad", "--out", str(tmp_path), "--pose", "35,36")
    assert code == 0 and data["passed"]
    for part in ("proximal", "intermediate", "distal"):
        mesh = trimesh.load(tmp_path / f"{part}.stl")
        assert mesh.is_watertight and mesh.volume > 0
        checks = data["parts"][part]["checks"]
        assert checks["passed"]
    for name in ("parts.3mf", "assembly.stl"):
        assert (tmp_path / name).stat().st_size > 1000
    assert not list(tmp_path.glob("*.tmp"))


def test_cad_pose_outside_the_stroke_is_bad_input(tmp_path, capsys):
    assert main(["cad", "--out", str(tmp_path), "--pose", "30,36"]) == 2
    assert "CD = 30" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_fea_json_reports_the_load_case(capsys):
    code, data = run_json(capsys, "fea", "--sweep", "5", "--pose", "40,40")
    assert code == 0
    assert data["load_case"]["tip_N"] == 20.0 and data["load_case"]["material"] == "PLA"
    pose = data["pose"]
    assert pose["string_forces_N"]["CD"] == pytest.approx(140.0 + pose["spring_forces_N"]["EF"], rel=1e-9)
    # the allowable of PLA printed flat: 33 MPa in the layers (Materiale Plastice 11509)
    assert pose["fos"] == pytest.approx(33.0 / pose["max_von_mises_MPa"])
    assert data["load_case"]["allowable_MPa"] == 33.0 and data["load_case"]["as_printed"] is True
    assert data["sweep"]["worst_fos"] >= 2.0 and len(data["sweep"]["grid"]) == 25


def test_check_passes_the_default_design(capsys):
    assert main(["check"]) == 0
    assert capsys.readouterr().out.startswith("PASS")


def test_check_fails_thinner_phalanges_and_says_why(capsys):
    assert main(["check", "--no-advice", "--config", str(CONFIGS / "thin_phalanges.toml")]) == 1
    out = capsys.readouterr().out
    assert "FoS" in out and "< check.min_fos 2" in out and "lug root" in out


def test_check_min_fos_option(capsys):
    code, data = run_json(capsys, "check", "--min-fos", "50")
    assert code == 1 and not data["passed"] and data["min_fos"] == 50.0
    assert any("check.min_fos 50" in r for r in data["reasons"])


def test_converge_json(capsys):
    code, data = run_json(capsys, "converge", "--levels", "3", "--pose", "36,36")
    assert code == 0
    quantities = data["frame"]["quantities"]
    assert set(quantities) == {"tip deflection", "max von Mises", "FoS"}
    assert len(quantities["FoS"]["values"]) == 3


def test_frame_cantilever_matches_closed_form(tmp_path, capsys):
    model = tmp_path / "cantilever.toml"
    model.write_text(
        '[[material]]\nname = "steel"\nE = 200000.0\nnu = 0.3\n'
        '[[section]]\nname = "s"\nA = 100.0\nI = 833.0\ndepth = 10.0\n'
        '[[node]]\nname = "A"\nx = 0.0\ny = 0.0\nfix = ["x", "y", "rz"]\n'
        '[[node]]\nname = "B"\nx = 100.0\ny = 0.0\n'
        '[[element]]\nname = "AB"\nkind = "beam"\nnodes = ["A", "B"]\nsection = "s"\nmaterial = "steel"\n'
        'theory = "euler"\n'
        '[[load]]\nnode = "B"\nfy = -100.0\n'
    )
    code, data = run_json(capsys, "frame", str(model))
    assert code == 0
    assert data["nodes"]["B"]["uy"] == pytest.approx(-100 * 100**3 / (3 * 200000 * 833.0), rel=1e-12)
    assert data["supports"]["A"]["mz"] == pytest.approx(100 * 100, rel=1e-12)
    assert data["elements"]["AB"]["max_von_mises"] == pytest.approx(100 * 100 * 5 / 833.0, rel=1e-9)


def test_frame_mechanism_is_bad_input(tmp_path, capsys):
    model = tmp_path / "mechanism.toml"
    model.write_text(
        '[[material]]\nname = "m"\nE = 1000.0\n[[section]]\nname = "s"\nA = 1.0\nI = 1.0\ndepth = 2.0\n'
        '[[node]]\nname = "A"\nx = 0.0\ny = 0.0\nfix = ["x", "y"]\n'
        '[[node]]\nname = "B"\nx = 10.0\ny = 0.0\n'
        '[[element]]\nname = "AB"\nkind = "beam"\nnodes = ["A", "B"]\nsection = "s"\nmaterial = "m"\n'
        '[[load]]\nnode = "B"\nfy = -1.0\n'
    )
    assert main(["frame", str(model)]) == 2
    err = capsys.readouterr().err
    assert "mechanism" in err and len(err.strip().splitlines()) == 1


def test_unloaded_finger_has_no_finite_safety_factor_and_valid_json(capsys):
    """No tip load, pretension, preload or loop stiffness (a flexed loop pulls): no stress, FoS
    infinite -> null in JSON (JSON has no inf)."""
    unloaded = ["--set", "loads.tip_N=0", "--set", "loads.string_N=0", "--set", "loads.rubber_N=0",
                "--set", "loads.rubber_stiffness=0"]
    code, data = run_json(capsys, "fea", "--sweep", "3", *unloaded)
    assert code == 0
    assert data["pose"]["max_von_mises_MPa"] == pytest.approx(0.0, abs=1e-9)
    assert data["pose"]["fos"] is None and data["sweep"]["worst_fos"] is None
