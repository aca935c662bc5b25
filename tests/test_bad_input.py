"""Every bad input gives the README's promise: exit 2 (or 1 for a failed check), one line on
stderr naming the field, its value and what is allowed, no traceback, no partial output.

The cases live in tests/bad_inputs/cases.toml (a corpus: the TOML files and frame models next to
it). Each runs in-process through ``pipeline.cli.main`` (fast); the ones marked
``subprocess = true`` also run through the installed console script, which is what a user gets.
"""

from __future__ import annotations

import collections
import os
import subprocess
import tomllib
from pathlib import Path

import pytest

from linkfinger.pipeline.cli.main import main

CORPUS = Path(__file__).parent / "bad_inputs"
CASES = tomllib.loads((CORPUS / "cases.toml").read_text())["case"]


def _case_id(case) -> str:
    return " ".join(case["args"]).replace(str(CORPUS), "")[:70] or "(no arguments)"


def _expand(case, tmp_path: Path) -> tuple[list[str], Path | None]:
    """The case's argv with placeholders filled in, and its --out directory (if it has one)."""
    out = tmp_path / "out"
    fifo = tmp_path / "config.fifo"
    if any("{fifo}" in a for a in case["args"]):
        os.mkfifo(fifo)
    places = {"{dir}": str(CORPUS), "{out}": str(out), "{tmp}": str(tmp_path), "{fifo}": str(fifo)}
    argv = []
    for arg in case["args"]:
        for key, value in places.items():
            arg = arg.replace(key, value)
        argv.append(arg)
    return argv, out if any("{out}" in a for a in case["args"]) else None


def _check_outcome(case, code: int, out: str, err: str, out_dir: Path | None) -> None:
    assert code == case["exit"], f"exit {code}, expected {case['exit']}; stderr: {err!r}"
    assert "Traceback" not in err and "Traceback" not in out
    if case["exit"] == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1, f"expected one stderr line, got {lines!r}"
        assert lines[0].startswith("linkfinger: error: ")
        for text in case["stderr"]:
            assert text in lines[0], f"{text!r} not in {lines[0]!r}"
    else:
        for text in case["stdout"]:
            assert text in out, f"{text!r} not in stdout"
    if out_dir is not None and out_dir.exists():
        files = [p for p in out_dir.rglob("*") if p.is_file()]
        assert not [p for p in files if p.name.endswith(".tmp")], "a temporary file was left behind"
        if case["exit"] == 2:
            assert files == [], f"bad input left output behind: {files}"


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_bad_input_in_process(case, tmp_path, capsys):
    argv, out_dir = _expand(case, tmp_path)
    code = main(argv)
    captured = capsys.readouterr()
    _check_outcome(case, code, captured.out, captured.err, out_dir)


@pytest.mark.parametrize("case", [c for c in CASES if c.get("subprocess")], ids=_case_id)
def test_bad_input_console_script(case, tmp_path):
    argv, out_dir = _expand(case, tmp_path)
    result = subprocess.run(["linkfinger", *argv], capture_output=True, text=True, timeout=120)
    _check_outcome(case, result.returncode, result.stdout, result.stderr, out_dir)
    if case["exit"] == 2:
        assert result.stdout == ""


def test_corpus_covers_every_class():
    by_class = collections.Counter(case["class"] for case in CASES)
    assert len(CASES) >= 40
    assert set(by_class) == {
        "bad length", "outside range or stroke", "wall or hole too small", "build volume", "frame model",
        "slack strings", "unknown name", "wrong type", "unreadable config", "unwritable output", "usage",
    }
    assert sum(c.get("subprocess", False) for c in CASES) >= 5
    # every file in the corpus is used by some case, and every case's file exists
    used = {Path(a.replace("{dir}/", "")).parts[0] for c in CASES for a in c["args"] if a.startswith("{dir}/")}
    present = {p.name for p in CORPUS.iterdir() if p.name != "cases.toml"}
    assert present <= used, f"unused corpus files: {sorted(present - used)}"
    assert used - present == {"does_not_exist.toml"}
