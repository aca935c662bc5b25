"""Stress recovery for a displacement field on a scalar scikit-fem element (2D or 3D).

"element" values are the raw stresses of one element (discontinuous across elements,
what an FE code reports unaveraged); "averaged" values are the mean of the element
values at each shared node, interpolated with the element's own shape functions.
"""

from __future__ import annotations

import numpy as np
from skfem import CellBasis

from ..errors import InputError
from .assembly import strain_displacement, strains, vector_element_dofs


def _locate(mesh, points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    dim = mesh.dim()
    if pts.ndim != 2 or pts.shape[0] != dim:
        raise InputError(f"points shape {pts.shape} is invalid: must be ({dim}, n) in mm")
    try:
        cells = np.asarray(mesh.element_finder()(*pts))
    except ValueError:
        cells = np.full(pts.shape[1], -1)
    bad = np.flatnonzero(cells < 0)
    if bad.size:
        raise InputError(f"points[:, {bad[0]}]={pts[:, bad[0]].tolist()} mm is invalid: it lies outside the mesh")
    return cells


def stress_at_points(basis: CellBasis, u: np.ndarray, D: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Raw element stress (Voigt, first axis) at `points` (dim, n)."""
    mesh, elem = basis.mesh, basis.elem
    cells = _locate(mesh, points)
    X = mesh.mapping().invF(np.asarray(points, dtype=float)[:, :, None], tind=cells)
    dphi = np.array([elem.gbasis(mesh.mapping(), X, a, tind=cells)[0].grad[..., 0] for a in range(basis.Nbfun)])
    B = strain_displacement(dphi)  # (nstr, nloc, npts)
    ue = u[vector_element_dofs(basis)[:, cells]]  # (nloc, npts)
    return D @ np.einsum("sjp,jp->sp", B, ue)


def quadrature_stress(basis: CellBasis, u: np.ndarray, D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(coordinates (dim, nel, nq), stress (nstr, nel, nq)) at the basis' quadrature points."""
    from .assembly import shape_gradients

    stress = np.tensordot(D, strains(shape_gradients(basis), basis.element_dofs, u), axes=1)
    return np.asarray(basis.global_coordinates()), stress


def element_nodal_stress(basis: CellBasis, u: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Raw stress of each element at its own dof points, shape (nstr, Nbfun, nel)."""
    ref = basis.elem.doflocs.T  # (dim, Nbfun) reference coordinates of the dofs
    at_dofs = CellBasis(basis.mesh, basis.elem, quadrature=(ref, np.ones(ref.shape[1])))
    dphi = np.array([at_dofs.basis[a][0].grad for a in range(at_dofs.Nbfun)])  # (Nbfun, dim, nel, nq)
    return np.tensordot(D, strains(dphi, at_dofs.element_dofs, u), axes=1).transpose(0, 2, 1)


def averaged_nodal_stress(basis: CellBasis, element_values: np.ndarray) -> np.ndarray:
    """Average element dof-point values over the elements sharing each dof: (nstr, N)."""
    dofs = basis.element_dofs.ravel()  # (Nbfun * nel,), row-major over (Nbfun, nel)
    count = np.bincount(dofs, minlength=basis.N)
    flat = element_values.reshape(element_values.shape[0], -1)
    return np.array([np.bincount(dofs, weights=f, minlength=basis.N) for f in flat]) / np.maximum(count, 1)


def interpolate_nodal(basis: CellBasis, nodal: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Interpolate scalar nodal fields (k, N) at points (dim, n) with the basis' shape functions."""
    _locate(basis.mesh, points)
    P = basis.probes(np.asarray(points, dtype=float))
    return np.array([P @ f for f in nodal])


def element_dof_coordinates(basis: CellBasis) -> np.ndarray:
    """Physical coordinates of each element's dof points, shape (dim, Nbfun, nel)."""
    return basis.doflocs[:, basis.element_dofs]
