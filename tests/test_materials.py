import dataclasses
import math

import pytest

from linkfinger.fea.materials import MATERIALS, Material, material, material_names


def test_pla_default_matches_paper_values():
    # Herath et al. (2018), section 6: yield 7e7 N/m^2, UTS 7.3e7 N/m^2, E 3.5e9 N/m^2.
    pla = material()
    assert pla.name == "PLA"
    assert (pla.E, pla.yield_strength, pla.uts) == (3500.0, 70.0, 73.0)
    assert (pla.nu, pla.density) == (0.36, 1.24)


@pytest.mark.parametrize("name", ["PLA", "PETG", "nylon", "nylon_monofilament"])
def test_shear_modulus_is_isotropic_relation(name):
    m = material(name)
    assert m.G == pytest.approx(m.E / (2.0 * (1.0 + m.nu)), rel=1e-15)


def test_pla_shear_modulus_by_hand():
    assert material("PLA").G == pytest.approx(3500.0 / 2.72, rel=1e-12)  # 1286.76 MPa


def test_table_values_are_in_the_requested_ranges():
    petg, nylon, string = material("PETG"), material("nylon"), material("nylon_monofilament")
    assert 1900 <= petg.E <= 2300 and 45 <= petg.yield_strength <= 55
    assert (petg.nu, petg.density) == (0.38, 1.27)
    assert 1500 <= nylon.E <= 1900 and 40 <= nylon.yield_strength <= 50
    assert (nylon.nu, nylon.density) == (0.39, 1.01)
    assert 2000 <= string.E <= 3000 and 500 <= string.uts <= 900


def test_override_returns_new_validated_material_and_keeps_table():
    weak = material("pla", yield_strength=40.0, uts=45.0)
    assert weak.yield_strength == 40.0 and weak.uts == 45.0 and weak.E == 3500.0
    assert MATERIALS["PLA"].yield_strength == 70.0
    assert weak.G == pytest.approx(3500.0 / 2.72)


def test_name_lookup_is_case_insensitive():
    assert material("petg") == MATERIALS["PETG"]
    assert material("NYLON") == MATERIALS["nylon"]


def test_unknown_name_lists_valid_names_and_suggests_closest():
    with pytest.raises(ValueError) as err:
        material("PTEG")
    msg = str(err.value)
    assert "PTEG" in msg and "did you mean 'PETG'" in msg
    for name in material_names():
        assert name in msg
    assert "\n" not in msg


def test_unknown_override_is_rejected():
    with pytest.raises(ValueError, match="'youngs'.*valid overrides are name, E, nu"):
        material("PLA", youngs=1.0)


@pytest.mark.parametrize(
    "override, fragment",
    [
        ({"E": 0.0}, "E = 0.0 MPa"),
        ({"E": -5.0}, "E = -5.0 MPa"),
        ({"E": math.inf}, "E = inf MPa"),
        ({"E": math.nan}, "E = nan MPa"),
        ({"yield_strength": 0.0}, "yield_strength = 0.0 MPa"),
        ({"nu": 0.5}, "nu = 0.5 .*0 <= nu < 0.5"),
        ({"nu": -0.1}, "nu = -0.1 .*0 <= nu < 0.5"),
        ({"density": 0.0}, "density = 0.0 g/cm\\^3"),
        ({"uts": 60.0}, "uts = 60.0 MPa is below yield_strength = 70.0"),
    ],
)
def test_out_of_range_values_raise_one_line_error(override, fragment):
    with pytest.raises(ValueError, match=fragment) as err:
        material("PLA", **override)
    assert "\n" not in str(err.value)


def test_non_numeric_value_raises_type_error():
    with pytest.raises(TypeError, match="E = '3500' must be a real number"):
        material("PLA", E="3500")
    with pytest.raises(TypeError, match="nu = True"):
        Material("x", E=1.0, nu=True, yield_strength=1.0, uts=1.0, density=1.0)


def test_material_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        material().E = 1.0
