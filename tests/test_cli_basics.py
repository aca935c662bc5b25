"""The `linkfinger` command line: exit codes, one-line errors, JSON and figures."""

import json
import subprocess

import pytest

from linkfinger.pipeline.cli.main import main


def run(*args):
    """Run the installed console script in a new process: what a user gets."""
    return subprocess.run(["linkfinger", *args], capture_output=True, text=True, timeout=120)


def test_kinematics_json_single_pose(capsys):
    assert main(["kinematics", "--cd", "33", "--dg", "33", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    (pose,) = data["poses"]
    assert pose["pip_deg"] == pytest.approx(134.5, abs=0.05)
    assert pose["dip_deg"] == pytest.approx(134.5, abs=0.05)
    assert set(pose["points"]) >= {"D", "G", "K"}
    assert data["range"] == {"CD": [33.0, 40.0], "DG": [33.0, 40.0]}
    assert data["mobility"]["simplified"]["F"] == 2


def test_kinematics_table_and_figures(tmp_path, capsys):
    assert main(["kinematics", "--out", str(tmp_path), "--poses", "5"]) == 0
    out = capsys.readouterr().out
    assert "PIP deg" in out and "180.00" in out and "134.47" in out
    for name in ("kinematics_coordinates.png", "kinematics_trajectories.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


@pytest.mark.parametrize(
    "args, field",
    [
        (["kinematics", "--cd", "45", "--dg", "35"], "CD = 45"),
        (["kinematics", "--cd", "35", "--dg", "nan"], "DG = nan"),
        (["kinematics", "--set", "linkage.BH=-4"], "linkage.BH = -4"),
        (["kinematics", "--set", "linkage.BHH=4"], "linkage.BHH"),
        (["kinematics", "--cd", "35"], "--cd and --dg"),
        (["kinematics", "--cd", "abc", "--dg", "35"], "--cd"),
        (["kinematics", "--config", "/nonexistent/x.toml"], "no such file"),
        (["nosuchcommand"], "invalid choice"),
    ],
)
def test_bad_input_exit_2_one_line(args, field, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert field in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_console_script_bad_toml_key(tmp_path):
    path = tmp_path / "d.toml"
    path.write_text("[linkage]\nAC = 10\nBFF = 3\n")
    result = run("kinematics", "--config", str(path))
    assert result.returncode == 2
    assert "linkage.BFF" in result.stderr and "did you mean 'BF'" in result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""


def test_init_writes_a_loadable_file(tmp_path, capsys):
    path = tmp_path / "linkfinger.toml"
    assert main(["init", str(path)]) == 0
    assert main(["kinematics", "--config", str(path), "--json", "--cd", "40", "--dg", "40"]) == 0
    assert main(["init", str(path)]) == 2  # never overwrites silently
    assert main(["init", str(path), "--force"]) == 0


def test_report_writes_markdown_json_and_figures(tmp_path, capsys):
    assert main(["report", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "report.json").read_text())
    assert doc["sections"]["kinematics"]["poses"][0]["pip_deg"] == pytest.approx(180.0)
    md = (tmp_path / "report.md").read_text()
    assert "## Kinematics" in md
    # the verdict, as check decides it, in the JSON, the Markdown and on stdout
    verdict = doc["verdict"]
    assert verdict["passed"] and verdict["lines"][0].startswith("PASS: worst-case FoS")
    box = verdict["box"]
    assert md.splitlines()[2] == f"> **PASS: worst-case FoS {box['fos']:.2f}, required {box['min_fos']:g}** " \
        f"({box['ratio']:.2f} x the limit)"
    assert f"> - **What to change:** {box['change']['text']}" in md and box["change"]["text"].startswith("no change")
    assert verdict["lines"][-1] == f"what to change: {box['change']['text']}"
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"report written to {tmp_path / 'report.html'} (also report.md and report.json)"
    assert out[1:] == verdict["lines"]
    for line in md.splitlines():
        if line.startswith("!["):
            assert (tmp_path / line.split("(")[1].rstrip(")")).exists()
    assert not list(tmp_path.rglob("*.tmp"))


def test_a_report_that_fails_midway_leaves_nothing_behind(tmp_path, capsys, monkeypatch):
    """The parts are written before the pictures are drawn: a failure there must not leave them."""
    from linkfinger.pipeline.errors import AnalysisError
    from linkfinger.pipeline.report import document

    def broken(config):
        raise AnalysisError("pictures could not be drawn")

    monkeypatch.setattr(document, "pictures_section", broken)
    out = tmp_path / "report"
    assert main(["report", "--out", str(out), "--set", "fea.solid_verification=false"]) == 2
    assert "pictures could not be drawn" in capsys.readouterr().err
    assert list(out.rglob("*")) == []


def test_report_into_unwritable_location(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["report", "--out", str(blocker / "sub")]) == 2
    assert "--out" in capsys.readouterr().err


def test_version_names_the_installed_package(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"linkfinger {version('linkfinger')}"


def test_usage_errors_name_the_subcommand_once(capsys):
    assert main(["kinematics", "--cd", "36"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("linkfinger: error: kinematics: --cd and --dg go together") and err.count("linkfinger") == 1
