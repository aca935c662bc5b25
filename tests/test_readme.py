"""The README stays true: every config key is documented, and the set-up commands are the ones CI runs."""

import re
from pathlib import Path

from linkfinger.cad.params import parameter_fields
from linkfinger.pipeline.cli.main import build_parser
from linkfinger.pipeline.config.loader import sections

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_every_config_key_is_documented_in_its_section():
    for name, obj in sections().items():
        start = README.index(f"### `[{name}]`")
        end = README.find("### ", start + 4)
        body = README[start:end]
        for f in parameter_fields(obj):
            assert f"`{f.name}`" in body, f"{name}.{f.name} missing from README"


def test_every_command_is_documented():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for command in sub.choices:
        assert re.search(rf"^linkfinger {command}\b", README, re.M), command


def _setup_commands() -> list[str]:
    setup = README[README.index("## Set-up"):README.index("\n## ", README.index("## Set-up") + 5)]
    return re.findall(r"```sh\n(.+?)\n```", setup)


def test_setup_commands_are_what_ci_runs():
    commands = _setup_commands()
    assert commands == ["pip install . && linkfinger report --out build", "pip install '.[test]' && pytest"]
    ci = (ROOT / ".ci" / "run").read_text()
    lines = [line.strip() for line in ci.splitlines()]
    for command in commands:
        steps = command.split(" && ")
        # each step on a line of its own, in order, right after a fresh virtual environment
        start = lines.index(steps[0])
        assert lines[start:start + len(steps)] == steps, command
        assert lines[start - 1].startswith("fresh_venv "), command
    assert "python3 -m venv" in ci and "linkfinger check" in lines and "ruff check ." in lines
