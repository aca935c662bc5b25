"""Cross-section properties for beams bending in one plane.

Coordinates: ring points are (x, y) in mm. y is the depth coordinate: the beam bends about the
horizontal axis (parallel to x) through the centroid, and the frame plane contains y and the
member axis. Every height taken or returned by a :class:`Section` method is measured from the
centroid, positive upward (+y), in mm.

Polygon properties are exact: A, centroid and I by Green's theorem; the width b(y) is piecewise
linear between vertex heights, so the area and first moment of area Q(y) above a cut are
integrated in closed form on each piece. The shear correction factor is the energy one,

    kappa = I^2 / (A * integral Q(y)^2 / b(y) dy)   (= 1 / form factor f_s),

with the elementary (Jourawski) shear stress tau = V Q / (I b) on horizontal cuts. It is
independent of nu and gives 5/6 for a rectangle and 9/10 for a solid circle, i.e. the form
factors 6/5 and 10/9 tabulated by Gere & Timoshenko (Mechanics of Materials) and Roark.
Horizontal cuts see only the vertical shear component, so for thin closed walls the formula
is unconservative: a thin tube gives 2/3, where the wall-tangential shear flow gives 1/2
(form factor 2). Cowper's 1966 elasticity values, e.g. 6(1+nu)/(7+6nu) = 0.886 for a circle at
nu = 0.3, differ from these by a few per cent.

Composite sections (:func:`compound_section` with ``weights``) are transformed sections: each
polygon's widths are scaled by its modulus ratio n to the reference material, so A, I, the centroid,
b(y), Q(y) and kappa above are the transformed A_t, I_t, ... . With them sigma = N/A_t - M y/I_t and
tau = V Q_t/(I_t b_t) are the stresses in the reference material (n = 1); a fibre of a polygon with
ratio n at the same height sees n times them (same strain: plane sections, and a shear strain that
is uniform across each cut), and the energy kappa becomes I_t^2 / (A_t * integral Q_t^2/b_t dy), the
one that makes kappa G A_t the shear stiffness with G that of the reference material.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely
from scipy import integrate

from .errors import InputError, InputTypeError

__all__ = [
    "Section", "polygon_section", "compound_section", "rectangle", "hollow_rectangle", "i_beam", "circle",
    "hollow_circle", "from_properties",
]

_GAUSS_POINTS = 24  # Q^2/b is smooth on each linear-width piece; 24 points are exact to ~1e-15
# the rule once, not per shear integral (leggauss solves an eigenproblem: 0.2 s a frame study)
_GAUSS_RULE = np.polynomial.legendre.leggauss(_GAUSS_POINTS)
_EDGE_CHUNK_ENTRIES = 4_000_000  # bounds the (edges x pieces) work arrays


@dataclass(frozen=True)
class Section:
    """Beam cross-section. ``A`` mm^2, ``I`` mm^4 (centroidal, horizontal axis), ``depth`` mm,
    ``kappa`` shear correction factor, ``y_top`` > 0 and ``y_bottom`` < 0 the extreme fibres'
    heights above the centroid, ``centroid`` (x, y) in the input coordinates."""

    name: str
    A: float
    I: float
    depth: float
    kappa: float
    y_top: float
    y_bottom: float
    centroid: tuple[float, float] = (math.nan, math.nan)
    shape: object | None = field(default=None, repr=False, compare=False)
    # the validated rings ((outer, holes), ...) in input coordinates and their modulus ratios
    # (None: all 1), kept so that out-of-plane properties (Iy, J) can be computed on demand
    polygons: tuple = field(default=(), repr=False, compare=False)
    polygon_weights: tuple | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("A", "I", "depth"):
            _positive(name, getattr(self, name))
        if not (isinstance(self.kappa, numbers.Real) and 0.0 < self.kappa <= 1.0):
            raise InputError(f"kappa = {self.kappa!r} is out of range: must be 0 < kappa <= 1")
        if not (self.y_bottom < 0.0 < self.y_top
                and math.isclose(self.y_top - self.y_bottom, self.depth, rel_tol=1e-9)):
            raise InputError(
                f"y_top = {self.y_top!r}, y_bottom = {self.y_bottom!r} are inconsistent: need "
                f"y_bottom < 0 < y_top and y_top - y_bottom = depth = {self.depth!r}")

    @property
    def has_shape(self) -> bool:
        """False for a section given only by its numbers: b(y) and Q(y) are then unknown."""
        return self.shape is not None

    def width(self, y):
        """Width b(y) at heights y (vectorised). At a height where b jumps (flange-web
        junction, hole edge) the smaller one-sided value is returned; 0 outside the section."""
        return self._shape_or_raise("width").width(np.asarray(y, dtype=float))

    def first_moment(self, y):
        """First moment Q(y) about the centroidal axis of the part above the cut at y."""
        return self._shape_or_raise("first_moment").first_moment(np.asarray(y, dtype=float))

    def area_above(self, y):
        """Area of the part of the section above the cut at y."""
        return self._shape_or_raise("area_above").area_above(np.asarray(y, dtype=float))

    def q_over_b(self, y):
        """Q(y) / b(y), so that tau = V * q_over_b / I. Zero where b = 0 (pointed extreme fibre).
        Without a shape, the rectangular-equivalent parabola tau = 1.5 V/A * 4 (y_top - y)
        (y - y_bottom) / depth^2 is used instead."""
        y = np.asarray(y, dtype=float)
        if self.shape is None:
            s = 4.0 * (self.y_top - y) * (y - self.y_bottom) / self.depth**2
            return 1.5 * (self.I / self.A) * np.clip(s, 0.0, None)
        b = self.shape.width(y)
        q = self.shape.first_moment(y)
        return np.divide(q, b, out=np.zeros_like(q), where=b > 0.0)

    def critical_heights(self) -> np.ndarray:
        """Sorted heights where the stress profile may peak or kink: extreme fibres, the
        centroid and every height where b(y) changes slope or jumps."""
        base = [self.y_bottom, 0.0, self.y_top]
        extra = self.shape.heights if self.shape is not None else []
        h = np.unique(np.concatenate([base, extra]))
        return h[(h >= self.y_bottom) & (h <= self.y_top)]

    @cached_property
    def Iy(self) -> float:
        """Second moment of area about the section's y axis through the centroid,
        integral (x - x_c)^2 dA in mm^4 (transformed for weighted polygons); computed on first use.
        Absent (AttributeError) for a section given by its properties only."""
        if isinstance(self.shape, _AnnulusShape):
            return self.I
        if not self.polygons:
            raise AttributeError(f"section {self.name!r} was given by its properties only: Iy is unknown")
        return _polygons_iy(self.polygons, self.polygon_weights, self.centroid)

    @cached_property
    def torsion(self):
        """St Venant torsion of the section (:class:`fea.torsion.TorsionConstant`: J, max shear
        per unit torque and where), computed on first use by :func:`fea.torsion.section_torsion`.
        Absent (AttributeError) for a section given by its properties only."""
        from .torsion import section_torsion

        return section_torsion(self)

    @property
    def J(self) -> float:
        """St Venant torsion constant (mm^4), ``torsion.J``."""
        return self.torsion.J

    def _shape_or_raise(self, what: str):
        if self.shape is None:
            raise InputError(
                f"section {self.name!r} was given by its properties only: {what}(y) is unknown; "
                "build it with polygon_section() or a shape constructor to get it"
            )
        return self.shape


class _PolygonShape:
    """Exact b(y), area and Q above a cut for oriented rings (outer CCW, holes CW), with y
    already measured from the centroid."""

    def __init__(self, start: np.ndarray, end: np.ndarray, weight: np.ndarray | None = None):
        # weight: each edge's polygon's modulus ratio, so b(y) is the transformed width
        self.heights = np.unique(np.concatenate([start[:, 1], end[:, 1]]))
        Y = self.heights
        k = np.arange(Y.size - 1)
        slanted = start[:, 1] != end[:, 1]
        p, q = start[slanted], end[slanted]
        direction = np.sign(q[:, 1] - p[:, 1])  # up-going edges bound the right side
        if weight is not None:
            direction = direction * weight[slanted]  # exact for weight 1: the unweighted sums stay bit-for-bit
        k_lo = np.searchsorted(Y, np.minimum(p[:, 1], q[:, 1]))
        k_hi = np.searchsorted(Y, np.maximum(p[:, 1], q[:, 1]))
        self.b_lo = np.zeros(k.size)
        self.b_hi = np.zeros(k.size)
        chunk = max(1, _EDGE_CHUNK_ENTRIES // max(k.size, 1))
        for s in range(0, p.shape[0], chunk):
            sl = slice(s, s + chunk)
            spans = (k[None, :] >= k_lo[sl, None]) & (k[None, :] < k_hi[sl, None])
            weight = spans * direction[sl, None]
            self.b_lo += np.sum(weight * _edge_x(p[sl], q[sl], Y[:-1]), axis=0)
            self.b_hi += np.sum(weight * _edge_x(p[sl], q[sl], Y[1:]), axis=0)
        np.clip(self.b_lo, 0.0, None, out=self.b_lo)
        np.clip(self.b_hi, 0.0, None, out=self.b_hi)
        self.piece_height = np.diff(Y)
        self.slope = (self.b_hi - self.b_lo) / self.piece_height
        full_area, full_moment = self._integrals(k, Y[:-1], Y[1:])
        self.area_from_top = np.concatenate([np.cumsum(full_area[::-1])[::-1][1:], [0.0]])
        self.area_from_bottom = np.concatenate([[0.0], np.cumsum(full_area)[:-1]])
        self.moment_from_top = np.concatenate([np.cumsum(full_moment[::-1])[::-1][1:], [0.0]])
        self.moment_from_bottom = np.concatenate([[0.0], np.cumsum(full_moment)[:-1]])
        self.total_area = float(np.sum(full_area))

    def _integrals(self, k, c, d):
        """Area and first moment about y = 0 of piece k between heights c and d."""
        Yk, b0, s = self.heights[k], self.b_lo[k], self.slope[k]
        uc, ud = c - Yk, d - Yk
        area = b0 * (ud - uc) + s * (ud**2 - uc**2) / 2.0
        moment = (Yk * b0 * (ud - uc) + (Yk * s + b0) * (ud**2 - uc**2) / 2.0
                  + s * (ud**3 - uc**3) / 3.0)
        return area, moment

    def _piece(self, y):
        Y = self.heights
        k = np.clip(np.searchsorted(Y, y, side="right") - 1, 0, Y.size - 2)
        inside = (y > Y[0]) & (y < Y[-1])
        return k, inside

    def width(self, y):
        Y = self.heights
        k, _ = self._piece(y)
        b = self.b_lo[k] + self.slope[k] * (y - Y[k])
        at_joint = (k >= 1) & (y == Y[k])
        b = np.where(at_joint, np.minimum(b, self.b_hi[k - 1]), b)
        return np.where((y >= Y[0]) & (y <= Y[-1]), b, 0.0)

    def first_moment(self, y):
        Y = self.heights
        k, inside = self._piece(y)
        upper, lower = self._integrals(k, y, Y[k + 1])[1], self._integrals(k, Y[k], y)[1]
        # Q above = -Q below (zero total first moment): take the smaller side for accuracy.
        q = np.where(y >= 0.0, upper + self.moment_from_top[k],
                     -(lower + self.moment_from_bottom[k]))
        return np.where(inside, q, 0.0)

    def area_above(self, y):
        Y = self.heights
        k, _ = self._piece(y)
        upper = self._integrals(k, y, Y[k + 1])[0] + self.area_from_top[k]
        a = np.where(y <= Y[0], self.total_area, upper)
        return np.where(y >= Y[-1], 0.0, a)

    def shear_integral(self) -> float:
        """integral of Q(y)^2 / b(y) dy over the depth (Gauss-Legendre on each piece)."""
        xi, w = _GAUSS_RULE
        h = self.piece_height[:, None]
        t = self.heights[:-1, None] + h * (xi[None, :] + 1.0) / 2.0
        b = self.b_lo[:, None] + self.slope[:, None] * (t - self.heights[:-1, None])
        q = self.first_moment(t)
        f = np.divide(q**2, b, out=np.zeros_like(q), where=b > 0.0)
        return float(np.sum(f * w[None, :] * h / 2.0))


def _edge_x(p, q, y):
    """x where edges p->q cross heights y (edges x heights), clamped to each edge."""
    t = (y[None, :] - p[:, 1:2]) / (q[:, 1:2] - p[:, 1:2])
    return p[:, 0:1] + np.clip(t, 0.0, 1.0) * (q[:, 0:1] - p[:, 0:1])


class _AnnulusShape:
    """Exact b(y) and Q(y) of a solid (r = 0) or hollow circle of outer radius R."""

    def __init__(self, R: float, r: float):
        self.R, self.r = R, r
        self.heights = np.array([-R, -r, r, R]) if r > 0.0 else np.array([-R, 0.0, R])

    def width(self, y):
        return 2.0 * (_sqrt_pos(self.R**2 - y**2) - _sqrt_pos(self.r**2 - y**2))

    def first_moment(self, y):
        return (2.0 / 3.0) * (_sqrt_pos(self.R**2 - y**2) ** 3 - _sqrt_pos(self.r**2 - y**2) ** 3)

    def area_above(self, y):
        def segment(rho):
            c = np.clip(y / rho, -1.0, 1.0)
            return rho**2 * (np.arccos(c) - c * np.sqrt(1.0 - c**2))
        return segment(self.R) - (segment(self.r) if self.r > 0.0 else 0.0)

    def shear_integral(self) -> float:
        def f(y):
            return self.first_moment(np.float64(y)) ** 2 / self.width(np.float64(y))
        stops = [0.0, self.r, self.R] if self.r > 0.0 else [0.0, self.R]
        half = sum(integrate.quad(f, a, b, epsabs=0.0, epsrel=1e-12, limit=200)[0]
                   for a, b in zip(stops[:-1], stops[1:]))
        return 2.0 * half


def _sqrt_pos(x):
    return np.sqrt(np.clip(x, 0.0, None))


def _positive(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} = {value!r} must be a real number (mm)")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"{name} = {v!r} is out of range: must be finite and > 0")
    return v


def _ring(label: str, points) -> np.ndarray:
    try:
        ring = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{label} must be a sequence of (x, y) points in mm: {exc}") from None
    if ring.ndim != 2 or ring.shape[1] != 2:
        raise InputError(f"{label} has shape {ring.shape}: expected (n, 2) points (x, y), n >= 3")
    if not np.all(np.isfinite(ring)):
        raise InputError(f"{label} contains non-finite coordinates: all must be finite (mm)")
    keep = np.any(ring != np.roll(ring, 1, axis=0), axis=1)  # drop repeats and closing point
    ring = ring[keep] if keep.any() else ring[:1]
    if ring.shape[0] < 3:
        raise InputError(f"{label} has {ring.shape[0]} distinct points: a ring needs at least 3")
    return ring


def _signed_area(ring: np.ndarray) -> float:
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _area_moments(start: np.ndarray, end: np.ndarray, weight: np.ndarray | None = None):
    """A, first moments and second moments (about the origin) by Green's theorem; with ``weight``
    (each edge's polygon's modulus ratio) the transformed ones, since every Green sum is per edge."""
    x0, y0, x1, y1 = start[:, 0], start[:, 1], end[:, 0], end[:, 1]
    cross = x0 * y1 - x1 * y0
    if weight is not None:
        cross = cross * weight
    area = np.sum(cross) / 2.0
    sx = np.sum((x0 + x1) * cross) / 6.0
    sy = np.sum((y0 + y1) * cross) / 6.0
    ixx = np.sum((y0**2 + y0 * y1 + y1**2) * cross) / 12.0
    return area, sx, sy, ixx


def _polygons_iy(polygons, weights, centroid) -> float:
    """integral (x - x_c)^2 dA of oriented-or-not rings: Green's theorem on the rings turned by
    +90 degrees ((x, y) -> (-y, x) keeps the orientation and makes x the new height)."""
    total = 0.0
    for k, (outer, holes) in enumerate(polygons):
        weight = 1.0 if weights is None else weights[k]
        for i, ring in enumerate([outer, *holes]):
            ring = np.asarray(ring, dtype=float) - np.asarray(centroid)
            if (_signed_area(ring) > 0) != (i == 0):
                ring = ring[::-1]
            turned = np.column_stack([-ring[:, 1], ring[:, 0]])
            total += weight * _area_moments(turned, np.roll(turned, -1, axis=0))[3]
    return float(total)


def polygon_section(outer, holes=(), name: str = "polygon") -> Section:
    """Section of a simple polygon ``outer`` with polygonal ``holes`` ((x, y) points in mm,
    either orientation, closing point optional). Bending is about the horizontal centroidal
    axis; y is the depth coordinate. Invalid geometry raises ``ValueError``."""
    return compound_section([(outer, holes)], name=name)


def compound_section(polygons, name: str = "compound", weights=None) -> Section:
    """Section made of several disjoint polygons ``[(outer, holes), ...]`` bending together
    (e.g. the two prongs of a fork cut across): widths, areas and Q add at each height.

    ``weights`` (one finite float > 0 per polygon, default all 1) are the polygons' modulus ratios
    to the reference material: A, I, centroid, b(y), Q(y) and kappa are then the transformed
    section's (module docstring), and stresses recovered from it are the reference material's."""
    polygons = list(polygons)
    if not polygons:
        raise InputError(f"section {name!r} has no polygons: need at least one (outer, holes)")
    ratios = _weights(weights, len(polygons))
    all_rings, shapes = [], []
    for k, (outer, holes) in enumerate(polygons):
        label = name if len(polygons) == 1 else f"{name}[{k}]"
        rings = [_ring("outer", outer)] + [_ring(f"holes[{i}]", h) for i, h in enumerate(holes)]
        poly = shapely.Polygon(rings[0], rings[1:])
        span = float(np.ptp(np.vstack(rings), axis=0).max())
        hull_area = shapely.MultiPoint(rings[0]).convex_hull.area
        if hull_area <= 1e-12 * span**2:
            raise InputError(f"polygon {label!r} has outer area {hull_area:.3g} mm^2 (collinear points): "
                             f"must be > 1e-12 * extent^2 = {1e-12 * span**2:.3g} mm^2")
        if not poly.is_valid:
            raise InputError(
                f"polygon {label!r} is invalid ({shapely.is_valid_reason(poly)}): the outer "
                "ring must not cross itself and holes must lie inside it without overlapping"
            )
        if poly.area <= 1e-12 * span**2:
            raise InputError(f"polygon {label!r} has area {poly.area:.3g} mm^2 after removing holes: "
                             "must be > 0")
        all_rings.append(rings)
        shapes.append(poly)
    if len(shapes) > 1:
        union = shapely.unary_union(shapes)
        if not np.isclose(union.area, sum(p.area for p in shapes), rtol=1e-9):
            raise InputError(f"section {name!r}: its polygons overlap; they must be disjoint")
    oriented = [r if (_signed_area(r) > 0) == (i == 0) else r[::-1]
                for rings in all_rings for i, r in enumerate(rings)]
    start = np.vstack(oriented)
    end = np.vstack([np.roll(r, -1, axis=0) for r in oriented])
    edge_weight = None if ratios is None else np.concatenate(
        [np.full(sum(len(r) for r in rings), w) for rings, w in zip(all_rings, ratios)])
    reference = all_rings[0][0].mean(axis=0)  # shift twice so I does not suffer cancellation
    area, sx, sy, _ = _area_moments(start - reference, end - reference, edge_weight)
    centroid = reference + np.array([sx, sy]) / area
    start, end = start - centroid, end - centroid
    area, _, _, inertia = _area_moments(start, end, edge_weight)
    shape = _PolygonShape(start, end, edge_weight)
    gap = np.flatnonzero((shape.b_lo <= 0.0) & (shape.b_hi <= 0.0))
    if gap.size:
        y0, y1 = shape.heights[gap[0]], shape.heights[gap[0] + 1]
        raise InputError(
            f"section {name!r} is not connected across its depth (zero width between y = {y0:.4g} "
            f"and {y1:.4g} mm from the centroid): its parts cannot bend as one beam section"
        )
    kappa = inertia**2 / (area * shape.shear_integral())
    y_bottom, y_top = float(shape.heights[0]), float(shape.heights[-1])
    kept = tuple((_frozen(rings[0]), tuple(_frozen(r) for r in rings[1:])) for rings in all_rings)
    return Section(name=name, A=float(area), I=float(inertia), depth=y_top - y_bottom,
                   kappa=float(kappa), y_top=y_top, y_bottom=y_bottom,
                   centroid=(float(centroid[0]), float(centroid[1])), shape=shape, polygons=kept,
                   polygon_weights=None if ratios is None else tuple(float(w) for w in ratios))


def _frozen(ring: np.ndarray) -> tuple:
    return tuple((float(x), float(y)) for x, y in ring)


def _weights(weights, n: int) -> np.ndarray | None:
    """Validated modulus ratios, or None when all are 1 (the unweighted, bit-for-bit path)."""
    if weights is None:
        return None
    try:
        values = list(weights)
    except TypeError:
        raise InputTypeError(f"weights = {weights!r} must be a sequence of {n} real numbers "
                             "(one modulus ratio per polygon)") from None
    if len(values) != n:
        raise InputError(f"weights has {len(values)} entries: need exactly one per polygon ({n})")
    for k, w in enumerate(values):
        if isinstance(w, bool) or not isinstance(w, numbers.Real):
            raise InputTypeError(f"weights[{k}] = {w!r} must be a real number (modulus ratio)")
        if not (math.isfinite(w) and w > 0.0):
            raise InputError(f"weights[{k}] = {w!r} is out of range: must be finite and > 0")
    ratios = np.array(values, dtype=float)
    return None if np.all(ratios == 1.0) else ratios


def rectangle(b: float, h: float, name: str | None = None) -> Section:
    """Solid b (width, x) by h (depth, y) rectangle, centred on the origin."""
    b, h = _positive("b", b), _positive("h", h)
    pts = [(-b / 2, -h / 2), (b / 2, -h / 2), (b / 2, h / 2), (-b / 2, h / 2)]
    return polygon_section(pts, name=name or f"rectangle {b:g}x{h:g}")


def hollow_rectangle(b: float, h: float, t_side: float, t_top: float | None = None,
                     name: str | None = None) -> Section:
    """Rectangular tube b x h (outer) with side walls t_side and top/bottom walls t_top
    (default t_side), centred on the origin."""
    b, h, t_side = _positive("b", b), _positive("h", h), _positive("t_side", t_side)
    t_top = t_side if t_top is None else _positive("t_top", t_top)
    if 2 * t_side >= b:
        raise InputError(f"t_side = {t_side!r} is out of range: must be < b/2 = {b / 2:g}")
    if 2 * t_top >= h:
        raise InputError(f"t_top = {t_top!r} is out of range: must be < h/2 = {h / 2:g}")
    bi, hi = b - 2 * t_side, h - 2 * t_top
    outer = [(-b / 2, -h / 2), (b / 2, -h / 2), (b / 2, h / 2), (-b / 2, h / 2)]
    hole = [(-bi / 2, -hi / 2), (bi / 2, -hi / 2), (bi / 2, hi / 2), (-bi / 2, hi / 2)]
    return polygon_section(outer, [hole], name=name or f"hollow rectangle {b:g}x{h:g}")


def i_beam(b_flange: float, h: float, t_flange: float, t_web: float,
           name: str | None = None) -> Section:
    """Doubly symmetric I-section: overall depth h, flanges b_flange x t_flange, web t_web."""
    b, h = _positive("b_flange", b_flange), _positive("h", h)
    tf, tw = _positive("t_flange", t_flange), _positive("t_web", t_web)
    if 2 * tf >= h:
        raise InputError(f"t_flange = {tf!r} is out of range: must be < h/2 = {h / 2:g}")
    if tw >= b:
        raise InputError(f"t_web = {tw!r} is out of range: must be < b_flange = {b:g}")
    yf, xw, xb = h / 2 - tf, tw / 2, b / 2
    pts = [(-xb, -h / 2), (xb, -h / 2), (xb, -yf), (xw, -yf), (xw, yf), (xb, yf), (xb, h / 2),
           (-xb, h / 2), (-xb, yf), (-xw, yf), (-xw, -yf), (-xb, -yf)]
    return polygon_section(pts, name=name or f"I-beam {b:g}x{h:g}")


def circle(d: float, name: str | None = None) -> Section:
    """Solid circle of diameter d (exact, not a polygon): kappa = 9/10."""
    return hollow_circle(d, 0.0, name=name or f"circle d{_positive('d', d):g}")


def hollow_circle(d_outer: float, d_inner: float, name: str | None = None) -> Section:
    """Circular tube (exact); d_inner = 0 gives the solid circle."""
    R = _positive("d_outer", d_outer) / 2
    if not (isinstance(d_inner, numbers.Real) and 0.0 <= d_inner < d_outer):
        raise InputError(f"d_inner = {d_inner!r} is out of range: must be 0 <= d_inner < "
                         f"d_outer = {d_outer:g}")
    r = float(d_inner) / 2
    shape = _AnnulusShape(R, r)
    area, inertia = math.pi * (R**2 - r**2), math.pi * (R**4 - r**4) / 4
    kappa = inertia**2 / (area * shape.shear_integral())
    return Section(name=name or f"tube d{2 * R:g}/{2 * r:g}", A=area, I=inertia, depth=2 * R,
                   kappa=kappa, y_top=R, y_bottom=-R, centroid=(0.0, 0.0), shape=shape)


def from_properties(A: float, I: float, depth: float, kappa: float = 5 / 6,
                    name: str = "section", y_top: float | None = None) -> Section:
    """Section known only by its numbers. ``y_top`` is the top fibre's height above the
    centroid (default depth/2). Q(y), b(y) are unknown: stress recovery then uses the
    rectangular-equivalent shear parabola and reports that it did."""
    A, I, depth = _positive("A", A), _positive("I", I), _positive("depth", depth)
    y_top = depth / 2 if y_top is None else float(y_top)
    if not (0.0 < y_top < depth):
        raise InputError(f"y_top = {y_top!r} is out of range: must be 0 < y_top < depth = "
                         f"{depth:g}")
    y_bottom = y_top - depth
    largest = A * y_top * -y_bottom  # all area lumped at the two extreme fibres
    if I > largest:
        raise InputError(f"I = {I!r} mm^4 is out of range: cannot exceed A * y_top * |y_bottom| "
                         f"= {largest:.6g} mm^4 for this A, depth and y_top")
    return Section(name=name, A=A, I=I, depth=depth, kappa=float(kappa), y_top=y_top,
                   y_bottom=y_bottom)
