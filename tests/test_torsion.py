"""St Venant torsion (fea.torsion) against closed forms: circle, annulus, ellipse, rectangles
(Timoshenko & Goodier's series), a thin closed box (Bredt); the section's Iy exactly."""

import math

import numpy as np
import pytest

from linkfinger.fea.errors import InputError
from linkfinger.fea.sections import compound_section, hollow_circle, polygon_section, rectangle
from linkfinger.fea.torsion import saint_venant, section_torsion, with_out_of_plane

ODD = np.arange(1, 400, 2)


def rectangle_series(a, b):
    """J and tau_max / T of an a x b rectangle (a >= b), Timoshenko & Goodier sec. 109."""
    J = a * b**3 / 3 * (1 - 192 * b / (math.pi**5 * a) * np.sum(np.tanh(ODD * math.pi * a / (2 * b)) / ODD**5))
    sech = 2 * np.exp(-ODD * math.pi * a / (2 * b)) / (1 + np.exp(-ODD * math.pi * a / b))
    tau = b * (1 - 8 / math.pi**2 * np.sum(sech / ODD**2))
    return J, tau / J


def ngon(n, a, b=None, centre=(0.0, 0.0)):
    t = 2 * np.pi * np.arange(n) / n
    return np.column_stack([centre[0] + a * np.cos(t), centre[1] + (a if b is None else b) * np.sin(t)])


def test_series_reproduces_the_tabulated_square():
    """Series check: the square's k1 = J / (a b^3) = 0.1406 and k2 = 0.208 (Timoshenko's table)."""
    J, spt = rectangle_series(1.0, 1.0)
    assert J == pytest.approx(0.1406, abs=1e-4)
    assert 1 / spt == pytest.approx(0.208, abs=1e-3)


@pytest.mark.parametrize("aspect", [1, 2, 10])
def test_rectangle_J_and_peak_shear_match_the_series(aspect):
    a, b = 4.0 * aspect, 4.0
    result = saint_venant([(1, 2), (1 + a, 2), (1 + a, 2 + b), (1, 2 + b)])
    J, spt = rectangle_series(a, b)
    assert result.J == pytest.approx(J, rel=5e-3)
    assert result.J / J - 1 < 1e-3          # measured 2e-5 to 5e-5
    assert result.shear_per_torque == pytest.approx(spt, rel=5e-3)
    x, y = result.max_location               # on the boundary, at the middle of a long side
    assert min(abs(y - 2), abs(y - 2 - b), abs(x - 1), abs(x - 1 - a)) < 1e-9
    if aspect > 1:
        assert x == pytest.approx(1 + a / 2, abs=0.15 * b)


def test_circle_J_is_its_polar_moment():
    R = 5.0
    result = saint_venant(ngon(256, R))
    assert result.J == pytest.approx(result.polar_moment, rel=1e-6)
    assert result.J == pytest.approx(math.pi * R**4 / 2, rel=5e-4)     # the 256-gon is a little smaller
    assert result.shear_per_torque == pytest.approx(R / (math.pi * R**4 / 2), rel=2e-3)


def test_annulus():
    R, r = 5.0, 3.0
    result = saint_venant(ngon(256, R), [ngon(128, r, centre=(0.0, 0.0))])
    exact = math.pi * (R**4 - r**4) / 2
    assert result.J == pytest.approx(exact, rel=2e-3)
    assert result.shear_per_torque == pytest.approx(R / exact, rel=3e-3)
    assert math.hypot(*result.max_location) == pytest.approx(R, rel=1e-6)


def test_ellipse():
    a, b = 6.0, 3.0
    result = saint_venant(ngon(720, a, b))
    assert result.J == pytest.approx(math.pi * a**3 * b**3 / (a**2 + b**2), rel=5e-4)
    assert result.shear_per_torque == pytest.approx(2 / (math.pi * a * b**2), rel=5e-3)    # at the minor axis
    assert abs(result.max_location[0]) < 0.1 * a


def test_thin_box_matches_bredt_within_the_thin_wall_error():
    """Bredt-Batho J = 4 Am^2 / (perimeter / t) on the wall's mid-line; for t/H = 0.05 the thin-wall
    theory is expected within a few per cent (measured +1.7 %): tolerance 3 %."""
    B, H, t = 20.0, 10.0, 0.5
    outer = [(0, 0), (B, 0), (B, H), (0, H)]
    hole = [(t, t), (B - t, t), (B - t, H - t), (t, H - t)]
    result = saint_venant(outer, [hole])
    Am = (B - t) * (H - t)
    bredt = 4 * Am**2 / (2 * (B - t + H - t) / t)
    assert result.J == pytest.approx(bredt, rel=0.03)
    solid = saint_venant(outer)
    assert result.J < solid.J


def test_cache_and_mesh_control():
    square = [(0, 0), (3, 0), (3, 3), (0, 3)]
    assert saint_venant(square) is saint_venant(tuple(map(tuple, square)))
    coarse, fine = saint_venant(square, elements_across=2), saint_venant(square, elements_across=8)
    J, _ = rectangle_series(3.0, 3.0)
    assert abs(fine.J - J) < abs(coarse.J - J)          # converges from above
    assert coarse.J > fine.J > J
    assert saint_venant(square, mesh_size=0.2).mesh_size == 0.2
    with pytest.raises(InputError, match="elements_across"):
        saint_venant(square, elements_across=0)
    with pytest.raises(InputError, match="mesh_size"):
        saint_venant(square, mesh_size=-1.0)
    with pytest.raises(InputError, match="invalid"):
        saint_venant([(0, 0), (1, 1), (1, 0), (0, 1)])


def test_many_sections_solved_together_match_the_series_and_one_by_one():
    from linkfinger.fea import torsion

    rectangles = [(4.0 * aspect, 4.0) for aspect in (1, 2, 10)]
    polygons = [([(10 * k, 0), (10 * k + a, 0), (10 * k + a, b), (10 * k, b)], [])
                for k, (a, b) in enumerate(rectangles)]
    polygons.append((ngon(256, 5.0), [ngon(128, 3.0)]))  # an annulus: J = pi (R^4 - r^4) / 2
    polygons.append(polygons[0])  # a repeat is the same result
    torsion.clear_cache()
    together = torsion.saint_venant_many(polygons)
    assert together[-1] is together[0]
    for result, (a, b) in zip(together, rectangles):
        J, spt = rectangle_series(a, b)
        assert result.J == pytest.approx(J, rel=5e-3) and result.shear_per_torque == pytest.approx(spt, rel=5e-3)
    assert together[3].J == pytest.approx(math.pi * (5**4 - 3**4) / 2, rel=5e-3)
    assert together[1].centroid == pytest.approx((10 + 4.0, 2.0), abs=1e-12)  # each part about its own
    torsion.clear_cache()
    for result, (outer, holes) in zip(together, polygons):  # each block is its own polygon's problem
        alone = saint_venant(outer, holes)
        assert alone is not result
        assert alone.J == pytest.approx(result.J, rel=1e-10)
        assert alone.shear_per_torque == pytest.approx(result.shear_per_torque, rel=1e-9)
        assert alone.max_location == pytest.approx(result.max_location, abs=1e-9)
        assert (alone.elements, alone.mesh_size) == (result.elements, result.mesh_size)
    # the sections' form: cached, so section_torsion then reads the same results
    sections = [polygon_section(outer, holes) for outer, holes in polygons[:3]]
    assert [t.J for t in torsion.section_torsions(sections)] == \
        [section_torsion(s).J for s in sections]
    with pytest.raises(InputError, match="holes\\[0\\]"):
        torsion.saint_venant_many([polygons[0], (polygons[0][0], [[(0, 0), (1, 1)]])])


def test_section_properties_Iy_and_J():
    sec = rectangle(6.0, 10.0)
    assert sec.Iy == pytest.approx(10 * 6**3 / 12, rel=1e-12)
    assert sec.J == pytest.approx(rectangle_series(10.0, 6.0)[0], rel=5e-3)
    tee = polygon_section([(-5, 0), (5, 0), (5, 2), (1, 2), (1, 8), (-1, 8), (-1, 2), (-5, 2)])
    assert tee.Iy == pytest.approx(2 * 10**3 / 12 + 6 * 2**3 / 12, rel=1e-12)
    tube = hollow_circle(10.0, 6.0)
    assert tube.J == pytest.approx(math.pi * (5**4 - 3**4) / 2, rel=1e-12) and tube.Iy == tube.I
    # two disjoint bars twist independently: J adds; Iy about the common centroid (parallel axes)
    pair = compound_section([([(0, 0), (2, 0), (2, 6), (0, 6)], []), ([(5, 0), (7, 0), (7, 6), (5, 6)], [])])
    one = rectangle_series(6.0, 2.0)[0]
    assert pair.J == pytest.approx(2 * one, rel=5e-3)
    assert pair.Iy == pytest.approx(2 * (6 * 8 / 12 + 12 * 2.5**2), rel=1e-12)
    weighted = compound_section([([(0, 0), (2, 0), (2, 6), (0, 6)], [])], weights=[0.5])
    assert section_torsion(weighted).J == pytest.approx(0.5 * one, rel=5e-3)


def test_with_out_of_plane():
    from linkfinger.fea.sections import from_properties
    bare = from_properties(80.0, 640.0, 10.0)
    assert not hasattr(bare, "J") and not hasattr(bare, "Iy")
    with pytest.raises(InputError, match="has no Iy"):
        with_out_of_plane(bare)
    wrapped = with_out_of_plane(bare, Iy=420.0, J=900.0)
    assert (wrapped.A, wrapped.I, wrapped.Iy, wrapped.J, wrapped.kappa) == (80.0, 640.0, 420.0, 900.0, bare.kappa)
    with pytest.raises(InputError, match="J = -1"):
        with_out_of_plane(bare, Iy=1.0, J=-1)
    sec = rectangle(4.0, 4.0)
    attached = with_out_of_plane(sec)
    assert attached.J == sec.J and attached.shear_per_torque == sec.torsion.shear_per_torque
