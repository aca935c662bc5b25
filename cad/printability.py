"""Print-readiness checks of one triangle mesh in its print orientation (+z up, bed below).

Every check takes a ``trimesh.Trimesh`` (build it with ``process=False``; topology is read from
vertex indices as given, so weld a triangle-soup STL with ``mesh.merge_vertices()`` first) and a
:class:`PrintSettings`, and returns a :class:`CheckResult`. :func:`check_printability` runs them
all. Lengths in mm, areas mm^2, volumes mm^3, mass g, angles in degrees at this interface.

Checks (pass rule): closed (no edge used by one face), manifold_edges (every edge used by exactly
two faces), winding (neighbours wound oppositely and volume > 0), positive_volume, single_shell
(one body; inside-out shells enclosed by a body are voids), degenerate_faces, min_wall_thickness
and thin_wall_area (ray thickness >= perimeters x nozzle), min_hole_diameter, overhang_area
(<= max_support_area), first_layer_area (>= min_first_layer_area), fits_build_volume, and the
informational estimated_mass / filament_length (fail only when the volume is not positive).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import shapely
import trimesh
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from linkfinger.cad.errors import InputError
from linkfinger.cad.orientation import (
    OrientationChoice,
    OrientationWeights,
    build_volume_ratio,
    choose_orientation,
    first_layer_area,
    overhang_mask,
    posed,
    support_volume,
)
from linkfinger.cad.print_settings import PrintSettings, PrintSettingsError, _require_range  # noqa: F401 (re-exported)
from linkfinger.cad.wall_thickness import WallThickness, measure_wall_thickness, ray_intersector  # noqa: F401 (re-exported)

#: A face is degenerate when two of its vertex indices coincide or its height (2 x area / longest
#: edge) is below this: 1 nm is far below any printable feature yet well above float64 rounding
#: of coordinates of a 250 mm part (~1e-13 mm).
DEGENERATE_HEIGHT = 1e-6


class MeshInputError(InputError):
    """The object handed to a check is not a usable triangle mesh."""


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one check. ``value``/``limit`` are None when not measurable / not applicable."""

    name: str
    value: float | None
    limit: float | None
    unit: str
    passed: bool
    detail: str

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class PrintabilityReport:
    checks: tuple[CheckResult, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def __getitem__(self, name: str) -> CheckResult:
        for check in self.checks:
            if check.name == name:
                return check
        raise KeyError(f"no check named {name!r}; have {[c.name for c in self.checks]}")

    def to_dict(self) -> dict:
        return {"passed": self.passed, "checks": [c.to_dict() for c in self.checks]}


def _require_mesh(mesh) -> None:
    if not isinstance(mesh, trimesh.Trimesh):
        raise MeshInputError(f"mesh = {type(mesh).__name__} must be a trimesh.Trimesh")
    if len(mesh.faces) == 0:
        raise MeshInputError("mesh has 0 faces; need at least 4 to enclose a solid")
    if not np.isfinite(mesh.vertices).all():
        raise MeshInputError("mesh.vertices contain NaN/inf; all coordinates must be finite")


def _result(name, value, limit, unit, passed, detail) -> CheckResult:
    value = None if value is None else float(value)
    return CheckResult(name, value, None if limit is None else float(limit), unit, bool(passed), detail)


# ---------------------------------------------------------------- topology
def _edge_groups(mesh):
    """Per undirected edge: use count and sum of orientation signs (0 when wound oppositely)."""
    directed = mesh.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2).astype(np.int64)
    low, high = directed.min(axis=1), directed.max(axis=1)
    _, inverse, counts = np.unique(low * (int(high.max()) + 1) + high, return_inverse=True, return_counts=True)
    signs = np.bincount(inverse, np.where(directed[:, 0] < directed[:, 1], 1, -1), minlength=len(counts))
    return counts, signs, inverse


def check_closed(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    _require_mesh(mesh)
    counts, _, _ = _edge_groups(mesh)
    open_edges = int(np.count_nonzero(counts == 1))
    duplicates = len(mesh.vertices) - len(np.unique(mesh.vertices, axis=0))
    hint = f"; {duplicates} duplicate vertex positions: weld with merge_vertices()" if open_edges and duplicates else ""
    return _result("closed", open_edges, 0, "edges", open_edges == 0,
                   f"{open_edges} boundary edges (used by one face only){hint}")


def check_manifold_edges(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    _require_mesh(mesh)
    counts, _, _ = _edge_groups(mesh)
    bad = int(np.count_nonzero(counts != 2))
    return _result("manifold_edges", bad, 0, "edges", bad == 0,
                   f"{bad} of {len(counts)} edges not shared by exactly two faces "
                   f"({int(np.count_nonzero(counts > 2))} shared by more)")


def _signed_face_volumes(mesh) -> np.ndarray:
    # relative to the bounding-box centre to limit cancellation on parts far from the origin
    tri = mesh.triangles - mesh.bounds.mean(axis=0)
    return np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0


def check_winding(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    _require_mesh(mesh)
    counts, signs, _ = _edge_groups(mesh)
    inconsistent = int(np.count_nonzero((counts == 2) & (signs != 0)))
    volume = float(_signed_face_volumes(mesh).sum())
    passed = inconsistent == 0 and volume > 0
    return _result("winding", inconsistent, 0, "edges", passed,
                   f"{inconsistent} edges whose two faces run the same way; signed volume "
                   f"{volume:.6g} mm^3 ({'outward' if volume > 0 else 'inward'} normals)")


def check_positive_volume(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    _require_mesh(mesh)
    volume = float(_signed_face_volumes(mesh).sum())
    return _result("positive_volume", volume, 0, "mm^3", volume > 0, "signed volume of the surface")


def _winding_numbers(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Generalised winding number of closed surfaces at points (Van Oosterom-Strackee solid angles)."""
    a, b, c = (triangles[None, :, k, :] - points[:, None, :] for k in range(3))
    la, lb, lc = (np.linalg.norm(v, axis=2) for v in (a, b, c))
    numerator = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
    denominator = (la * lb * lc + np.einsum("pfi,pfi->pf", a, b) * lc
                   + np.einsum("pfi,pfi->pf", a, c) * lb + np.einsum("pfi,pfi->pf", b, c) * la)
    return (2.0 * np.arctan2(numerator, denominator)).sum(axis=1) / (4.0 * np.pi)


def shell_analysis(mesh: trimesh.Trimesh):
    """Label edge-connected shells; return (face labels, shell volumes, shell is an enclosed void).

    A shell with negative volume whose points lie inside the positive shells (winding number
    > 1/2) is an internal void of a hollow part, not a loose body.
    """
    _require_mesh(mesh)
    _, _, inverse = _edge_groups(mesh)
    face_of_edge = np.repeat(np.arange(len(mesh.faces)), 3)
    first_face = np.full(inverse.max() + 1, -1)
    first_face[inverse[::-1]] = face_of_edge[::-1]
    n = len(mesh.faces)
    graph = coo_matrix((np.ones(len(inverse)), (face_of_edge, first_face[inverse])), shape=(n, n))
    n_shells, labels = connected_components(graph, directed=False)
    volumes = np.bincount(labels, _signed_face_volumes(mesh), minlength=n_shells)
    is_void = np.zeros(n_shells, dtype=bool)
    solid = mesh.triangles[np.isin(labels, np.flatnonzero(volumes > 0))]
    inverted = np.flatnonzero(volumes < 0)
    if len(solid) and len(inverted):
        probes = mesh.triangles_center[np.unique(labels, return_index=True)[1][inverted]]
        batch = max(1, 2_000_000 // len(solid))  # bounds the (probes x faces x 3) temporaries
        winding = np.concatenate([_winding_numbers(probes[i:i + batch], solid)
                                  for i in range(0, len(probes), batch)])
        is_void[inverted] = winding > 0.5
    return labels, volumes, is_void


def check_single_shell(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    _, volumes, is_void = shell_analysis(mesh)
    bodies = int(np.count_nonzero(~is_void))
    return _result("single_shell", bodies, 1, "shells", bodies == 1,
                   f"{len(volumes)} shells: {bodies} bodies, {int(is_void.sum())} enclosed voids; "
                   f"shell volumes {np.round(volumes, 3).tolist()[:10]} mm^3")


def check_degenerate_faces(mesh: trimesh.Trimesh, settings: PrintSettings | None = None,
                           tolerance: float = DEGENERATE_HEIGHT) -> CheckResult:
    _require_mesh(mesh)
    _require_range("tolerance", tolerance, 0.0, 1.0)
    f = mesh.faces
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0])
    tri = mesh.triangles
    double_area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    longest = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
    flat = double_area <= tolerance * np.maximum(longest, tolerance)
    bad = int(np.count_nonzero(repeated | flat))
    return _result("degenerate_faces", bad, 0, "faces", bad == 0,
                   f"{int(repeated.sum())} faces with a repeated vertex, {int((flat & ~repeated).sum())} "
                   f"with height < {tolerance:g} mm")


def check_wall_thickness(mesh: trimesh.Trimesh,
                         settings: PrintSettings | None = None) -> tuple[CheckResult, CheckResult]:
    """(min_wall_thickness, thin_wall_area) against perimeters x nozzle diameter."""
    settings = settings or PrintSettings()
    limit = settings.min_wall_thickness
    _require_mesh(mesh)
    wall = measure_wall_thickness(mesh, limit)
    note = f"{wall.samples} rays ({wall.engine}), {wall.missed} missed the far wall"
    minimum = _result("min_wall_thickness", wall.minimum, limit, "mm",
                      wall.minimum is not None and wall.minimum >= limit,
                      note if wall.minimum is not None else f"not measurable: {note} (mesh open?)")
    share = 100.0 * wall.thin_area / max(wall.sampled_area, 1e-300)
    thin = _result("thin_wall_area", wall.thin_area, 0.0, "mm^2", wall.minimum is not None and wall.thin_area == 0,
                   f"{share:.2f} % of the sampled surface is thinner than {limit:g} mm")
    return minimum, thin


def check_overhang(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    settings = settings or PrintSettings()
    _require_mesh(mesh)
    mask = overhang_mask(mesh, settings.max_overhang_angle, settings.layer_height)
    area = float(mesh.area_faces[mask].sum())
    return _result("overhang_area", area, settings.max_support_area, "mm^2", area <= settings.max_support_area,
                   f"{int(mask.sum())} faces steeper than {settings.max_overhang_angle:g} deg from vertical "
                   f"off the bed; support columns {support_volume(mesh, mask):.6g} mm^3")


def check_first_layer(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    settings = settings or PrintSettings()
    _require_mesh(mesh)
    area = first_layer_area(mesh, settings.layer_height)
    return _result("first_layer_area", area, settings.min_first_layer_area, "mm^2",
                   area >= settings.min_first_layer_area,
                   f"section at {0.5 * settings.layer_height:g} mm above the lowest point")


def check_build_volume(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    settings = settings or PrintSettings()
    _require_mesh(mesh)
    ratio = build_volume_ratio(mesh, settings.build_volume)
    return _result("fits_build_volume", ratio, 1.0, "fraction", ratio <= 1.0,
                   f"extents {np.round(mesh.extents, 3).tolist()} mm vs build volume {list(settings.build_volume)} mm")


@dataclass(frozen=True)
class MaterialEstimate:
    volume: float  # mm^3 enclosed
    printed_volume: float  # mm^3 of plastic laid down
    mass: float  # g
    filament_length: float  # mm


def estimate_material(mesh: trimesh.Trimesh, settings: PrintSettings) -> MaterialEstimate:
    """Plastic = shell + infill x interior, shell = surface area x min wall (capped at the volume).

    The shell stands for perimeters and top/bottom skins alike (skins of min-wall thickness);
    skirt, brim, supports and extrusion-width overlap are ignored.
    """
    volume = float(_signed_face_volumes(mesh).sum())
    shell = min(float(mesh.area) * settings.min_wall_thickness, volume)
    printed = shell + settings.infill_fraction * (volume - shell)
    filament_area = math.pi * (0.5 * settings.filament_diameter) ** 2
    return MaterialEstimate(volume, printed, printed * settings.density * 1e-3, printed / filament_area)


def check_material(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> tuple[CheckResult, CheckResult]:
    """(estimated_mass, filament_length); informational, fail only when the volume is not positive."""
    settings = settings or PrintSettings()
    _require_mesh(mesh)
    est = estimate_material(mesh, settings)
    ok = est.volume > 0
    basis = (f"{settings.perimeters} x {settings.nozzle_diameter:g} mm shell + {settings.infill_fraction:.0%} "
             f"infill of {est.volume:.6g} mm^3; {est.printed_volume:.6g} mm^3 printed")
    return (_result("estimated_mass", est.mass if ok else None, None, "g", ok,
                    f"{basis} at {settings.density:g} g/cm^3"),
            _result("filament_length", est.filament_length if ok else None, None, "mm", ok,
                    f"{basis} of {settings.filament_diameter:g} mm filament"))


def hole_diameters(mesh: trimesh.Trimesh, spacing: float = 1.0, max_planes: int = 40,
                   tolerance: float = 0.005) -> np.ndarray:
    """Inscribed-circle diameters (mm) of every hole ring in planar sections normal to x, y and z.

    Planes sit at the centres of equal slabs (about ``spacing`` apart, at most ``max_planes`` per
    axis); a hole is an interior ring of a section polygon, so closed holes and closed slots are
    measured (a slot's inscribed circle is its width); notches open to the outside are not.
    Enclosed voids (see :func:`shell_analysis`) are dropped first: their tips would read as tiny
    holes. Conical hole bottoms read small near the tip for the same reason.
    """
    _require_range("spacing", spacing, 0.01, 1e3)
    _require_range("max_planes", max_planes, 1, 1000, integer=True)
    _require_range("tolerance", tolerance, 1e-6, 1.0)
    labels, _, is_void = shell_analysis(mesh)
    keep = ~is_void[labels]
    solid = mesh if keep.all() else trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    rings = []
    low, high = solid.bounds
    for axis in range(3):
        count = int(np.clip(np.ceil((high[axis] - low[axis]) / spacing), 1, max_planes))
        heights = low[axis] + (np.arange(count) + 0.5) * (high[axis] - low[axis]) / count
        normal = np.eye(3)[axis]
        for path in solid.section_multiplane(low, normal, heights - low[axis]):
            if path is not None:
                rings += [shapely.Polygon(r) for p in path.polygons_full for r in p.interiors]
    rings = [r if r.is_valid else r.buffer(0) for r in rings]  # self-touching rings of broken meshes
    rings = [r for r in rings if not r.is_empty]
    if not rings:
        return np.zeros(0)
    circles = shapely.maximum_inscribed_circle(np.array(rings, dtype=object), tolerance)
    return 2.0 * shapely.length(circles)


def check_min_hole(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> CheckResult:
    settings = settings or PrintSettings()
    _require_mesh(mesh)
    # planes 2 mm apart: a hole through less material than that sits in a wall the thin-wall check flags
    diameters = hole_diameters(mesh, spacing=2.0, max_planes=30)
    if len(diameters) == 0:
        return _result("min_hole_diameter", None, settings.min_hole_diameter, "mm", True,
                       "no closed holes in x/y/z sections")
    smallest = float(diameters.min())
    return _result("min_hole_diameter", smallest, settings.min_hole_diameter, "mm",
                   smallest >= settings.min_hole_diameter,
                   f"{len(diameters)} hole sections; {int((diameters < settings.min_hole_diameter).sum())} "
                   f"narrower than {settings.min_hole_diameter:g} mm")


def check_printability(mesh: trimesh.Trimesh, settings: PrintSettings | None = None) -> PrintabilityReport:
    """Run every check on the mesh as posed (+z up, bed at its lowest point)."""
    settings = settings or PrintSettings()
    settings.validate()
    _require_mesh(mesh)
    checks = [check_closed(mesh), check_manifold_edges(mesh), check_winding(mesh),
              check_positive_volume(mesh), check_single_shell(mesh), check_degenerate_faces(mesh),
              *check_wall_thickness(mesh, settings), check_min_hole(mesh, settings),
              check_overhang(mesh, settings), check_first_layer(mesh, settings),
              check_build_volume(mesh, settings), *check_material(mesh, settings)]
    return PrintabilityReport(tuple(checks))


def check_printability_in_best_orientation(
        mesh: trimesh.Trimesh, settings: PrintSettings | None = None,
        weights: OrientationWeights | None = None) -> tuple[OrientationChoice, PrintabilityReport]:
    """Choose the pose (see cad.orientation; default weights), then run every check on the posed part."""
    settings = settings or PrintSettings()
    weights = weights or OrientationWeights()
    _require_mesh(mesh)
    choice = choose_orientation(mesh, settings, weights)
    return choice, check_printability(posed(mesh, choice.transform), settings)
