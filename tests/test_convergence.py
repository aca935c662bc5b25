"""Mesh-convergence studies against published worked examples and manufactured sequences.

Published references
--------------------
* NASA NPARC "Examining spatial (grid) convergence" (grc.nasa.gov/www/wind/valid/tutorial/
  spatconv.html): grid spacings 1, 2, 4 with f = 0.970500, 0.968540, 0.961780. The values below are
  the output of the page's verify program as reproduced in the README of the Python port
  Data-Only-Greater/convergence: p = 1.786170, f_exact = 0.971300, e_approx = 0.002020,
  e_extrap = 0.000824, GCI_12 (fine) = 0.001031, GCI_23 = 0.003562 and the asymptotic ratio
  r^p GCI_12 / GCI_23 = 0.997980 (verify's orientation, the reciprocal of ours).
* Celik et al. (2008) J. Fluids Eng. 130(7) 078001, Table 1, 2-D backward-facing step,
  h = (1/N)^(1/2): reattachment length with N = 18000, 8000, 4500 (r21 = 1.5, r32 = 1.333) gives
  p = 1.53, phi_ext = 6.1685, e_a = 1.5 %, e_ext = 1.71 %, GCI_fine = 2.17 %; the oscillatory
  column with N = 18000, 4500, 980 (r21 = 2.0, r32 = 2.143) gives phi_ext = 6.0269, e_a = 0.7 %,
  e_ext = 0.38 %, GCI_fine = 0.47 %. Inputs and outputs as quoted by oscar-monsalve/GCI.
"""

import io
import json
import math
import sys
from dataclasses import FrozenInstanceError

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linkfinger.fea.convergence import (
    Convergence,
    LevelResult,
    analyse_levels,
    convergence_png,
    format_table,
    observed_order,
    plot_convergence,
    representative_h,
    richardson_triplet,
    run_study,
)

NPARC_VALUES = (0.970500, 0.968540, 0.961780)  # fine, medium, coarse
NPARC_H = (1.0, 2.0, 4.0)


def _nparc_builder(level):
    # run_study counts levels coarse -> fine
    return LevelResult(n_dof=100 * 4**level, h=NPARC_H[2 - level], values={"f": NPARC_VALUES[2 - level]})


def _manufactured_builder(h_levels, f0, c, p, name="q"):
    def build(level):
        h = h_levels[level]
        return (10 * (level + 1) ** 3, h, {name: f0 + c * h**p})
    return build


# --- published examples -------------------------------------------------------------------------


def test_nparc_example_matches_the_published_verify_output():
    study = run_study(_nparc_builder, levels=3, refinement_ratio=2.0, progress=False)
    t = study["f"].estimate
    assert t.classification is Convergence.MONOTONE
    assert t.observed_order == pytest.approx(1.786170, abs=5e-7)
    assert t.extrapolated == pytest.approx(0.971300, abs=5e-7)
    assert t.approx_relative_error == pytest.approx(0.002020, abs=5e-7)
    assert t.extrapolated_relative_error == pytest.approx(0.000824, abs=5e-7)
    assert t.gci_fine == pytest.approx(0.001031, abs=5e-7)
    assert t.gci_coarse == pytest.approx(0.003562, abs=5e-7)
    assert 1.0 / t.asymptotic_ratio == pytest.approx(0.997980, abs=5e-7)
    assert t.r21 == t.r32 == 2.0


def test_celik_table1_monotone_column_with_non_constant_ratio():
    h = [representative_h(1.0, n, 2) for n in (18000, 8000, 4500)]
    t = richardson_triplet((6.063, 5.972, 5.863), h)
    assert t.r21 == pytest.approx(1.5, abs=5e-4)
    assert t.r32 == pytest.approx(1.333, abs=5e-4)
    assert t.classification is Convergence.MONOTONE
    assert t.observed_order == pytest.approx(1.53, abs=5e-3)
    assert t.extrapolated == pytest.approx(6.1685, abs=5e-5)
    assert t.approx_relative_error == pytest.approx(0.015, abs=5e-4)
    assert t.extrapolated_relative_error == pytest.approx(0.0171, abs=5e-5)
    assert t.gci_fine == pytest.approx(0.0217, abs=5e-5)


def test_celik_table1_oscillatory_column():
    h = [representative_h(1.0, n, 2) for n in (18000, 4500, 980)]
    t = richardson_triplet((6.0042, 5.9624, 6.0909), h)
    assert t.r21 == pytest.approx(2.0, abs=5e-4)
    assert t.r32 == pytest.approx(2.143, abs=5e-4)
    assert t.classification is Convergence.OSCILLATORY
    assert t.convergence_ratio < 0.0
    assert t.extrapolated == pytest.approx(6.0269, abs=5e-5)
    assert t.approx_relative_error == pytest.approx(0.007, abs=5e-4)
    assert t.extrapolated_relative_error == pytest.approx(0.0038, abs=5e-5)
    assert t.gci_fine == pytest.approx(0.0047, abs=5e-5)
    assert "oscillatory" in t.note


# --- manufactured sequences f(h) = f0 + C h^p ------------------------------------------------------

CONSTANT_H = [1.0 / 2**k for k in range(4)]
NON_CONSTANT_H = [1.0, 0.62, 0.41, 0.3]  # ratios 1.61, 1.51, 1.37


@pytest.mark.parametrize("p", [0.5, 1.0, 2.0, 3.7])
@pytest.mark.parametrize("h_levels,nominal", [(CONSTANT_H, 2.0), (NON_CONSTANT_H, None)])
def test_manufactured_order_and_limit_are_recovered(p, h_levels, nominal):
    f0, c = 2.5, -0.8
    study = run_study(_manufactured_builder(h_levels, f0, c, p), levels=4, refinement_ratio=nominal,
                      progress=False)
    q = study["q"]
    assert q.classifications == (Convergence.MONOTONE, Convergence.MONOTONE)
    for triplet in q.triplets:
        assert triplet.observed_order == pytest.approx(p, abs=1e-10)
        assert triplet.extrapolated == pytest.approx(f0, abs=1e-10)
    t = q.estimate
    f1, f2, _ = t.values
    # With the exact limit known: GCI_fine = Fs |f1 - f0| / |f1|, and GCI_c/(r21^p GCI_f) = f1/f2.
    assert t.gci_fine == pytest.approx(1.25 * abs(f1 - f0) / abs(f1), rel=1e-9)
    assert t.asymptotic_ratio == pytest.approx(f1 / f2, rel=1e-9)
    assert t.error_band == pytest.approx(1.25 * abs(f1 - f0), rel=1e-9)


def test_order_is_found_where_the_fixed_point_map_does_not_contract():
    # r21 = 1.2, r32 = 3: the fixed-point slope tends to 1 - ln 3 / ln 1.2 ~ -5 at large p.
    h = (1.0, 1.2, 3.6)
    f = tuple(1.0 + 0.3 * x**3 for x in h)
    assert observed_order(f[1] - f[0], f[2] - f[1], h[1] / h[0], h[2] / h[1]) == pytest.approx(3.0, abs=1e-10)


def test_convergence_ratio_above_one_is_not_divergent_for_strongly_unequal_ratios():
    # R = (4 - 1) / (4.84 - 4) = 3.6 although the sequence converges with p = 2.
    t = richardson_triplet([1.0 + x**2 for x in (1.0, 2.0, 2.2)], (1.0, 2.0, 2.2))
    assert t.convergence_ratio == pytest.approx(3.0 / 0.84)
    assert t.classification is Convergence.MONOTONE
    assert t.observed_order == pytest.approx(2.0, abs=1e-10)


@settings(max_examples=300, deadline=None)
@given(
    p=st.floats(0.3, 5.0),
    r21=st.floats(1.1, 4.0),
    r32=st.floats(1.1, 4.0),
    f0=st.floats(-10.0, 10.0),
    c=st.floats(0.05, 3.0),
    sign=st.sampled_from([-1.0, 1.0]),
)
def test_any_power_law_triplet_gives_back_its_order_and_limit(p, r21, r32, f0, c, sign):
    h = (0.5, 0.5 * r21, 0.5 * r21 * r32)
    t = richardson_triplet([f0 + sign * c * x**p for x in h], h)
    assert t.classification is Convergence.MONOTONE
    assert t.observed_order == pytest.approx(p, rel=1e-7)
    assert t.extrapolated == pytest.approx(f0, abs=1e-7 * (1.0 + c))


@pytest.mark.parametrize("p", [0.8, 2.0, 3.5])
def test_alternating_sequence_with_non_constant_ratios_recovers_p(p):
    # f_k = f0 + (-1)^k C h_k^p satisfies Celik's s = -1 equation exactly.
    h = (0.3, 0.3 * 1.7, 0.3 * 1.7 * 1.35)
    t = richardson_triplet([1.0 + (-1) ** k * 0.2 * x**p for k, x in enumerate(h)], h)
    assert t.classification is Convergence.OSCILLATORY
    assert t.observed_order == pytest.approx(p, abs=1e-10)


def test_singular_sequence_is_labelled_mesh_dependent_without_gci():
    study = run_study(_manufactured_builder(CONSTANT_H, 0.0, 1.0, -0.25, name="peak"), levels=4,
                      units={"peak": "MPa"}, progress=False)
    q = study["peak"]
    assert q.classifications == (Convergence.DIVERGENT, Convergence.DIVERGENT)
    assert q.label == "singular / mesh-dependent"
    assert q.estimate.convergence_ratio == pytest.approx(2**0.25)
    assert q.gci_fine is None and q.extrapolated is None and q.observed_order is None
    record = json.loads(json.dumps(study.to_dict(), allow_nan=False))["quantities"]["peak"]
    assert record["gci_fine"] is None and record["extrapolated"] is None
    assert record["label"] == "singular / mesh-dependent"


def test_oscillatory_sequence_is_labelled_and_its_order_comes_from_abs_r():
    def build(level):
        h = CONSTANT_H[level]
        return (4**level, h, {"q": 1.0 + 0.1 * (-1) ** level * h**1.5})

    q = run_study(build, progress=False)["q"]
    assert q.classifications == (Convergence.OSCILLATORY, Convergence.OSCILLATORY)
    assert q.estimate.convergence_ratio == pytest.approx(-(2**-1.5))
    assert q.observed_order == pytest.approx(1.5, abs=1e-10)
    assert q.gci_fine is not None and q.gci_fine > 0.0


def test_oscillation_with_growing_amplitude_is_divergent():
    t = richardson_triplet((1.0, 1.2, 1.1), (1.0, 2.0, 4.0))
    assert t.convergence_ratio == pytest.approx(-2.0)
    assert t.classification is Convergence.DIVERGENT
    assert t.gci_fine is None


def test_converged_quantity_gets_a_bound_of_three_times_its_last_change():
    def build(level):
        return (8**level, CONSTANT_H[level], {"reaction": 10.0, "almost": 3.0 * (1.0 + 1e-16 * level)})

    study = run_study(build, progress=False)
    for name in ("reaction", "almost"):
        t = study[name].estimate
        assert t.classification is Convergence.CONVERGED
        change = abs(study[name].values[-1] - study[name].values[-2]) / abs(study[name].values[-1])
        assert t.gci_fine == pytest.approx(3.0 * change, abs=1e-300) and t.gci_fine < 1e-15
        assert t.observed_order is None
        assert t.extrapolated == pytest.approx(study[name].values[-1], rel=1e-15)
    json.dumps(study.to_dict(), allow_nan=False)


def test_more_than_three_levels_reports_every_triplet_and_uses_the_finest():
    f0, c, p = 5.0, 0.4, 2.0
    values = [5.15] + [f0 + c * h**p for h in CONSTANT_H[1:]]  # coarsest level is pre-asymptotic
    levels = [(10 * 4**k, CONSTANT_H[k], {"q": v}) for k, v in enumerate(values)]
    q = analyse_levels(levels, refinement_ratio=2.0)["q"]
    assert q.classifications == (Convergence.DIVERGENT, Convergence.MONOTONE)
    assert q.estimate.h == (CONSTANT_H[3], CONSTANT_H[2], CONSTANT_H[1])
    assert q.observed_order == pytest.approx(p, abs=1e-10)
    assert q.extrapolated == pytest.approx(f0, abs=1e-12)


# --- runner, results, report, plot ----------------------------------------------------------------


class _FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_is_drawn_only_on_a_terminal_when_enabled(monkeypatch):
    terminal = _FakeTerminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    run_study(_nparc_builder, levels=3, progress=True)
    assert "mesh levels" in terminal.getvalue()

    quiet = _FakeTerminal()
    monkeypatch.setattr(sys, "stderr", quiet)
    run_study(_nparc_builder, levels=3, progress=False)
    assert quiet.getvalue() == ""

    piped = io.StringIO()
    monkeypatch.setattr(sys, "stderr", piped)
    run_study(_nparc_builder, levels=3, progress=True)
    assert piped.getvalue() == ""


def test_results_are_frozen_and_serialise_to_json():
    study = run_study(_nparc_builder, levels=3, units={"f": "N"}, progress=False)
    with pytest.raises(FrozenInstanceError):
        study.quantities[0].estimate.observed_order = 2.0
    with pytest.raises(TypeError):
        _nparc_builder(0).values["f"] = 1.0
    data = json.loads(json.dumps(study.to_dict(), allow_nan=False))
    record = data["quantities"]["f"]
    assert record["unit"] == "N" and record["classification"] == "monotone"
    assert record["observed_order"] == pytest.approx(1.786170, abs=5e-7)
    assert data["refinement_ratios"] == [2.0, 2.0]
    assert record["values"] == list(reversed(NPARC_VALUES))


def test_table_lists_levels_and_estimates():
    def build(level):
        h = CONSTANT_H[level]
        return (100 * 4**level, h, {"tip": 0.15 - 0.02 * h**2, "peak": 30.0 * h**-0.25})

    text = format_table(run_study(build, units={"tip": "mm", "peak": "MPa"}, progress=False))
    assert "tip [mm]" in text and "peak [MPa]" in text and "h [mm]" in text
    assert "singular / mesh-dependent" in text and "monotone" in text
    assert "6400" in text  # N at the finest level
    tip_row = next(line for line in text.splitlines() if line.startswith("tip [mm]"))
    assert " 2 " in tip_row and "0.15" in tip_row  # p and the extrapolate


def test_plot_shows_the_observed_slope_on_log_axes():
    study = run_study(_manufactured_builder(CONSTANT_H, 1.0, 0.5, 1.7, name="tip"), levels=4,
                      units={"tip": "mm"}, progress=False)
    figure = plot_convergence(study)
    ax = figure.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert ax.get_xlabel() == "element size h [mm]"
    assert ax.get_ylabel() == "|f - f_ext| [mm]"
    x, y = ax.lines[0].get_data()
    slope = np.polyfit(np.log(x), np.log(y), 1)[0]
    assert slope == pytest.approx(1.7, abs=1e-8)
    assert any("1.7" in text.get_text() for text in ax.texts)
    png = convergence_png(study)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_representative_h_is_size_per_element():
    assert representative_h(8.0, 8, 3) == pytest.approx(1.0)
    assert representative_h(40.0, 10, 1) == pytest.approx(4.0)


# --- bad input -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(levels=2), "levels must be an integer >= 3"),
        (dict(refinement_ratio=1.0), "refinement_ratio must be finite and > 1"),
        (dict(refinement_ratio=3.0), r"h\[0\]/h\[1\] = 2 must be within 10% of refinement_ratio=3"),
        (dict(safety_factor=-1.0), "safety_factor must be finite and > 0"),
        (dict(units={"g": "mm"}), "units name unknown quantities"),
    ],
)
def test_bad_study_arguments_raise_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        run_study(_nparc_builder, **{"levels": 3, "progress": False, **kwargs})


@pytest.mark.parametrize(
    "levels,error,match",
    [
        ([(1, 4.0, {"f": 1.0}), (2, 2.0, {"f": 1.1}), (3, 2.0, {"f": 1.2})], ValueError, "h must decrease"),
        ([(1, 4.0, {"f": 1.0}), (2, 2.0, {"f": math.nan}), (3, 1.0, {"f": 1.2})], ValueError, "must be finite"),
        ([(1, 4.0, {"f": 1.0}), (2, 2.0, {"g": 1.0}), (3, 1.0, {"f": 1.2})], ValueError, "quantities at level 1"),
        ([(3, 4.0, {"f": 1.0}), (2, 2.0, {"f": 1.1}), (4, 1.0, {"f": 1.2})], ValueError, "n_dof must increase"),
        ([(1, 4.0, {"f": 1.0}), [2, 2.0, {"f": 1.1}], (3, 1.0, {"f": 1.2})], TypeError, "level 1 must return"),
        ([(1, 4.0, {"f": 1.0}), (2, 2.0, {"f": 1.1})], ValueError, "at least 3"),
    ],
)
def test_bad_level_results_raise_clear_errors(levels, error, match):
    with pytest.raises(error, match=match):
        analyse_levels(levels)


def test_bad_triplets_raise_clear_errors():
    with pytest.raises(ValueError, match="h must increase from fine to coarse"):
        richardson_triplet((1.0, 1.1, 1.2), (2.0, 1.0, 4.0))
    with pytest.raises(ValueError, match="no positive order"):
        observed_order(0.1, 0.05, 2.0, 2.0)


def test_noise_floor_separates_converged_noise_from_divergence():
    """With a noise floor of 1e-3 (re-meshed levels), changes of +-5e-4 are converged with a GCI
    bound of 3x the last change, while growing changes above the floor stay divergent."""
    noisy = [2.0, 2.0 * (1 + 4e-4), 2.0 * (1 - 1e-4)]
    growing = [2.0, 2.0 * (1 + 2e-3), 2.0 * (1 - 3e-3)]

    def build(level):
        return (8**level, CONSTANT_H[level], {"noisy": noisy[level], "growing": growing[level]})

    study = run_study(build, levels=3, progress=False, round_off=1e-3)
    t = study["noisy"].estimate
    assert t.classification is Convergence.CONVERGED
    assert t.gci_fine == pytest.approx(3.0 * abs(noisy[2] - noisy[1]) / abs(noisy[2]), rel=1e-12)
    assert study["growing"].estimate.classification is Convergence.DIVERGENT
    assert study["growing"].estimate.gci_fine is None
    assert run_study(build, levels=3, progress=False)["noisy"].estimate.classification is not Convergence.CONVERGED
