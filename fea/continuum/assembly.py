"""Vectorised small-strain elasticity on a scalar scikit-fem basis.

Vector degrees of freedom are interleaved: global dof = dim * scalar_dof + component,
which is the numbering scikit-fem uses for ``ElementVector`` of the same scalar element
(checked against the stock assembly in the tests), so loads assembled with stock
vector bases can be added directly.

The stock ``linear_elasticity`` form evaluates the weak form through Python-level
DiscreteField arithmetic; assembling the element matrices with one einsum per chunk
of elements is ~6x faster for P2 (see pitfalls).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import CellBasis

from ..errors import InputError

_CHUNK_ELEMENTS = 4000  # bounds the einsum work arrays (~100 MB for P2 tetrahedra)


def _strain_map(dim: int) -> np.ndarray:
    """S[s, c, k]: contribution of du_c/dx_k to Voigt (engineering) strain s."""
    if dim == 2:
        pairs = [((0, 0),), ((1, 1),), ((0, 1), (1, 0))]
    elif dim == 3:
        pairs = [((0, 0),), ((1, 1),), ((2, 2),), ((1, 2), (2, 1)), ((0, 2), (2, 0)), ((0, 1), (1, 0))]
    else:
        raise InputError(f"dim={dim!r} is invalid: must be 2 or 3")
    S = np.zeros((len(pairs), dim, dim))
    for s, terms in enumerate(pairs):
        for c, k in terms:
            S[s, c, k] = 1.0
    return S


def shape_gradients(basis: CellBasis) -> np.ndarray:
    """Physical gradients of the scalar shape functions, shape (Nbfun, dim, nel, nqp)."""
    return np.array([basis.basis[a][0].grad for a in range(basis.Nbfun)])


def strain_displacement(dphi: np.ndarray) -> np.ndarray:
    """B[s, j, ...] for local vector dof j = a * dim + c, from scalar gradients dphi[a, k, ...]."""
    nbfun, dim = dphi.shape[:2]
    S = _strain_map(dim)
    B = np.einsum("sck,ak...->sac...", S, dphi)
    return B.reshape((S.shape[0], nbfun * dim) + dphi.shape[2:])


def strains(dphi: np.ndarray, element_dofs: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Voigt strains (nstr, nel, nq) of the interleaved displacement ``u`` from the scalar gradients
    dphi[a, k, nel, nq] and the scalar dofs (Nbfun, nel): the displacement gradient first, never B,
    which for P2 tetrahedra at 10 points is 1800 numbers an element (120 MB at the 3D study's finest level,
    8.5k tetrahedra; 300 MB for 20k)."""
    nbfun, dim = dphi.shape[:2]
    nodal = u.reshape(-1, dim)[element_dofs]  # (Nbfun, nel, dim)
    gradient = np.einsum("akeq,aec->ckeq", dphi, nodal)  # du_c / dx_k
    S = _strain_map(dim)
    return np.stack([sum(gradient[c, k] for c, k in zip(*np.nonzero(S[s]))) for s in range(S.shape[0])])


def vector_element_dofs(basis: CellBasis) -> np.ndarray:
    """Global vector dofs per element, shape (Nbfun * dim, nel)."""
    dim = basis.mesh.dim()
    sd = basis.element_dofs  # (Nbfun, nel)
    vd = dim * sd[:, None, :] + np.arange(dim)[None, :, None]
    return vd.reshape(-1, sd.shape[1])


def assemble_stiffness(basis: CellBasis, D: np.ndarray, thickness: float = 1.0) -> sp.csr_matrix:
    """Global stiffness K = sum_e int B^T D B dV (times `thickness` in 2D)."""
    dim = basis.mesh.dim()
    n_dofs = dim * basis.N
    dphi = shape_gradients(basis)
    dx = basis.dx  # (nel, nqp): quadrature weight * |det J|
    gdofs = vector_element_dofs(basis)
    nloc, nel = gdofs.shape
    # each chunk is summed into K as it is made: the element matrices of the whole mesh as one
    # COO triplet list (3 x 900 entries a P2 tetrahedron) would be most of the model's memory
    index = np.int32 if n_dofs < 2**31 else np.int64
    K = sp.csr_matrix((n_dofs, n_dofs))
    for start in range(0, nel, _CHUNK_ELEMENTS):
        sl = slice(start, min(start + _CHUNK_ELEMENTS, nel))
        B = strain_displacement(dphi[:, :, sl])
        DB = np.einsum("st,tjeq->sjeq", D, B)
        Ke = np.einsum("sieq,sjeq,eq->eij", B, DB, dx[sl], optimize=True)
        g = gdofs[:, sl].astype(index)
        rows = np.broadcast_to(g.T[:, :, None], Ke.shape).ravel()
        cols = np.broadcast_to(g.T[:, None, :], Ke.shape).ravel()
        K = K + sp.csr_matrix((Ke.ravel() * thickness, (rows, cols)), shape=(n_dofs, n_dofs))
    K.eliminate_zeros()
    return K
