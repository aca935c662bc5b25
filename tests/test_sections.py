import math

import numpy as np
import pytest
import shapely
from scipy import integrate

from linkfinger.fea.sections import (
    circle,
    from_properties,
    hollow_circle,
    hollow_rectangle,
    i_beam,
    polygon_section,
    rectangle,
)


def _kappa_by_quadrature(A, I, Q, b, breaks):
    """Energy shear factor from hand-written Q(y), b(y) by adaptive quadrature."""
    f = lambda y: Q(y) ** 2 / b(y)  # noqa: E731
    total = sum(integrate.quad(f, lo, hi, epsabs=0, epsrel=1e-13)[0]
                for lo, hi in zip(breaks[:-1], breaks[1:]))
    return I**2 / (A * total)


# ----- rectangle ------------------------------------------------------------------------------

def test_rectangle_closed_form():
    b, h = 6.0, 14.0
    s = rectangle(b, h)
    assert s.A == pytest.approx(b * h, rel=1e-14)
    assert s.I == pytest.approx(b * h**3 / 12, rel=1e-14)
    assert s.depth == pytest.approx(h) and s.y_top == pytest.approx(h / 2)
    assert s.y_bottom == pytest.approx(-h / 2)
    assert s.centroid == pytest.approx((0.0, 0.0), abs=1e-14)
    assert s.kappa == pytest.approx(5 / 6, rel=1e-13)
    y = np.linspace(-h / 2, h / 2, 57)
    np.testing.assert_allclose(s.first_moment(y), b / 2 * (h**2 / 4 - y**2), atol=1e-11)
    np.testing.assert_allclose(s.area_above(y), b * (h / 2 - y), atol=1e-11)
    np.testing.assert_allclose(s.width(y), b, rtol=1e-14)
    np.testing.assert_allclose(s.q_over_b(y), (h**2 / 4 - y**2) / 2, atol=1e-12)


def test_outside_the_section_width_and_q_are_zero():
    s = rectangle(2.0, 4.0)
    np.testing.assert_array_equal(s.width([-2.5, 2.5]), [0.0, 0.0])
    np.testing.assert_array_equal(s.first_moment([-2.5, 2.5]), [0.0, 0.0])
    np.testing.assert_allclose(s.area_above([-2.5, 2.5]), [8.0, 0.0])


def test_orientation_closing_point_and_translation_do_not_matter():
    ref = polygon_section([(0, 0), (4, 0), (4, 9), (0, 9)])
    moved = polygon_section([(10, -3), (10, 6), (14, 6), (14, -3), (10, -3)])  # CW + closed
    assert (moved.A, moved.I, moved.kappa) == pytest.approx((ref.A, ref.I, ref.kappa), rel=1e-13)
    assert ref.centroid == pytest.approx((2.0, 4.5))
    assert moved.centroid == pytest.approx((12.0, 1.5))
    y = np.linspace(-4.5, 4.5, 11)
    np.testing.assert_allclose(moved.first_moment(y), ref.first_moment(y), atol=1e-12)


# ----- circle ---------------------------------------------------------------------------------

def test_exact_circle_closed_form():
    d = 8.0
    R = d / 2
    s = circle(d)
    assert s.A == pytest.approx(math.pi * d**2 / 4, rel=1e-15)
    assert s.I == pytest.approx(math.pi * d**4 / 64, rel=1e-15)
    # Energy factor with Jourawski shear: Q = 2/3 (R^2 - y^2)^1.5, b = 2 sqrt(R^2 - y^2),
    # integral Q^2/b dy = 5 pi R^6 / 72, so kappa = (pi R^4/4)^2 / (pi R^2 * 5 pi R^6/72) = 9/10.
    assert s.kappa == pytest.approx(0.9, rel=1e-10)
    y = np.array([-3.0, 0.0, 1.5])
    np.testing.assert_allclose(s.first_moment(y), 2 / 3 * (R**2 - y**2) ** 1.5, rtol=1e-14)
    np.testing.assert_allclose(s.width(y), 2 * np.sqrt(R**2 - y**2), rtol=1e-14)
    assert s.area_above(0.0) == pytest.approx(s.A / 2, rel=1e-14)


def test_polygon_circle_converges_at_second_order():
    d, R = 10.0, 5.0
    exact = math.pi * d**4 / 64
    errors = []
    for n in (16, 32, 64, 128, 256):
        th = np.linspace(0, 2 * np.pi, n, endpoint=False)
        s = polygon_section(np.c_[R * np.cos(th), R * np.sin(th)])
        # An inscribed regular n-gon has I = n R^4 sin(2 pi/n) (2 + cos(2 pi/n)) / 24 exactly.
        polygon_exact = n * R**4 * math.sin(2 * math.pi / n) * (2 + math.cos(2 * math.pi / n)) / 24
        assert s.I == pytest.approx(polygon_exact, rel=1e-12)
        errors.append(abs(s.I - exact) / exact)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(orders, 2.0, atol=0.03)  # 1.975, 1.994, 1.998, 1.9995
    assert abs(orders[-1] - 2.0) < 0.002
    # sin(x)(2 + cos x) = 3x - x^3 + O(x^5) with x = 2 pi/n, so the error is 4 pi^2 / (3 n^2).
    assert errors[-1] == pytest.approx(4 * math.pi**2 / (3 * 256**2), rel=1e-3)
    assert s.kappa == pytest.approx(0.9, rel=1e-8)


def test_thin_tube_kappa_tends_to_two_thirds():
    # Thin ring: Q = 2 R^2 t sin(th), b = 2 t / sin(th), dy = R sin(th) dth, so
    # integral Q^2/b dy = 3 pi R^5 t / 4, so
    # kappa = (pi R^3 t)^2 / (2 pi R t * 3 pi R^5 t / 4) = 2/3.
    thin = hollow_circle(20.0, 19.96)
    assert thin.kappa == pytest.approx(2 / 3, rel=2e-3)
    assert thin.I == pytest.approx(math.pi * (20.0**4 - 19.96**4) / 64, rel=1e-14)


def test_tube_kappa_matches_independent_quadrature():
    R, r = 5.0, 3.0
    s = hollow_circle(2 * R, 2 * r)
    Q = lambda y: 2 / 3 * (max(R**2 - y**2, 0) ** 1.5 - max(r**2 - y**2, 0) ** 1.5)  # noqa: E731
    b = lambda y: 2 * (math.sqrt(max(R**2 - y**2, 0)) - math.sqrt(max(r**2 - y**2, 0)))  # noqa
    expected = _kappa_by_quadrature(s.A, s.I, Q, b, [-R, -r, 0, r, R])
    assert s.kappa == pytest.approx(expected, rel=1e-9)
    tube = shapely.Point(0, 0).buffer(R, quad_segs=4000).difference(
        shapely.Point(0, 0).buffer(r, quad_segs=4000))
    for y in (-4.0, -1.0, 2.0, 3.5):
        assert s.area_above(y) == pytest.approx(
            tube.intersection(shapely.box(-9, y, 9, 9)).area, rel=1e-6)


# ----- thin-walled shapes ---------------------------------------------------------------------

def test_hollow_rectangle_closed_form():
    b, h, ts, tt = 20.0, 30.0, 2.0, 3.0
    bi, hi = b - 2 * ts, h - 2 * tt
    s = hollow_rectangle(b, h, ts, tt)
    assert s.A == pytest.approx(b * h - bi * hi, rel=1e-14)
    assert s.I == pytest.approx((b * h**3 - bi * hi**3) / 12, rel=1e-14)

    def Q(y):
        outer = b / 2 * (h**2 / 4 - y**2)
        return outer - (bi / 2 * (hi**2 / 4 - y**2) if abs(y) < hi / 2 else 0.0)

    def width(y):
        return b - (bi if abs(y) < hi / 2 else 0.0)

    ys = np.array([-14.0, -12.0, -5.0, 0.0, 7.5, 11.9, 13.0])
    np.testing.assert_allclose(s.first_moment(ys), [Q(y) for y in ys], rtol=1e-13, atol=1e-10)
    assert s.first_moment(0.0) == pytest.approx((b * h**2 - bi * hi**2) / 8, rel=1e-14)
    np.testing.assert_allclose(s.width([-13.0, -5.0, 12.5]), [b, 2 * ts, b], rtol=1e-14)
    assert s.width(hi / 2) == pytest.approx(2 * ts)  # jump: the smaller side is returned
    expected = _kappa_by_quadrature(s.A, s.I, Q, width, [-h / 2, -hi / 2, hi / 2, h / 2])
    assert s.kappa == pytest.approx(expected, rel=1e-10)


def test_i_beam_closed_form():
    bf, h, tf, tw = 20.0, 30.0, 3.0, 2.0
    yj = h / 2 - tf
    s = i_beam(bf, h, tf, tw)
    assert s.A == pytest.approx(2 * bf * tf + tw * (h - 2 * tf), rel=1e-14)
    assert s.I == pytest.approx((bf * h**3 - (bf - tw) * (h - 2 * tf) ** 3) / 12, rel=1e-14)
    Qf = bf * tf * (h / 2 - tf / 2)
    assert s.first_moment(yj) == pytest.approx(Qf, rel=1e-14)
    assert s.first_moment(0.0) == pytest.approx(Qf + tw * yj**2 / 2, rel=1e-14)

    def Q(y):
        y = abs(y)
        return bf / 2 * (h**2 / 4 - y**2) if y > yj else Qf + tw / 2 * (yj**2 - y**2)

    def width(y):
        return bf if abs(y) > yj else tw

    expected = _kappa_by_quadrature(s.A, s.I, Q, width, [-h / 2, -yj, yj, h / 2])
    assert s.kappa == pytest.approx(expected, rel=1e-10)
    assert 0.3 < s.kappa < 0.5  # roughly A_web / A, as for thin-walled I-sections
    assert set(s.critical_heights()) >= {-15.0, -12.0, 0.0, 12.0, 15.0}


def test_rectangle_with_off_centre_hole_parallel_axis():
    B, H = 40.0, 20.0
    hb, hh, hx, hy = 10.0, 4.0, 5.0, 3.0
    outer = [(-B / 2, -H / 2), (B / 2, -H / 2), (B / 2, H / 2), (-B / 2, H / 2)]
    hole = [(hx - hb / 2, hy - hh / 2), (hx + hb / 2, hy - hh / 2),
            (hx + hb / 2, hy + hh / 2), (hx - hb / 2, hy + hh / 2)]
    s = polygon_section(outer, [hole])
    A = B * H - hb * hh
    yc = -(hb * hh * hy) / A
    xc = -(hb * hh * hx) / A
    I = B * H**3 / 12 + B * H * yc**2 - (hb * hh**3 / 12 + hb * hh * (hy - yc) ** 2)
    assert s.A == pytest.approx(A, rel=1e-14)
    assert s.centroid == pytest.approx((xc, yc), rel=1e-13)
    assert s.I == pytest.approx(I, rel=1e-13)
    assert s.y_top == pytest.approx(H / 2 - yc) and s.y_bottom == pytest.approx(-H / 2 - yc)
    # Above the hole: plain rectangle strip; Q taken about the section's centroid.
    y_cut = 6.0 - yc
    assert s.first_moment(y_cut) == pytest.approx(B * (H / 2 - 6.0) * ((H / 2 + 6.0) / 2 - yc))


def test_q_and_width_match_shapely_clipping_on_irregular_polygon_with_holes():
    outer = [(0, 0), (13, -2), (17, 6), (12, 15), (4, 17), (-3, 9), (1, 5)]
    holes = [[(3, 3), (7, 3), (5, 7)], [(8, 8), (12, 7), (11, 11), (7, 12)]]
    s = polygon_section(outer, holes)
    poly = shapely.Polygon(outer, holes)
    assert s.A == pytest.approx(poly.area, rel=1e-13)
    assert s.centroid == pytest.approx((poly.centroid.x, poly.centroid.y), rel=1e-13)
    y_abs = np.linspace(-1.9, 16.9, 41)
    y = y_abs - s.centroid[1]
    q, b, area = s.first_moment(y), s.width(y), s.area_above(y)
    for k, ya in enumerate(y_abs):
        top = poly.intersection(shapely.box(-100, ya, 100, 100))
        line = poly.intersection(shapely.LineString([(-100, ya), (100, ya)]))
        assert area[k] == pytest.approx(top.area, rel=1e-12, abs=1e-9)
        assert q[k] == pytest.approx(top.area * (top.centroid.y - s.centroid[1]),
                                     rel=1e-11, abs=1e-8)
        assert b[k] == pytest.approx(line.length, rel=1e-12, abs=1e-9)
    # Second check of I: integrate y^2 b(y) numerically over shapely's chord lengths.
    ys = np.linspace(s.y_bottom, s.y_top, 4001)
    widths = [poly.intersection(shapely.LineString([(-100, t + s.centroid[1]),
                                                    (100, t + s.centroid[1])])).length for t in ys]
    ixx = integrate.simpson(np.array(widths) * ys**2, x=ys)
    assert s.I == pytest.approx(ixx, rel=1e-4)


# ----- sections given by numbers --------------------------------------------------------------

def test_from_properties_uses_rectangular_equivalent_shear():
    s = from_properties(A=50.0, I=900.0, depth=12.0, name="given")
    assert not s.has_shape and s.kappa == pytest.approx(5 / 6)
    # tau = V q_over_b / I must be 1.5 V/A at the centroid and zero at the fibres.
    assert 1.0 * s.q_over_b(0.0) / s.I == pytest.approx(1.5 / 50.0, rel=1e-14)
    np.testing.assert_allclose(s.q_over_b([-6.0, 6.0]), 0.0, atol=1e-15)
    with pytest.raises(ValueError, match="'given' was given by its properties only"):
        s.first_moment(0.0)
    asym = from_properties(A=50.0, I=900.0, depth=12.0, y_top=4.0)
    assert asym.y_bottom == pytest.approx(-8.0)
    assert asym.q_over_b(-2.0) / asym.I == pytest.approx(1.5 / 50.0)


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        (dict(A=0.0, I=1.0, depth=1.0), "A = 0.0 .*> 0"),
        (dict(A=1.0, I=-1.0, depth=1.0), "I = -1.0"),
        (dict(A=1.0, I=1.0, depth=math.nan), "depth = nan"),
        (dict(A=1.0, I=0.1, depth=1.0, kappa=1.5), "kappa = 1.5 .*0 < kappa <= 1"),
        (dict(A=10.0, I=300.0, depth=10.0), "I = 300.0 mm\\^4 .*cannot exceed .* = 250"),
        (dict(A=10.0, I=1.0, depth=10.0, y_top=10.0), "y_top = 10.0"),
    ],
)
def test_from_properties_rejects_bad_numbers(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        from_properties(**kwargs)


# ----- degenerate geometry --------------------------------------------------------------------

@pytest.mark.parametrize(
    "outer, holes, fragment",
    [
        ([(0, 0), (1, 0)], (), "outer has 2 distinct points"),
        ([(0, 0), (1, 0), (0, 0)], (), "outer has 2 distinct points"),
        ([(0, 0), (1, 1), (2, 2)], (), "outer area 0 mm\\^2 \\(collinear points\\): must be >"),
        ([(0, 0), (2, 2), (2, 0), (0, 2)], (), "invalid \\(Self-intersection"),
        ([(0, 0), (4, 0), (4, 4), (0, 4)], [[(5, 5), (6, 5), (6, 6)]],
         "invalid \\(Hole lies outside"),
        ([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (2, 1)]], "holes\\[0\\] has 2 distinct"),
        ([(0, 0), (1, 0), (math.nan, 1)], (), "non-finite"),
        ([0, 1, 2, 3], (), "shape \\(4,\\)"),
    ],
)
def test_degenerate_polygons_raise_clear_errors(outer, holes, fragment):
    with pytest.raises(ValueError, match=fragment) as err:
        polygon_section(outer, holes)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    "make, fragment",
    [
        (lambda: rectangle(-1.0, 2.0), "b = -1.0"),
        (lambda: hollow_rectangle(10.0, 10.0, 5.0), "t_side = 5.0 .*< b/2"),
        (lambda: i_beam(10.0, 10.0, 6.0, 1.0), "t_flange = 6.0"),
        (lambda: i_beam(10.0, 10.0, 1.0, 10.0), "t_web = 10.0"),
        (lambda: hollow_circle(4.0, 4.0), "d_inner = 4.0 .*< d_outer"),
        (lambda: circle(0.0), "d = 0.0"),
    ],
)
def test_constructors_validate_dimensions(make, fragment):
    with pytest.raises(ValueError, match=fragment):
        make()


def test_section_dataclass_validates_direct_construction():
    from linkfinger.fea.sections import Section
    with pytest.raises(ValueError, match="kappa = 2.0 .*0 < kappa <= 1"):
        Section(name="x", A=1.0, I=0.1, depth=1.0, kappa=2.0, y_top=0.5, y_bottom=-0.5)
    with pytest.raises(ValueError, match="y_top = 0.7, y_bottom = -0.5 are inconsistent"):
        Section(name="x", A=1.0, I=0.1, depth=1.0, kappa=0.8, y_top=0.7, y_bottom=-0.5)


def test_numpy_scalar_dimensions_are_accepted():
    s = rectangle(np.float64(3.0), np.int64(4))
    assert s.I == pytest.approx(3.0 * 64 / 12)


def test_compound_section_of_two_prongs_equals_their_combined_width():
    """Two side-by-side 2 x 10 prongs bend like one 4 x 10 rectangle (widths add at each y)."""
    from linkfinger.fea.sections import compound_section

    left = ([(-4, -5), (-2, -5), (-2, 5), (-4, 5)], [])
    right = ([(2, -5), (4, -5), (4, 5), (2, 5)], [])
    two = compound_section([left, right])
    one = rectangle(4, 10)
    assert two.A == pytest.approx(one.A, rel=1e-12)
    assert two.I == pytest.approx(4 * 10**3 / 12, rel=1e-12)
    assert two.kappa == pytest.approx(5 / 6, rel=1e-9)
    y = np.linspace(-5, 5, 11)
    np.testing.assert_allclose(two.q_over_b(y), one.q_over_b(y), rtol=1e-12, atol=1e-12)


def test_compound_section_offset_parts_use_parallel_axis():
    """A flange above a web-less gap cannot shear as one section; touching parts can:
    a 10 x 2 flange on a 2 x 6 web gives the T-section's I by the parallel-axis theorem."""
    from linkfinger.fea.sections import compound_section

    top = ([(-5, 3), (5, 3), (5, 5), (-5, 5)], [])
    bottom = ([(-5, -5), (5, -5), (5, -3), (-5, -3)], [])
    with pytest.raises(ValueError, match="not connected across its depth"):
        compound_section([top, bottom])
    flange = ([(-5, 6), (5, 6), (5, 8), (-5, 8)], [])
    web = ([(-1, 0), (1, 0), (1, 6), (-1, 6)], [])
    t = compound_section([flange, web])
    a1, y1, a2, y2 = 20.0, 7.0, 12.0, 3.0
    yc = (a1 * y1 + a2 * y2) / (a1 + a2)
    expected = 10 * 8 / 12 + a1 * (y1 - yc) ** 2 + 2 * 216 / 12 + a2 * (y2 - yc) ** 2
    assert t.I == pytest.approx(expected, rel=1e-12)
    assert t.centroid[1] == pytest.approx(yc, rel=1e-12)


def test_compound_section_rejects_overlap():
    from linkfinger.fea.sections import compound_section

    a = ([(0, 0), (2, 0), (2, 2), (0, 2)], [])
    b = ([(1, 1), (3, 1), (3, 3), (1, 3)], [])
    with pytest.raises(ValueError, match="overlap"):
        compound_section([a, b])
