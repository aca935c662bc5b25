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
        ("[linkage]\nAB = -3\n", r"linkage.AB = -3 mm: must be a finite number >= 1"),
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


def _cube(side=20.0):
    import manifold3d as m3
    import numpy as np
    import trimesh

    mesh = m3.Manifold.cube((side, side, side)).to_mesh64()
    return trimesh.Trimesh(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts), process=False)


def test_filament_density_follows_the_material_unless_set():
    from linkfinger.cad.printability import estimate_material

    cube = _cube()  # solid infill (the default): the whole 8 cm^3 is printed
    def mass(*overrides):
        return estimate_material(cube, load_config(overrides=list(overrides)).print_settings).mass

    pla = mass()
    assert pla == pytest.approx(8.0 * 1.24)  # PLA's datasheet density (fea.materials)
    # PETG (1.27 g/cm^3 in the material table) scales the mass by the density ratio
    assert mass("material.name=PETG") == pytest.approx(pla * 1.27 / 1.24)
    assert mass("material.name=nylon") == pytest.approx(8.0 * 1.01)
    # a measured material density overrides the table; an explicit filament density wins over both
    assert mass("material.name=PETG", "material.density=1.30") == pytest.approx(8.0 * 1.30)
    assert mass("material.name=PETG", "print.filament_density=1.24") == pytest.approx(pla)
    # the unresolved key stays None: PETG alone is not reported as a changed filament density
    config = load_config(overrides=["material.name=PETG"])
    assert config.printer.filament_density is None and "print.filament_density" not in differences(config)


def test_the_parts_check_weighs_the_material():
    """The print-readiness step (what the report and `cad` show) takes the resolved density."""
    from linkfinger.cad import export
    from linkfinger.cad.print_settings import PrintSettings
    from linkfinger.cad.printability import estimate_material
    from linkfinger.pipeline.parts.readiness import readiness

    ready = readiness(load_config(overrides=["material.name=PETG"]))
    proximal = export.part_mesh(Config().design, "proximal")
    pla = estimate_material(proximal, PrintSettings(filament_density=1.24)).mass
    assert ready["parts"]["proximal"]["report"]["estimated_mass"].value == pytest.approx(pla * 1.27 / 1.24)


@pytest.mark.parametrize("key", ["AB", "BH", "HJ", "AC", "AE", "BD", "BF", "GH", "HI", "stroke"])
def test_a_length_typed_in_metres_is_named_as_such(key):
    """Every linkage length but JK/LJ, typed in metres (its default / 1000), is refused by its own
    floor with "lengths are in mm", before the stroke or assembly checks it would also fail."""
    metres = getattr(Linkage(), key) / 1000.0
    pattern = rf"^linkage\.{key} = {metres:g}: lengths are in mm; {metres:g} mm is far below a plausible "
    with pytest.raises(ParameterError, match=pattern):
        load_config(overrides=[f"linkage.{key}={metres!r}"])
    # the same from the cad API, without the config loader
    with pytest.raises(ParameterError, match=pattern):
        dataclasses.replace(Linkage(), **{key: metres}).validate()


def test_length_floor_is_the_documented_one(tmp_path):
    # the README's floor of 1 mm: just below it the range says so (the units are named only far below it,
    # under a tenth); at the floor the value meets the geometric checks (a 1 mm bone cannot hold its joints)
    with pytest.raises(ParameterError, match=r"^linkage\.AB = 0\.9 mm: must be a finite number >= 1 and <= 1000 mm$"):
        load_config(overrides=["linkage.AB=0.9"])
    with pytest.raises(ParameterError, match=r"^linkage\.stroke = 7 mm: must be <= 0\.950"):
        load_config(overrides=["linkage.AB=1"])
    # the tip offsets may be small: a 0.5 mm J-K member still analyses
    assert load_config(overrides=["linkage.JK=0.5"]).design.linkage.JK == 0.5
    # a whole file in metres: the first length is named
    text = "[linkage]\n" + "".join(f"{k} = {getattr(Linkage(), k) / 1000!r}\n" for k in ("AB", "BH", "stroke"))
    with pytest.raises(ParameterError, match=r"^linkage\.AB = 0\.04: lengths are in mm"):
        load_config(write(tmp_path, text))


def test_part_sizes_typed_in_metres_are_named_as_such():
    with pytest.raises(ParameterError, match=r"^parts\.width = 0\.02: lengths are in mm; 0\.02 mm is far below "
                                             r"a plausible finger width; must be a finite number > 2"):
        load_config(overrides=["parts.width=0.02"])
    with pytest.raises(ParameterError, match=r"^parts\.min_wall = 0\.0008: lengths are in mm"):
        load_config(overrides=["parts.min_wall=0.0008"])
    # a clearance may be 0: no floor, so a tiny one is taken as given
    assert load_config(overrides=["parts.pin_clearance=0.00015"]).design.parts.pin_clearance == 0.00015
