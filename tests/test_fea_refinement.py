"""Refining members must not degrade the answer (peers lose every digit by 10^4 elements)."""

import time
from dataclasses import replace

import numpy as np
import pytest
from frame_stand_ins import Material, Section

from linkfinger.fea import Frame
from linkfinger.fea.solver import solve

SEC = Section(A=48.0, I=144.0, depth=6.0)
MAT = Material(E=3000.0, nu=3000.0 / (2 * 1100.0) - 1)  # G = 1100 MPa
P, L = 20.0, 45.0


def l_frame(segments, theory="timoshenko"):
    """Clamped column A-B, beam B-C to a roller at C; loads at B and C, not on members."""
    frame = Frame(theory=theory)
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", 10.0, L)
    frame.add_node("C", 10.0 + L, L + 8.0, fix=("y",))
    for name, a, b in (("AB", "A", "B"), ("BC", "B", "C")):
        if segments == 1:
            frame.add_beam(name, a, b, SEC, MAT)
        else:
            frame.add_beam_chain(name, a, b, segments, SEC, MAT)
    frame.add_nodal_load("B", fx=P, fy=-2 * P, mz=30.0)
    frame.add_nodal_load("C", fx=-P / 3)
    return frame


def assert_same(result, reference, rel):
    for node in "ABC":
        got, want = np.array(result.displacement(node)), np.array(reference.displacement(node))
        assert np.allclose(got, want, rtol=rel, atol=rel * np.abs(want).max()), node
    for node in "AC":
        got, want = np.array(result.reaction(node)), np.array(reference.reaction(node))
        assert np.allclose(got, want, rtol=rel, atol=rel * np.abs(want).max()), node


@pytest.fixture(scope="module")
def one_element():
    return solve(l_frame(1))


def test_thousand_elements_give_the_one_element_answer(one_element):
    result = solve(l_frame(1000))
    assert_same(result, one_element, 1e-8)
    assert result.condensed_chains == 2
    assert result.conditioning.scaled == pytest.approx(one_element.conditioning.scaled, rel=1e-6)


def test_thousand_elements_without_condensation_stay_accurate(one_element):
    """The scaled, refined direct solve alone keeps 1e-8 at 1000 elements per member."""
    result = solve(l_frame(1000), condense_chains=False)
    assert result.condensed_chains == 0
    assert_same(result, one_element, 1e-8)


def test_condition_estimate_reports_refinement():
    """Without condensation the (1-norm) estimate grows at least like N^2 (measured: N^2.0)."""
    coarse = solve(l_frame(50), condense_chains=False).conditioning
    fine = solve(l_frame(500), condense_chains=False).conditioning
    assert 10**1.8 < fine.scaled / coarse.scaled < 10**4.5
    assert 10**1.8 < fine.unscaled / coarse.unscaled < 10**4.5
    assert fine.residual_history[-1] <= fine.residual_history[0]


@pytest.mark.parametrize("segments", [10_000, 100_000])
def test_very_fine_chains(segments):
    frame = Frame(theory="timoshenko")
    frame.add_node("A", 0.0, 0.0, fix=("x", "y", "rz"))
    frame.add_node("B", L, 0.0)
    frame.add_beam_chain("AB", "A", "B", segments, SEC, MAT)
    frame.add_nodal_load("B", fy=-P)
    start = time.perf_counter()
    result = solve(frame)
    elapsed = time.perf_counter() - start
    EI, kGA = MAT.E * SEC.I, SEC.kappa * MAT.G * SEC.A
    assert result.displacement("B").uy == pytest.approx(-P * L**3 / (3 * EI) - P * L / kGA, rel=1e-12)
    x = L * 0.3
    mid = result.displacement(f"AB#{int(0.3 * segments)}")
    assert mid.uy == pytest.approx(-P * x**2 * (3 * L - x) / (6 * EI) - P * x / kGA, rel=1e-10)
    assert mid.rz == pytest.approx(-P * x * (2 * L - x) / (2 * EI), rel=1e-10)
    last = result.member_forces(f"AB.{segments - 1}", [0.0])
    assert last.M[0] == pytest.approx(-P * L / segments, rel=1e-9)
    assert elapsed < 4.0, f"{3 * (segments + 1)} DOF took {elapsed:.2f} s"


def test_chain_recovery_matches_uncondensed_solution():
    """Inclined Timoshenko member, some elements reversed, a roller and a point load inside."""
    angle = np.radians(25.0)
    e = np.array([np.cos(angle), np.sin(angle)])
    frame = Frame(theory="timoshenko")
    stations = np.linspace(0.0, L, 9)
    for i, s in enumerate(stations):
        frame.add_node(f"n{i}", *(s * e), fix=("x", "y", "rz") if i == 0 else (("y",) if i == 5 else ()))
    for i in range(8):
        a, b = (f"n{i}", f"n{i + 1}") if i % 3 else (f"n{i + 1}", f"n{i}")
        frame.add_beam(f"e{i}", a, b, SEC, MAT)
    frame.add_member_load("e7", at=2.0, fx=3.0, fy=-P)
    frame.add_nodal_load("n8", mz=50.0, fx=-4.0)
    condensed, plain = solve(frame), solve(frame, condense_chains=False)
    assert condensed.condensed_chains == 2          # e1..e4 and e5..e6 (e7 is loaded)
    assert np.allclose(condensed.displacement_array, plain.displacement_array, rtol=1e-10, atol=1e-13)
    assert np.allclose(condensed.reaction_array, plain.reaction_array, rtol=1e-10, atol=1e-9)
    assert np.allclose(condensed.beam_end_local, plain.beam_end_local, rtol=1e-9, atol=1e-8)


def test_chains_with_pinned_ends_match_uncondensed_solution():
    """Releases at chain ends (a pin at a clamp, a pin next to a loaded element) condense too."""
    frame = Frame(theory="timoshenko")
    stations = np.linspace(0.0, L, 9)
    for i, s in enumerate(stations):
        frame.add_node(f"n{i}", s, 0.3 * s, fix=("x", "y", "rz") if i in (0, 8) else ())
    for i in range(8):
        a, b = (f"n{i}", f"n{i + 1}") if i % 3 else (f"n{i + 1}", f"n{i}")
        release = {0: "end", 6: "start"}.get(i, ())     # e0 pinned at n0, e6 pinned at n7
        frame.add_beam(f"e{i}", a, b, SEC, MAT, release=release)
    frame.add_member_load("e7", at=2.0, fy=-P)
    frame.add_nodal_load("n3", fy=-P, mz=25.0)
    condensed, plain = solve(frame), solve(frame, condense_chains=False)
    assert condensed.condensed_chains == 2          # e0..e2 and e3..e6
    assert np.allclose(condensed.displacement_array, plain.displacement_array, rtol=1e-10, atol=1e-13)
    assert np.allclose(condensed.reaction_array, plain.reaction_array, rtol=1e-10, atol=1e-9)
    assert np.allclose(condensed.beam_end_local, plain.beam_end_local, rtol=1e-9, atol=1e-8)
    assert abs(condensed.end_forces["e0"].M_end) < 1e-9 and abs(condensed.end_forces["e6"].M_start) < 1e-9


def test_fine_beam_pinned_by_a_release_gives_closed_form():
    """10^4 elements; A a pin support, B clamped but the last element released there, so the
    member is simply supported: an end moment M at A gives theta_A = ML/3EI, R_B = -M/L."""
    frame = Frame(theory="euler")
    frame.add_node("A", 0.0, 0.0, fix=("x", "y"))
    frame.add_node("B", L, 0.0, fix=("x", "y", "rz"))
    names = frame.add_beam_chain("AB", "A", "B", 10_000, SEC, MAT)
    frame.members[names[-1]] = replace(frame.members[names[-1]], release=("end",))   # pin at B
    frame.add_nodal_load("A", mz=100.0)
    result = solve(frame)
    EI = MAT.E * SEC.I
    assert result.condensed_chains == 1
    assert result.displacement("A").rz == pytest.approx(100.0 * L / (3 * EI), rel=1e-10)
    assert result.reaction("B").fy == pytest.approx(-100.0 / L, rel=1e-10)
    assert abs(result.reaction("B").mz) < 1e-9
