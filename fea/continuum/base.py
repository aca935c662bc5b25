"""What the 2D (plane stress) and 3D (solid) P2 models share: the basis, the vector dofs of a
support, the constrained solve with its reaction sums, and the result with its stress recovery.

Vector degrees of freedom are interleaved (global dof = dim * scalar dof + component, see
``assembly``); `dim` is the mesh's (2 or 3) throughout.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from skfem import CellBasis, ElementTetP2, ElementTriP2, MeshTet, MeshTri

from ..errors import InputError
from .materials import IsotropicMaterial, von_mises_3d, von_mises_plane_stress
from .recovery import (
    averaged_nodal_stress,
    element_dof_coordinates,
    element_nodal_stress,
    interpolate_nodal,
    stress_at_points,
)
from .results import PeakStress, peak_in_disc, validate_components
from .solve import MINIMUM_DEGREE, NESTED_DISSECTION, ReducedSystem, reduce_system

_P2 = {MeshTri: ElementTriP2, MeshTet: ElementTetP2}


def p2_basis(mesh: MeshTri | MeshTet) -> CellBasis:
    """Scalar P2 basis (triangles or tetrahedra) with a quadrature exact for the affine P2 stiffness."""
    element = _P2.get(type(mesh))
    if element is None:
        raise InputError(f"mesh of type {type(mesh).__name__} is invalid: must be a MeshTri or a MeshTet")
    return CellBasis(mesh, element(), intorder=2)


def vector_dofs(scalar_dofs: np.ndarray, components, dim: int, owner: str) -> np.ndarray:
    """Interleaved vector dofs of `components` (validated, 0..dim-1) at the given scalar dofs."""
    comps = validate_components(components, dim, owner)
    return (dim * np.asarray(scalar_dofs)[:, None] + np.array(comps)[None, :]).ravel()


@dataclass
class SupportedSystem:
    """A model's K u = f under its supports, reduced (``ReducedSystem``), with K's rows at the
    supported dofs for the reactions: K itself is not kept, so the caller can let it go before the
    factorisation."""

    system: ReducedSystem
    supports: list[tuple[str, np.ndarray]]  # each support's dofs, whose residual is its reaction
    rows: sp.csr_matrix  # K's rows at ``dofs``
    dofs: np.ndarray  # every supported dof
    f: np.ndarray  # f at ``dofs``
    dim: int
    n_dofs: int

    def solve(self) -> tuple[np.ndarray, dict[str, tuple[float, ...]], dict]:
        """(u, reactions, info), see :func:`supported_system`."""
        u, info = self.system.solve()
        residual = np.zeros(self.n_dofs)  # support reaction forces (N) at the constrained dofs
        residual[self.dofs] = self.rows @ u - self.f
        reactions: dict[str, tuple[float, ...]] = {}
        for name, dofs in self.supports:
            dofs = np.unique(dofs)  # interleaved: a dof's component is its index mod dim
            total = np.bincount(dofs % self.dim, weights=residual[dofs], minlength=self.dim)
            old = reactions.get(name, (0.0,) * self.dim)
            reactions[name] = tuple(float(a + b) for a, b in zip(old, total))
        info["n_dofs"] = self.n_dofs
        return u, reactions, info


def supported_system(
    basis: CellBasis,
    K: sp.spmatrix,
    f: np.ndarray,
    supports: list[tuple[str, np.ndarray | sp.spmatrix]],
    solver: str = "auto",
) -> SupportedSystem:
    """K u = f under named supports, ready to solve (``.solve()``) without K: each support is an
    array of vector dofs held at zero, or sparse constraint rows C (u satisfies C u = 0).

    The solve returns (u, reactions, info): each support's reaction is the sum, per component, of the
    residual K u - f over its dofs (a constraint's dofs are the columns its rows touch), in the
    order given; supports sharing a name add up.
    """
    rows = [sel for _, sel in supports if sp.issparse(sel)]
    fixed = [sel for _, sel in supports if not sp.issparse(sel)]
    C = sp.vstack(rows).tocsr() if rows else None
    fixed_dofs = np.concatenate(fixed) if fixed else np.zeros(0, dtype=np.int64)
    ordering = MINIMUM_DEGREE if basis.mesh.dim() == 2 else NESTED_DISSECTION  # see solve.ORDERINGS
    system = reduce_system(K, f, fixed_dofs, constraints=C, solver=solver, dof_coordinates=basis.doflocs,
                           ordering=ordering)
    dofs_of = [(name, np.unique(sp.csr_matrix(sel).indices) if sp.issparse(sel) else np.asarray(sel))
               for name, sel in supports]
    every = np.unique(np.concatenate([d for _, d in dofs_of])) if dofs_of else np.zeros(0, dtype=np.int64)
    K = K.tocsr()
    return SupportedSystem(system, dofs_of, K[every], every, f[every], basis.mesh.dim(), int(K.shape[0]))


@dataclass
class ContinuumResult:
    """A solved P2 model: displacement u (mm), support reactions (N), stresses on demand (MPa).

    Stresses are recovered from u with the material's D: 'element' values are one element's own
    (discontinuous), 'averaged' ones the mean over the elements sharing a node. Voigt order is
    (xx, yy, xy) in 2D and (xx, yy, zz, yz, xz, xy) in 3D.
    """

    basis: CellBasis
    material: IsotropicMaterial
    u: np.ndarray  # interleaved vector dofs over the P2 scalar dofs
    reactions: dict[str, tuple[float, ...]]
    solver_info: dict

    KIND = "continuum_p2"

    @property
    def mesh(self):
        return self.basis.mesh

    @property
    def dim(self) -> int:
        return self.mesh.dim()

    def stress_matrix(self) -> np.ndarray:
        """The constitutive matrix D the stresses are recovered with."""
        return self.material.plane_stress_matrix() if self.dim == 2 else self.material.solid_matrix()

    def von_mises(self, stress: np.ndarray) -> np.ndarray:
        """Von Mises of Voigt stresses (first axis) in this model's dimension."""
        return von_mises_plane_stress(stress) if self.dim == 2 else von_mises_3d(stress)

    @property
    def displacement(self) -> np.ndarray:
        """(n_vertices, dim) displacement at mesh vertices (mm)."""
        return self.u.reshape(-1, self.dim)[self.basis.nodal_dofs[0]]

    def displacement_at(self, points) -> np.ndarray:
        """(dim, n) displacement at points (dim, n) (mm)."""
        return interpolate_nodal(self.basis, self.u.reshape(-1, self.dim).T, np.asarray(points, dtype=float))

    @cached_property
    def _element_values(self) -> np.ndarray:
        return element_nodal_stress(self.basis, self.u, self.stress_matrix())

    @cached_property
    def _nodal_values(self) -> np.ndarray:
        return averaged_nodal_stress(self.basis, self._element_values)

    def element_stress(self) -> np.ndarray:
        """(nstr, Nbfun, nel) raw stress of each element at its own P2 nodes (MPa), computed once."""
        return self._element_values

    def nodal_stress(self) -> np.ndarray:
        """(nstr, N) averaged stress at every P2 node (MPa), computed once."""
        return self._nodal_values

    @cached_property
    def _nodal_von_mises(self) -> np.ndarray:
        return self.von_mises(self.nodal_stress())

    def von_mises_nodal(self) -> np.ndarray:
        """(N,) von Mises of the averaged stress at every P2 node (MPa), computed once."""
        return self._nodal_von_mises

    def von_mises_elements(self) -> np.ndarray:
        """(nel,) von Mises at each element centroid (the mean of its linear stress field's vertex values)."""
        return self.von_mises(self._element_values[:, : self.dim + 1].mean(axis=1))

    def stress_at(self, points, recovery: str = "averaged") -> np.ndarray:
        """(nstr, n) stress at points (dim, n); recovery 'averaged' (smoothed) or 'element' (raw)."""
        pts = np.asarray(points, dtype=float)
        if recovery == "element":
            return stress_at_points(self.basis, self.u, self.stress_matrix(), pts)
        if recovery == "averaged":
            return interpolate_nodal(self.basis, self.nodal_stress(), pts)
        raise InputError(f"recovery={recovery!r} is invalid: must be 'averaged' or 'element'")

    def von_mises_at(self, points, recovery: str = "averaged") -> np.ndarray:
        return self.von_mises(self.stress_at(points, recovery))

    def peak_von_mises(self, center=None, radius: float | None = None, averaged: bool = False) -> PeakStress:
        """Largest von Mises over element nodes (raw, or averaged) within `radius` of `center`.

        The distance is measured in the first len(center) coordinates: a 2-point center in 3D
        searches a cylinder along z (a hole's, through all its layers)."""
        vm, coords = self._von_mises_points(averaged)
        if center is not None:
            coords = coords[: len(center)]
        return peak_in_disc(vm, coords, center, radius)

    def _von_mises_points(self, averaged: bool) -> tuple[np.ndarray, np.ndarray]:
        """(von Mises, coordinates (dim, n)) at the averaged nodes or at every element's own nodes."""
        if averaged:
            return self.von_mises_nodal(), self.basis.doflocs
        return (self.von_mises(self._element_values).ravel(),
                element_dof_coordinates(self.basis).reshape(self.dim, -1))

    def _extra_dict(self) -> dict:
        return {}

    def to_dict(self) -> dict:
        return {
            "kind": self.KIND,
            "n_vertices": int(self.mesh.p.shape[1]),
            "n_elements": int(self.mesh.t.shape[1]),
            "n_dofs": int(self.u.size),
            **self._extra_dict(),
            "material": self.material.to_dict(),
            "max_displacement_mm": float(np.linalg.norm(self.displacement, axis=1).max()),
            "peak_von_mises": self.peak_von_mises().to_dict(),
            "reactions_N": {k: list(v) for k, v in self.reactions.items()},
            "solver": dict(self.solver_info),
        }
