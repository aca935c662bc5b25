"""St Venant torsion of a polygon section with polygon holes: J and the peak shear stress per torque.

Warping-function formulation (Timoshenko & Goodier, Theory of Elasticity, ch. 10), coordinates x, y
from the centroid. The warping omega satisfies

    laplacian(omega) = 0 in the section,   d omega / dn = y n_x - x n_y on every boundary (holes too),

and, with the twist rate theta = T / (G J), the shear stresses are tau_xz = G theta (omega_x - y),
tau_yz = G theta (omega_y + x). Torque equilibrium gives

    J = integral (x^2 + y^2 + x omega_y - y omega_x) dA = Ip - a(omega, omega),

where Ip = Ix + Iy is the polar moment and a(u, v) = integral grad u . grad v dA. (The integral of
x omega_y - y omega_x is minus the warping energy, so J <= Ip, with equality for circles and annuli.)
The weak form needs no boundary integral: by the divergence theorem the Neumann data are the load
b(v) = integral (y v_x - x v_y) dA. It is solved with quadratic (P2) triangles on a Triangle mesh
(``fea.continuum.meshing.mesh_polygon``), omega pinned at one node (the Neumann problem fixes omega
up to a constant, which changes neither J nor tau). Holes need no extra constants in this
formulation: the Neumann condition holds on each hole's boundary as on the outer one. The Galerkin
solution underestimates the warping energy, so the computed J converges from above.

Mesh: maximum edge h = t / ``elements_across`` with t = 2 A / P (A area, P perimeter including
holes; t is the wall thickness of a thin wall, a quarter of the side of a square). The default
``elements_across = 5`` gives J within 0.01 % of the series on rectangles of aspect 1, 2 and 10
(measured +5e-5, +4e-5, +2e-5; ellipse and circle as polygons 3e-5, the rest is the polygon's own
difference from the curve) and converges as h^2 from above; ``bench/torsion.py`` prints the table.
The peak shear is the largest |tau| / T sampled at every element's vertices and edge midpoints; it
converges as h^2 on smooth and convex boundaries (rectangles: +0.45 %, -0.04 %, -0.002 % at the
default) but grows without bound at a re-entrant (concave) corner, where the elastic stress is
singular: there it is the value of the mesh used, not a limit (a thin box's hole corners read more
than twice Bredt's wall shear, growing with refinement).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import shapely

from .errors import InputError

__all__ = ["TorsionConstant", "saint_venant", "saint_venant_many", "section_torsion", "section_torsions",
           "DEFAULT_ELEMENTS_ACROSS", "OutOfPlaneSection", "with_out_of_plane"]

DEFAULT_ELEMENTS_ACROSS = 5
# reference-triangle points where the shear is sampled: the P2 element's nodes
_SAMPLES = np.array([[0.0, 1.0, 0.0, 0.5, 0.5, 0.0], [0.0, 0.0, 1.0, 0.0, 0.5, 0.5]])


@dataclass(frozen=True)
class TorsionConstant:
    """St Venant torsion of one section.

    ``J`` (mm^4) torsion constant (T = G J theta); ``shear_per_torque`` (1/mm^3) the largest shear
    stress per unit torque, tau_max = shear_per_torque * T; ``max_location`` (x, y) where it occurs, in
    the input coordinates; ``polar_moment`` Ix + Iy about the centroid (mm^4); ``centroid``;
    ``mesh_size`` (mm) and ``elements`` of the mesh used (0 for a closed form).
    """

    J: float
    shear_per_torque: float
    max_location: tuple[float, float]
    polar_moment: float
    centroid: tuple[float, float]
    mesh_size: float
    elements: int


def _check_mesh_arguments(elements_across, mesh_size) -> tuple[float, float | None]:
    if isinstance(elements_across, bool) or not (isinstance(elements_across, (int, float))
                                                 and math.isfinite(elements_across) and elements_across > 0):
        raise InputError(f"elements_across = {elements_across!r} is out of range: must be a finite number > 0")
    if mesh_size is not None and (isinstance(mesh_size, bool) or not isinstance(mesh_size, (int, float))
                                  or not (math.isfinite(mesh_size) and mesh_size > 0)):
        raise InputError(f"mesh_size = {mesh_size!r} mm is out of range: must be finite and > 0")
    return float(elements_across), None if mesh_size is None else float(mesh_size)


def saint_venant(outer, holes=(), *, elements_across: float = DEFAULT_ELEMENTS_ACROSS,
                 mesh_size: float | None = None) -> TorsionConstant:
    """St Venant torsion of the simple polygon ``outer`` with polygon ``holes`` ((x, y) mm, either
    orientation, closing point optional). ``mesh_size`` (mm) overrides the default maximum element
    edge 2A/P / ``elements_across`` (module docstring). Results are cached per polygon."""
    return saint_venant_many([(outer, holes)], elements_across=elements_across, mesh_size=mesh_size)[0]


def saint_venant_many(polygons, *, elements_across: float = DEFAULT_ELEMENTS_ACROSS,
                      mesh_size: float | None = None) -> list[TorsionConstant]:
    """:func:`saint_venant` of each (outer, holes) of ``polygons``. The ones not cached yet are solved
    together, as one system of disjoint meshes: the same meshes and solutions as one by one (each
    block is its own polygon's), without scikit-fem's fixed cost per problem (~7 ms, most of the
    time of a small section)."""
    across, size = _check_mesh_arguments(elements_across, mesh_size)
    keys = [(_key("outer", outer), tuple(_key(f"holes[{i}]", h) for i, h in enumerate(holes)), across, size)
            for outer, holes in polygons]
    found = {k: _CACHE[k] for k in keys if k in _CACHE}
    missing = list(dict.fromkeys(k for k in keys if k not in found))
    if missing:
        found.update(zip(missing, _solve([k[:2] for k in missing], across, size)))
        for k in missing:
            _CACHE[k] = found[k]
        while len(_CACHE) > CACHE_SIZE:  # the oldest first
            del _CACHE[next(iter(_CACHE))]
    return [found[k] for k in keys]


def clear_cache() -> None:
    """Forget every cached result (``bench/torsion.py`` times them afresh)."""
    _CACHE.clear()


# (outer, holes, elements_across, mesh_size) -> TorsionConstant, oldest first
_CACHE: dict = {}
CACHE_SIZE = 4096


def _key(label, ring) -> tuple:
    """The ring as a tuple of (x, y) floats without a repeated closing point (the cache key)."""
    try:
        points = np.asarray(ring, dtype=float)
    except (TypeError, ValueError):
        points = np.zeros((0, 0))
    if points.ndim != 2 or points.shape[1] != 2 or not np.all(np.isfinite(points)):
        raise InputError(f"{label} = {ring!r} must be a sequence of finite (x, y) points in mm")
    if len(points) > 1 and np.array_equal(points[0], points[-1]):
        points = points[:-1]
    if len(points) < 3:
        raise InputError(f"{label} has {len(points)} distinct points: a ring needs at least 3")
    return tuple((float(x), float(y)) for x, y in points)


def _solve(keys, elements_across, mesh_size) -> list[TorsionConstant]:
    """The warping problem of every (outer, holes) of ``keys`` on one mesh of disjoint parts (each
    polygon's mesh about its own centroid), omega pinned at each part's first node; J, the polar
    moment and the peak shear summed and searched part by part."""
    from skfem import Basis, ElementTriP2, MeshTri

    from .continuum.meshing import mesh_polygon
    from .continuum.solve import MINIMUM_DEGREE, solve_constrained

    meshes, centroids, sizes = [], [], []
    for outer, holes in keys:
        region = shapely.Polygon(outer, holes)
        if not region.is_valid or region.area <= 0.0:
            raise InputError(f"torsion section is invalid ({shapely.is_valid_reason(region)}): the outer ring must "
                             "not cross itself and holes must lie inside it without overlapping")
        centroid = np.array(region.centroid.coords[0])
        rings = [np.asarray(r, dtype=float) - centroid for r in (outer, *holes)]
        h = mesh_size if mesh_size is not None else 2.0 * region.area / region.length / elements_across
        meshes.append(mesh_polygon(rings[0], rings[1:], h=h))
        centroids.append(centroid)
        sizes.append(h)
    nodes = np.cumsum([0] + [m.p.shape[1] for m in meshes])
    cells = np.cumsum([0] + [m.t.shape[1] for m in meshes])
    mesh = MeshTri(np.hstack([m.p for m in meshes]), np.hstack([m.t + n for m, n in zip(meshes, nodes)]))
    part_of_cell = np.repeat(np.arange(len(meshes)), np.diff(cells))
    basis = Basis(mesh, ElementTriP2())
    part_of_dof = np.empty(basis.N, dtype=np.int64)
    part_of_dof[basis.element_dofs] = part_of_cell[None, :]
    laplace, warping_load, polar_moment = _forms()
    stiffness = laplace.assemble(basis)
    # a P2 vertex's dof is its node's index: each part's first node pins its warping's constant
    # many parts: PARDISO where installed (SuperLU took 1.5-2x longer on 200 parts); one small part:
    # SuperLU, without PARDISO's fixed cost per call
    omega, _ = solve_constrained(stiffness, warping_load.assemble(basis), nodes[:-1],
                                 solver="superlu" if len(meshes) == 1 else "auto", ordering=MINIMUM_DEGREE)
    parts = len(meshes)
    polar = np.bincount(part_of_cell, polar_moment.elemental(basis), parts)  # exact: P2 quadrature
    J = polar - np.bincount(part_of_dof, omega * (stiffness @ omega), parts)
    sampler = Basis(mesh, ElementTriP2(), quadrature=(_SAMPLES, np.full(_SAMPLES.shape[1], 1.0 / 12.0)))
    d_omega = sampler.interpolate(omega).grad
    x, y = np.asarray(sampler.global_coordinates())
    tau = np.hypot(d_omega[0] - y, d_omega[1] + x) / J[part_of_cell][:, None]
    out = []
    for k in range(parts):
        cut = slice(cells[k], cells[k + 1])
        e, q = np.unravel_index(int(np.argmax(tau[cut])), tau[cut].shape)
        e += cells[k]
        out.append(TorsionConstant(J=float(J[k]), shear_per_torque=float(tau[e, q]),
                                   max_location=(float(x[e, q] + centroids[k][0]), float(y[e, q] + centroids[k][1])),
                                   polar_moment=float(polar[k]),
                                   centroid=(float(centroids[k][0]), float(centroids[k][1])),
                                   mesh_size=float(sizes[k]), elements=int(meshes[k].t.shape[1])))
    return out


@functools.cache
def _forms():
    """The Laplacian, the warping load b(v) and the polar moment (scikit-fem imported on first use)."""
    from skfem import BilinearForm, Functional, LinearForm
    from skfem.helpers import dot, grad

    @BilinearForm
    def laplace(u, v, w):
        return dot(grad(u), grad(v))

    @LinearForm
    def warping_load(v, w):
        x, y = w.x
        return y * grad(v)[0] - x * grad(v)[1]

    @Functional
    def polar_moment(w):
        x, y = w.x
        return x * x + y * y

    return laplace, warping_load, polar_moment


def _is_annulus(section) -> bool:
    """A (hollow) circle, ``fea.sections._AnnulusShape``: its torsion is the closed form."""
    shape = getattr(section, "shape", None)
    return hasattr(shape, "R") and hasattr(shape, "r")


def section_torsion(section, *, elements_across: float = DEFAULT_ELEMENTS_ACROSS) -> TorsionConstant:
    """Torsion of a :class:`fea.sections.Section`: exact for a (hollow) circle, else from its polygons.

    A section of several disjoint polygons (``compound_section``) is twisted as parts joined only at
    the beam's ends: each part warps freely, so J = sum of n_k J_k (n_k the parts' modulus ratios, which
    are also their shear-modulus ratios when the materials share one Poisson's ratio) and the peak
    shear per torque is the largest of n_k * tau_k / J. Raises AttributeError for a section given by
    its properties only (so ``hasattr(section, "J")`` is False for it).
    """
    if _is_annulus(section):
        shape = section.shape
        J = 2.0 * section.I
        cx, cy = section.centroid
        return TorsionConstant(J=J, shear_per_torque=shape.R / J, max_location=(cx + shape.R, cy), polar_moment=J,
                               centroid=(cx, cy), mesh_size=0.0, elements=0)
    polygons = getattr(section, "polygons", ())
    if not polygons:
        raise AttributeError(f"section {getattr(section, 'name', section)!r} was given by its properties only: "
                             "its torsion constant J is unknown (give J, or build it from polygons)")
    weights = section.polygon_weights or (1.0,) * len(polygons)
    parts = [saint_venant(outer, holes, elements_across=elements_across) for outer, holes in polygons]
    if len(parts) == 1 and weights[0] == 1.0:
        return parts[0]
    J = sum(w * p.J for w, p in zip(weights, parts))
    k = int(np.argmax([w * p.shear_per_torque * p.J for w, p in zip(weights, parts)]))
    return TorsionConstant(J=float(J), shear_per_torque=float(weights[k] * parts[k].shear_per_torque * parts[k].J / J),
                           max_location=parts[k].max_location, polar_moment=float(section.I + section.Iy),
                           centroid=tuple(section.centroid), mesh_size=min(p.mesh_size for p in parts),
                           elements=sum(p.elements for p in parts))


def section_torsions(sections, *, elements_across: float = DEFAULT_ELEMENTS_ACROSS) -> list[TorsionConstant]:
    """:func:`section_torsion` of each of ``sections``, their polygons solved together
    (:func:`saint_venant_many`): for the many stations of a frame."""
    saint_venant_many([ring for section in sections if not _is_annulus(section)
                       for ring in getattr(section, "polygons", ())], elements_across=elements_across)
    return [section_torsion(section, elements_across=elements_across) for section in sections]


@dataclass(frozen=True)
class OutOfPlaneSection:
    """A beam section with its out-of-plane properties attached: ``Iy`` (mm^4, about the section's
    y axis through the centroid), ``J`` (mm^4) and ``shear_per_torque`` (1/mm^3, None if unknown).
    Every other attribute (A, I, kappa, y_top, q_over_b, ...) is the wrapped section's."""

    section: object
    Iy: float
    J: float
    shear_per_torque: float | None = None

    def __getattr__(self, name):
        if name.startswith("__") or name == "section":
            raise AttributeError(name)
        return getattr(self.section, name)


def with_out_of_plane(section, Iy: float | None = None, J: float | None = None,
                      shear_per_torque: float | None = None) -> OutOfPlaneSection:
    """``section`` with Iy and J attached for :func:`fea.out_of_plane.solve_out_of_plane`.

    Values not given are taken from the section (a polygon or circle ``fea.sections.Section``
    computes them: Iy exactly, J by :func:`section_torsion`); a section that has neither them nor
    its polygons is refused naming the missing value."""
    name = getattr(section, "name", type(section).__name__)
    values = {}
    for key, given in (("Iy", Iy), ("J", J)):
        if given is None:
            try:
                given = getattr(section, key)
            except AttributeError:
                raise InputError(f"section {name!r} has no {key}: give {key} (mm^4) or build the section "
                                 "from polygons") from None
        if isinstance(given, bool) or not isinstance(given, (int, float)) or not (math.isfinite(given) and given > 0):
            raise InputError(f"{key} = {given!r} mm^4 of section {name!r} is out of range: must be finite and > 0")
        values[key] = float(given)
    if shear_per_torque is None and J is None:
        torsion = getattr(section, "torsion", None)
        shear_per_torque = getattr(torsion, "shear_per_torque", None)
    return OutOfPlaneSection(section, values["Iy"], values["J"], shear_per_torque)
