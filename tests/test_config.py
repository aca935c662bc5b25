"""The TOML design file, --set overrides and the default file written by `linkfinger init`."""

import dataclasses
import tomllib

import pytest

from linkfinger.cad.design import Linkage
from linkfinger.cad.params import ParameterError
from linkfinger.pipeline.config.loader import (
    Config,
    ConfigError,
    default_toml,
    differences,
    load_config,
    parameters_hash,
    parse_override,
    to_mapping,
)


def write(tmp_path, text, name="design.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_defaults_are_the_papers_table2():
    linkage = load_config().design.linkage
    assert (linkage.AB, linkage.BH, linkage.HJ, linkage.JK, linkage.LJ) == (40, 40, 30, 9, 9)
    assert all(getattr(linkage, k) == 10 for k in ("AC", "AE", "BD", "BF", "GH", "HI"))
    assert linkage.range_of("CD") == (33.0, 40.0) and linkage.range_of("DG") == (33.0, 40.0)


def test_stroke_follows_the_geometry(tmp_path):
    # a longer proximal bone keeps the paper's 7 mm stroke from the new straight length
    linkage = load_config(overrides=["linkage.AB=42"]).design.linkage
    assert linkage.range_of("CD") == pytest.approx((35.0, 42.0))
    assert linkage.range_of("DG") == (33.0, 40.0)
    with pytest.raises(ParameterError, match="linkage.stroke = 12 mm: must be <= 8.769"):
        load_config(overrides=["linkage.stroke=12"])


def test_file_overrides_a_subset(tmp_path):
    config = load_config(write(tmp_path, "[linkage]\nAB = 42\nHJ = 28.5\nCD_max = 41\n"))
    assert config.design.linkage.AB == 42.0 and isinstance(config.design.linkage.AB, float)
    assert config.design.linkage.HJ == 28.5
    assert config.design.linkage.BH == 40.0
    assert set(differences(config)) == {"linkage.AB", "linkage.HJ", "linkage.CD_max"}
    assert config.design.linkage.range_of("CD") == (34.0, 41.0)


def test_set_overrides_after_file(tmp_path):
    config = load_config(write(tmp_path, "[linkage]\nAB = 42\n"), ["linkage.AB=44", "linkage.BH=39"])
    assert (config.design.linkage.AB, config.design.linkage.BH) == (44.0, 39.0)


@pytest.mark.parametrize(
    "text, message",
    [
        ("[linkage]\nABB = 40\n", r"unknown key linkage.ABB \(did you mean 'AB'\?\)"),
        ("[linkag]\nAB = 40\n", r"unknown section \[linkag\] \(did you mean 'linkage'\?\)"),
        ("[linkage]\ncd_max = 40\n", r"did you mean 'CD_max'"),
        ("[linkage]\nAB = -3\n", r"linkage.AB = -3 mm: must be a finite number > 0"),
        ("[linkage]\nAB = 0\n", r"linkage.AB = 0 mm"),
        ("[linkage]\nAB = nan\n", r"linkage.AB = nan"),
        ("[linkage]\nAB = inf\n", r"linkage.AB = inf"),
        ("[linkage]\nAB = \"forty\"\n", r"linkage.AB = 'forty': must be a finite number"),
        ("[linkage]\nAB = true\n", r"linkage.AB = True"),
        ("[linkage]\nCD_max = 60\n", r"linkage.CD_max = 60 mm: must lie in the assemblable range"),
        ("linkage = 3\n", r"'linkage' must be a table"),
        ("[linkage\nAB = 3\n", r"TOML syntax error"),
    ],
)
def test_bad_files_name_the_field(tmp_path, text, message):
    with pytest.raises((ConfigError, ParameterError), match=message):
        load_config(write(tmp_path, text))


def test_unreadable_and_missing_files(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_config(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_config(tmp_path)
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ConfigError, match="not UTF-8"):
        load_config(binary)


@pytest.mark.parametrize(
    "text, expected",
    [
        ("linkage.AB=42", {"linkage": {"AB": 42}}),
        ("linkage.AB = 4.5e1", {"linkage": {"AB": 45.0}}),
        ("fea.theory=timoshenko", {"fea": {"theory": "timoshenko"}}),
    ],
)
def test_parse_override(text, expected):
    assert parse_override(text) == expected


@pytest.mark.parametrize("text", ["linkage.AB", "AB=3", "a.b.c=1"])
def test_bad_override_syntax(text):
    with pytest.raises(ConfigError):
        parse_override(text)


def test_default_file_round_trips_and_is_commented():
    text = default_toml()
    data = tomllib.loads(text)
    assert data["linkage"]["AB"] == 40.0
    assert "# proximal bone" in text
    # reading the written file back gives the defaults exactly
    from linkfinger.pipeline.config.loader import apply_mapping

    assert to_mapping(apply_mapping(Config(), data).validate()) == to_mapping(Config())


def test_hash_changes_with_any_parameter():
    base = parameters_hash(Config())
    assert base == parameters_hash(load_config())
    assert base != parameters_hash(load_config(overrides=["linkage.AB=40.001"]))


def test_linkage_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Linkage().AB = 3
