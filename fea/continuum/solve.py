"""Sparse linear solve with prescribed dofs and optional linear constraints C u = 0.

Direct solvers: Intel MKL PARDISO through ``pypardiso`` when it is installed
(about 20x faster than SuperLU at 56k P2 dofs, see pitfalls), otherwise SciPy's
SuperLU. Constraints are enforced with Lagrange multipliers (saddle-point system,
which both direct solvers factorise); ``solver="amg"`` (CG + pyamg smoothed
aggregation) is offered for large unconstrained systems.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import importlib.util
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ContinuumSolveError, InputError

SOLVERS = ("auto", "pardiso", "superlu", "amg")
AUTO_AMG_DOFS = 30_000
# PARDISO's fill-reducing orderings (iparm[1]). Nested dissection (METIS, PARDISO's default) suits
# 3D models; minimum degree finds as little fill in 2D in less time: a 75k-dof P2 plane model's
# factor has 4.20M entries against 4.22M, solved in 0.47 s against 0.60 s, and the report's 15
# plane-stress solves took 5.9 s against 7.0 s (means of 5 alternating runs). In 3D it fills more
# (38M against 32M entries at 88k dofs) and is slower.
NESTED_DISSECTION, MINIMUM_DEGREE = "nested dissection", "minimum degree"
ORDERINGS = {NESTED_DISSECTION: 2, MINIMUM_DEGREE: 0}  # PARDISO's default first


def _have(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def _upper_with_diagonal(A: sp.spmatrix) -> sp.csr_matrix:
    """Upper triangle keeping an explicit (possibly zero) diagonal, as PARDISO's symmetric
    storage requires; the multiplier block of a saddle-point system has zero diagonal."""
    T = sp.triu(A, format="coo")
    n = A.shape[0]
    diag = np.arange(n)
    U = sp.csr_matrix(
        (np.concatenate([T.data, np.zeros(n)]), (np.concatenate([T.row, diag]), np.concatenate([T.col, diag]))),
        shape=A.shape,
    )
    U.sort_indices()
    return U


def _symmetric_product(U: sp.csr_matrix, x: np.ndarray) -> np.ndarray:
    """A x for the symmetric A whose upper triangle (diagonal included) is U."""
    return U @ x + U.T @ x - U.diagonal() * x


# Before a factorisation of at least this many equations the heap's free memory is given back to the
# system. glibc keeps what NumPy freed (K and the reduction's temporaries, below its 32 MB mmap
# threshold) for reuse, but MKL allocates its factor elsewhere: at the 3D study's finest level (88k
# dofs) the freed 250 MB stayed resident under the factor, peak 717 MB; returned first, 644 MB.
RETURN_FREE_MEMORY_ABOVE = 50_000


@lru_cache(maxsize=1)
def _malloc_trim():
    """glibc's malloc_trim, or None (another C library)."""
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name) if name else None
    except OSError:
        return None
    return getattr(libc, "malloc_trim", None)


def _pardiso(U: sp.csr_matrix, b: np.ndarray, definite: bool, ordering: str = NESTED_DISSECTION) -> np.ndarray:
    """Solve A x = b with PARDISO from A's upper triangle U (``_upper_with_diagonal``)."""
    from pypardiso.scipy_aliases import pypardiso_solver as pardiso

    trim = _malloc_trim()
    if trim is not None and U.shape[0] >= RETURN_FREE_MEMORY_ABOVE:
        trim(0)

    # The shared instance is reused because each new PyPardisoSolver globs the
    # file system for libmkl_rt (~1.4 s). Symmetric storage (upper triangle):
    # mtype 2 = SPD, -2 = symmetric indefinite (saddle point); restored to 11 after.
    pardiso.set_matrix_type(2 if definite else -2)
    if ordering != NESTED_DISSECTION:
        # iparm[0] = 1: the values given are used, so PARDISO's defaults for symmetric matrices are set
        # too (max 2 refinement steps, pivot perturbation 1e-8, fill reported, Bunch-Kaufman pivoting)
        for index, value in ((0, 1), (1, ORDERINGS[ordering]), (7, 2), (9, 8), (17, -1), (20, 1)):
            pardiso.iparm[index] = value
    try:
        return np.asarray(pardiso.solve(U, b))
    except Exception as exc:  # pypardiso raises on a zero pivot
        raise ContinuumSolveError(f"linear solve failed ({exc}): the model is probably a mechanism, "
                                  "add supports") from exc
    finally:
        pardiso.free_memory(everything=True)
        pardiso.set_matrix_type(11)
        pardiso.iparm[:] = 0  # PARDISO's defaults again


def _superlu(A: sp.csr_matrix, b: np.ndarray) -> np.ndarray:
    try:
        return spla.splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A").solve(b)
    except RuntimeError as exc:  # "Factor is exactly singular"
        raise ContinuumSolveError(f"linear solve failed ({exc}): the model is probably a mechanism, "
                                  "add supports") from exc


def rigid_body_modes(coords: np.ndarray) -> np.ndarray:
    """Near-nullspace (dim*N, 3 or 6) of elasticity on interleaved dofs at points coords (dim, N)."""
    dim, n = coords.shape
    modes = [np.kron(np.ones(n), np.eye(dim)[c]) for c in range(dim)]
    axes = [(0, 1)] if dim == 2 else [(0, 1), (1, 2), (0, 2)]
    for i, j in axes:  # infinitesimal rotation in the (i, j) plane: u_i = -x_j, u_j = x_i
        r = np.zeros((n, dim))
        r[:, i], r[:, j] = -coords[j], coords[i]
        modes.append(r.ravel())
    return np.column_stack(modes)


def _amg(A: sp.csr_matrix, b: np.ndarray, rtol: float, near_nullspace: np.ndarray | None) -> np.ndarray:
    if not _have("pyamg"):
        raise InputError("solver='amg' is unavailable: pyamg is not installed (pip install pyamg)")
    import pyamg

    ml = pyamg.smoothed_aggregation_solver(A.tocsr(), B=near_nullspace, smooth="energy")
    residuals: list[float] = []
    x = ml.solve(b, tol=rtol, accel="cg", maxiter=2000, residuals=residuals)
    if residuals and residuals[-1] > 10 * rtol * max(np.linalg.norm(b), 1e-300):
        raise ContinuumSolveError(f"CG+AMG did not converge: residual {residuals[-1]:.3e} "
                                  f"after {len(residuals)} iterations")
    return x


@dataclass
class ReducedSystem:
    """K u = f brought to its free dofs (and multipliers), ready to solve. It holds what the solve
    needs and not K, so a caller can let K go before the factorisation (at the 3D study's finest
    level, 88k dofs, K is 77 MB of the peak)."""

    matrix: sp.csr_matrix  # the reduced matrix; its upper triangle, diagonal kept, for PARDISO
    rhs: np.ndarray
    free: np.ndarray
    u: np.ndarray  # the prescribed values in place, zeros elsewhere
    n_mult: int
    solver: str  # 'pardiso', 'superlu' or 'amg'
    near_nullspace: np.ndarray | None = None
    ordering: str = NESTED_DISSECTION  # PARDISO's (ORDERINGS)

    def solve(self, rtol: float = 1e-10) -> tuple[np.ndarray, dict]:
        """(u, info): info holds the solver's name, the free-dof count and the seconds."""
        t0 = time.perf_counter()
        if self.solver == "amg":
            x = _amg(self.matrix, self.rhs, rtol, self.near_nullspace)
            product = self.matrix @ x
        elif self.solver == "pardiso":
            x = _pardiso(self.matrix, self.rhs, definite=self.n_mult == 0, ordering=self.ordering)
            product = _symmetric_product(self.matrix, x)
        else:
            x = _superlu(self.matrix, self.rhs)
            product = self.matrix @ x
        residual = np.linalg.norm(product - self.rhs) / max(np.linalg.norm(self.rhs), 1e-300)
        if not np.all(np.isfinite(x)) or residual > 1e-6:
            raise ContinuumSolveError(f"linear solve failed (relative residual {residual:.2e}): the model is "
                                      "probably a mechanism, add supports")
        u = self.u.copy()
        u[self.free] = x[: self.free.size]
        info = {"solver": self.solver, "n_free": int(self.free.size), "n_multipliers": self.n_mult,
                "seconds": time.perf_counter() - t0}
        return u, info


def reduce_system(
    K: sp.spmatrix,
    f: np.ndarray,
    fixed_dofs: np.ndarray,
    fixed_values: np.ndarray | None = None,
    constraints: sp.spmatrix | None = None,
    solver: str = "auto",
    dof_coordinates: np.ndarray | None = None,
    ordering: str = NESTED_DISSECTION,
) -> ReducedSystem:
    """K u = f with u[fixed_dofs] = fixed_values and constraints @ u = 0, reduced for ``solver``
    (see :func:`solve_constrained`); ``ordering``: PARDISO's fill-reducing ordering (ORDERINGS)."""
    if solver not in SOLVERS:
        raise InputError(f"solver={solver!r} is invalid: must be one of {SOLVERS}")
    if ordering not in ORDERINGS:
        raise InputError(f"ordering={ordering!r} is invalid: must be one of {tuple(ORDERINGS)}")
    n = K.shape[0]
    fixed_dofs = np.unique(np.asarray(fixed_dofs, dtype=np.int64))
    if fixed_values is None:
        fixed_values = np.zeros(fixed_dofs.size)
    u = np.zeros(n)
    u[fixed_dofs] = fixed_values
    free = np.setdiff1d(np.arange(n), fixed_dofs)
    K = K.tocsr()
    rhs = f[free] - K[free][:, fixed_dofs] @ u[fixed_dofs]
    A = K[free][:, free]
    n_mult = 0
    if constraints is not None and constraints.shape[0] > 0:
        C = sp.csr_matrix(constraints)[:, free]
        n_mult = C.shape[0]
        if solver == "amg":
            raise InputError("solver='amg' is invalid with constraints: use 'auto', 'pardiso' or 'superlu'")
        A = sp.bmat([[A, C.T], [C, None]], format="csr")
        rhs = np.concatenate([rhs, np.zeros(n_mult)])
    A.eliminate_zeros()
    if solver == "pardiso" and not _have("pypardiso"):
        raise InputError("solver='pardiso' is unavailable: pypardiso is not installed (pip install pypardiso)")
    if solver == "auto":
        if _have("pypardiso"):
            solver = "pardiso"
        elif n_mult == 0 and A.shape[0] > AUTO_AMG_DOFS and _have("pyamg"):
            solver = "amg"  # SuperLU fill-in makes large 3D systems take minutes
        else:
            solver = "superlu"
    near_nullspace = None
    if solver == "pardiso":
        A = _upper_with_diagonal(A)  # PARDISO reads the upper triangle only
    elif solver == "amg" and dof_coordinates is not None:
        near_nullspace = rigid_body_modes(np.asarray(dof_coordinates, dtype=float))[free]
    return ReducedSystem(A, rhs, free, u, n_mult, solver, near_nullspace, ordering)


def solve_constrained(
    K: sp.spmatrix,
    f: np.ndarray,
    fixed_dofs: np.ndarray,
    fixed_values: np.ndarray | None = None,
    constraints: sp.spmatrix | None = None,
    solver: str = "auto",
    rtol: float = 1e-10,
    dof_coordinates: np.ndarray | None = None,
    ordering: str = NESTED_DISSECTION,
) -> tuple[np.ndarray, dict]:
    """Solve K u = f with u[fixed_dofs] = fixed_values and constraints @ u = 0.

    dof_coordinates (dim, N) of the scalar nodes lets CG+AMG use rigid-body modes; ``ordering``:
    PARDISO's fill-reducing ordering (ORDERINGS).

    Returns (u, info) where info holds solver name, free-dof count and seconds.
    """
    return reduce_system(K, f, fixed_dofs, fixed_values, constraints, solver, dof_coordinates, ordering).solve(rtol)
