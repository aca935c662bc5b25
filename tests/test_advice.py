"""The verdict box, the same in every output, and what to change: the sensitivities against direct
re-runs of the gate and a closed form, the suggested change re-run (it passes, half of it fails), no
suggestion for a design with margin.

Cheap designs: the pinch case alone on a 7 x 7 grid, without the 3D study; the tongue 6 mm thick
(the default is 10) fails at the PIP pin hole B of the intermediate (FoS ~1.6 against 2)."""

from __future__ import annotations

import contextlib
import html
import io
import json
import math
import re

import pytest

from linkfinger.pipeline.advice import advise
from linkfinger.pipeline.advice.search import AIM
from linkfinger.pipeline.cli.main import main
from linkfinger.pipeline.config.loader import apply_override, load_config
from linkfinger.pipeline.verdict import MARGIN, evaluate

CHEAP = ['check.cases=["pinch"]', "fea.sweep_grid=7", "fea.solid_verification=false"]
FAILING = CHEAP + ["parts.tongue_width=6"]
# The failing design's two smallest changes are within a few % of each other (tongue 6 -> ~7.7 mm, 0.28
# of its value; X 33 -> ~41.9 MPa, 0.27): which one wins moves with the Kt's last digits, so the tests
# check the rule (the smallest relative change the full gate confirms) rather than pin the winner.
RAISES = {"parts.tongue_width": "raise parts.tongue_width from 6 to ",
          "material.in_layer_strength": "raise material.in_layer_strength from 33 (automatic) to "}


def _upper(needed: float, base: float) -> float:
    """The largest value the search may give for a parameter the FoS is proportional to (the
    strength): it stops with the fast FoS at most 3 x AIM above the target, then rounds the change
    up to two significant digits."""
    change = needed * (1.0 + 3 * AIM) - base
    return base + change + 10.0 ** (math.floor(math.log10(change)) - 1)


def _args(overrides):
    return [a for o in overrides for a in ("--set", o)]


@pytest.fixture(scope="module")
def failing(tmp_path_factory):
    """`linkfinger report` of the failing design: its stdout and the three files."""
    out = tmp_path_factory.mktemp("failing")
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        status = main(["report", "--out", str(out), *_args(FAILING)])
    doc = json.loads((out / "report.json").read_text())
    return {"status": status, "stdout": stdout.getvalue().splitlines(), "doc": doc,
            "md": (out / "report.md").read_text(), "html": (out / "report.html").read_text(),
            "config": load_config(overrides=FAILING), "advice": doc["verdict"]["advice"]}


def _html_box_text(page: str) -> str:
    box = re.search(r'<section class="verdict (\w+)".*?</section>', page, re.S).group(0)
    return html.unescape(re.sub(r"<[^>]+>", " ", box))


def test_the_verdict_box_is_the_same_in_stdout_markdown_html_and_json(failing):
    box = failing["doc"]["verdict"]["box"]
    assert failing["status"] == 1 and box["status"] == "FAIL" and not box["passed"]
    fos, governing = f"{box['fos']:.2f}", box["governing"]
    assert box["fos"] < 2.0 and governing["load_case"] == "pinch" and governing["mode"] == "hole peak (Kt)"
    change = box["change"]["text"]
    assert change.startswith(RAISES[failing["advice"]["suggestion"]["parameter"]])
    # stdout: the report's path, then the box's lines
    out = failing["stdout"]
    assert out[0].startswith("report written to ") and out[0].split()[3].endswith("report.html")
    assert out[1:] == failing["doc"]["verdict"]["lines"]
    assert out[1].startswith(f"FAIL: worst-case FoS {fos} (required 2) at ")
    assert f"governing: {governing['text']}" in out[1]
    assert f"what to change: {change}" in out
    # report.md opens with the box
    md = failing["md"].splitlines()
    assert md[0] == "# linkfinger report"
    assert md[2].startswith(f"> **FAIL: worst-case FoS {fos}, required 2**")
    opening = "\n".join(md[2:md.index("", 3)])
    assert f"**Governing mode:** {governing['where']}" in opening and f"**What to change:** {change}" in opening
    # report.html's verdict section
    text = _html_box_text(failing["html"])
    assert re.search(r'<section class="verdict fail"', failing["html"])
    for shown in ("FAIL", fos, governing["where"], change):
        assert shown in text, shown
    # the JSON's box is what the gate decides, computed afresh (the change aside: advice is not re-run here)
    fresh = json.loads(json.dumps(evaluate(failing["config"]).box()))
    for key in ("status", "fos", "min_fos", "governing", "worst_pose", "poses", "print_ready", "reasons"):
        assert fresh[key] == box[key], key


def test_the_suggested_change_passes_when_re_run_and_half_of_it_fails(failing):
    s = failing["advice"]["suggestion"]
    config = failing["config"]
    assert s["parameter"] in RAISES and s["from"] == {"parts.tongue_width": 6.0}.get(s["parameter"], 33.0)
    assert s["to"] > s["from"]
    assert s["fos_before"] == pytest.approx(failing["doc"]["verdict"]["fos"])
    rerun = evaluate(apply_override(config, s["parameter"], s["to"]))
    assert rerun.fos >= config.check.min_fos and rerun.passed
    assert rerun.fos == pytest.approx(s["fos_after"], rel=1e-9)  # the reported FoS is the re-run's
    assert f"FoS {s['fos_before']:.2f} -> {rerun.fos:.2f}" in s["text"]
    half = evaluate(apply_override(config, s["parameter"], 0.5 * (s["from"] + s["to"])))
    assert half.fos < config.check.min_fos and not half.passed


def _entry(advice, key):
    return next(e for e in advice["sensitivities"] if e["parameter"] == key)


def test_a_sensitivity_predicts_a_direct_re_run(failing):
    """dFoS/dp of the tongue width (fast gate, forward difference) against the full gate re-run at
    p + 5 % (more than the difference's own 2 % step)."""
    e = _entry(failing["advice"], "parts.tongue_width")
    base = failing["doc"]["verdict"]["fos"]
    dp = 0.05 * e["value"]
    direct = evaluate(apply_override(failing["config"], "parts.tongue_width", e["value"] + dp)).fos
    assert e["dfos_dp"] > 0 and e["unit"] == "mm"
    assert direct == pytest.approx(base + e["dfos_dp"] * dp, abs=0.02 * abs(e["dfos_dp"] * dp))


def test_the_strength_sensitivity_is_the_closed_form(failing):
    """The governing mode (the hole peak) is a stress against the in-layer strength X (printed flat),
    so FoS = X / sigma and dFoS/dX = FoS / X; the bulk table's values and (solid infill) the wall
    bands move nothing."""
    advice = failing["advice"]
    e = _entry(advice, "material.in_layer_strength")
    assert e["automatic"] and e["value"] == 33.0  # PLA's table value
    assert e["dfos_dp"] == pytest.approx(advice["base_fos"] / 33.0, rel=1e-6)
    for key in ("material.yield_strength", "material.uts", "print.perimeters", "print.solid_layers"):
        assert _entry(advice, key)["dfos_dp"] == 0.0, key  # bulk values, and bands of solid infill
    # FoS proportional to X: X needed = 33 x 2 / FoS, rounded up to two digits of the change
    needed = 33.0 * 2.0 / advice["base_fos"]
    value = _entry(advice, "material.in_layer_strength")["estimate"]["value"]
    assert needed <= value <= _upper(needed, 33.0)


def test_the_suggestion_is_the_smallest_confirmed_change(failing):
    """Both the geometry (the tongue) and the material (X) pass when raised; the suggestion is the
    one with the smaller change relative to its value, the other an alternative, each confirmed by
    a full re-run."""
    advice = failing["advice"]
    confirmed = [advice["suggestion"], *advice["alternatives"]]
    assert {c["parameter"] for c in confirmed} >= set(RAISES)
    relative = [abs(c["to"] - c["from"]) / c["from"] for c in confirmed]
    assert relative[0] == min(relative)
    for c in confirmed:
        assert c["verified"] and c["fos_after"] >= failing["config"].check.min_fos


def test_a_design_with_margin_gets_no_suggestion(capsys):
    verdict = evaluate(load_config(overrides=CHEAP))
    assert verdict.fos >= MARGIN * verdict.min_fos and not verdict.marginal
    assert advise(load_config(overrides=CHEAP), verdict) is None
    change = verdict.box()["change"]
    assert not change["needed"] and change["suggestion"] is None and change["text"].startswith("no change needed")
    assert main(["check", *_args(CHEAP), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["advice"] is None and data["box"]["change"]["text"] == change["text"]


def test_check_no_advice_gives_the_verdict_alone(failing, capsys):
    assert main(["check", "--json", "--no-advice", *_args(FAILING)]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["advice"] is None and data["box"]["change"]["needed"] and data["box"]["change"]["suggestion"] is None
    assert data["box"]["change"]["text"].startswith("not looked for here")
    assert data["fos"] == pytest.approx(failing["doc"]["verdict"]["fos"], rel=1e-12)


def test_a_marginal_design_is_told_how_to_get_the_margin_back():
    """Passing at 2.71 against 2.6 (less than 1.1 x): the target is 1.1 x 2.6 = 2.86; through the
    strength alone (FoS proportional to it) the change is closed-form."""
    config = load_config(overrides=CHEAP + ["check.min_fos=2.6"])
    verdict = evaluate(config)
    assert verdict.passed and verdict.marginal
    advice = advise(config, verdict, keys=("material.in_layer_strength",))
    s = advice["suggestion"]
    assert advice["target_fos"] == pytest.approx(MARGIN * 2.6)
    needed = 33.0 * advice["target_fos"] / verdict.fos
    assert needed <= s["to"] <= _upper(needed, 33.0)
    assert s["fos_after"] >= advice["target_fos"]
    assert s["fos_after"] == pytest.approx(verdict.fos * s["to"] / 33.0, rel=1e-6)
    boxed = verdict.with_advice(advice).box()
    assert boxed["passed"] and boxed["change"]["needed"] and boxed["change"]["text"] == s["text"]


def test_a_design_far_from_its_target_is_not_searched():
    """2.71 against 12: more than the 4 x one parameter within a factor 2 of its value gives."""
    config = load_config(overrides=CHEAP + ["check.min_fos=12"])
    verdict = evaluate(config)
    advice = advise(config, verdict)
    assert advice["suggestion"] is None and advice["sensitivities"] == [] and advice["fast_gate"] is None
    assert f"would have to rise {12 / verdict.fos:.3g} x to 12" in advice["text"]
    assert verdict.with_advice(advice).lines[-1] == f"what to change: {advice['text']}"


def test_a_design_with_a_zero_fos_is_told_why_nothing_is_searched():
    """Without its joint stops the finger carries the dorsal load on nothing (FoS 0, the joint stop mode):
    no parameter's value raises a zero capacity, and the advice says so instead of dividing by it."""
    config = load_config(overrides=[*CHEAP[1:], "check.cases=[\"dorsal\"]", "fea.joint_stops=false"])
    verdict = evaluate(config)
    assert verdict.fos == 0.0 and verdict.governing.mode == "joint stop"
    advice = advise(config, verdict)
    assert advice["suggestion"] is None and advice["sensitivities"] == []
    assert advice["text"].startswith("FoS 0 (joint stop at ") and "fea.joint_stops = false" in advice["text"]
    box = verdict.with_advice(advice).box()
    assert box["status"] == "FAIL" and box["change"]["text"] == advice["text"]
