"""The sweep covers every reachable pose: the whole (CD, DG) stroke box, refined at its minimum.

Independent checks: a dense brute-force grid (the true minimum to grid resolution) and single-pose
analyses at random poses of the box (what `fea --pose` gives)."""

import json

import numpy as np
import pytest

from linkfinger.cad import kinematics
from linkfinger.pipeline.cli.main import main
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.finger.load_case import analyse_pose
from linkfinger.pipeline.finger.sweep import model_sections, sweep

# default; a heavier tip load; a geometry change whose worst pose is on an edge, not a corner
CASES = [[], ["loads.tip_N=24"], ["linkage.GH=14"], ["loads.tip_angle=-120"]]


@pytest.fixture(scope="module", params=CASES, ids=lambda ov: ",".join(ov) or "default")
def case(request):
    config = load_config(overrides=request.param)
    sections = model_sections(config)
    return config, sections, sweep(config, sections)


def test_worst_pose_is_the_minimum_of_a_dense_grid_to_0_1_percent(case):
    config, sections, result = case
    dense = sweep(config, sections, 101)  # 10^4 poses
    brute = min(p.fos for p in dense.grid)
    assert result.worst.fos <= brute * (1 + 1e-3)
    # and it is a real pose's FoS, recomputed alone (so never below the true minimum)
    alone = analyse_pose(config, sections, result.worst.CD, result.worst.DG)
    assert alone.fos == pytest.approx(result.worst.fos, rel=1e-9)


def test_no_pose_inside_the_stroke_box_is_below_the_sweep(case):
    config, sections, result = case
    (cd_lo, cd_hi), (dg_lo, dg_hi) = (config.design.linkage.range_of(n) for n in ("CD", "DG"))
    rng = np.random.default_rng(11)
    for cd, dg in zip(rng.uniform(cd_lo, cd_hi, 12), rng.uniform(dg_lo, dg_hi, 12)):
        assert analyse_pose(config, sections, cd, dg).fos >= result.worst.fos * (1 - 1e-9)


def test_the_grid_covers_the_box_with_the_kinematic_angles(case):
    config, _, result = case
    linkage = config.design.linkage
    n = config.fea.sweep_grid
    assert result.shape == (n, n) and len(result.grid) == n * n
    cds = sorted({p.CD for p in result.grid})
    dgs = sorted({p.DG for p in result.grid})
    assert (cds[0], cds[-1]) == pytest.approx(linkage.range_of("CD"))
    assert (dgs[0], dgs[-1]) == pytest.approx(linkage.range_of("DG"))
    p = result.grid[3 * n + 17]  # CD-major
    assert (p.CD, p.DG) == pytest.approx((cds[3], dgs[17]))
    assert p.pip_deg == pytest.approx(kinematics.pose(linkage, p.CD, p.DG).pip_deg, rel=1e-12)
    assert p.dip_deg == pytest.approx(kinematics.pose(linkage, p.CD, p.DG).dip_deg, rel=1e-12)


def test_default_worst_case_is_off_the_coupled_path():
    """Both strings pulled together (CD = DG) miss the worst pose: one phalanx stopped, the other closing."""
    config = load_config()
    result = sweep(config, model_sections(config))
    n = result.shape[0]
    diagonal = min(result.grid[i * n + i].fos for i in range(n))
    assert abs(result.worst.CD - result.worst.DG) > 1.0
    assert result.worst.fos < 0.9 * diagonal


def _run(capsys, *argv):
    code = main(list(argv))
    return code, capsys.readouterr()


def test_check_fails_on_an_off_diagonal_pose_the_coupled_path_passes(capsys):
    """30 N at the tip: the worst pose (one joint flexed, the other straight) is below FoS 2 while every
    pose with CD = DG is above it; the gate names the pose as (CD, DG, PIP, DIP). The pinch case alone:
    the lateral case's worst pose (its force 0.76 x tip_N, out of the plane) is another question."""
    heavy = ["--set", "loads.tip_N=30", "--set", 'check.cases=["pinch"]']
    no_advice = ["--no-advice"]  # what to change is tests/test_advice.py's
    code, out = _run(capsys, "check", "--json", *no_advice, *heavy)
    verdict = json.loads(out.out)
    assert code == 1 and not verdict["passed"] and verdict["fos"] < 2.0
    pose = verdict["worst_pose"]
    assert set(pose) == {"CD", "DG", "pip_deg", "dip_deg"} and abs(pose["CD"] - pose["DG"]) > 1.0
    config = load_config(overrides=["loads.tip_N=30"])
    sections = model_sections(config)
    path = kinematics.coupled_path(config.design.linkage, 15)
    assert min(analyse_pose(config, sections, cd, dg).fos for cd, dg in path) > 2.0
    # the gate's FoS is never above the FoS `fea --pose` gives at that pose (its beam stress alone)
    code, out = _run(capsys, "fea", "--json", "--pose", f"{pose['CD']!r},{pose['DG']!r}", *heavy)
    assert verdict["fos"] <= json.loads(out.out)["pose"]["fos"] * (1 + 1e-12)
    code, out = _run(capsys, "check", *no_advice, *heavy)
    assert f"CD {pose['CD']:.2f}, DG {pose['DG']:.2f} mm (PIP {pose['pip_deg']:.1f}°" in out.out


def test_fea_json_gives_the_grid(capsys):
    code, out = _run(capsys, "fea", "--json", "--sweep", "4")
    data = json.loads(out.out)["sweep"]
    assert data["grid_shape"] == [4, 4] and len(data["grid"]) == 16
    assert {"CD", "DG", "pip_deg", "dip_deg", "fos", "max_von_mises_MPa", "member"} <= set(data["grid"][0])
    assert data["worst_fos"] <= min(p["fos"] for p in data["grid"] + data["refined"]) * (1 + 1e-12)
