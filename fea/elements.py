"""Batched element mathematics for 2D frames (arrays of shape (n_el, 6, 6) and (n_el, 6)).

Two forms of the same exact element.  The classic stiffness form (first part): local DOF order
[u1, v1, rz1, u2, v2, rz2]; u along the member from its start node to its end node, v
perpendicular (local y = local x rotated +90 degrees), rz counter-clockwise; the exact two-node
Timoshenko element (Euler-Bernoulli when phi = 0), its static condensation at a moment release
and the consistent point loads of its exact shape functions.  The deformation form (second part,
what fea.frame solves with) describes the element by its cantilever flexibility; for an unloaded
span both reproduce the exact solution, and tests/test_fea_elements.py checks that they agree.

Internal-force sign convention (used everywhere in ``fea``): at a cut at distance x from the
start node, N is tension positive; M is positive when it compresses the +y_local fibres
(sagging for a member whose local y points up), M = EI * d(rz)/dx; V = dM/dx.  In terms of
the local end forces f = [F1x, F1y, M1, F2x, F2y, M2] (forces the nodes exert on the member):
N(0) = -F1x, V(0) = F1y, M(0) = -M1 and N(L) = F2x, V(L) = -F2y, M(L) = M2.
"""

from __future__ import annotations

import numpy as np

START_ROTATION = 2
END_ROTATION = 5


def rotation_blocks(cos: np.ndarray, sin: np.ndarray) -> np.ndarray:
    """Transformation T (n, 6, 6) with d_local = T @ d_global."""
    n = cos.shape[0]
    t = np.zeros((n, 6, 6))
    for offset in (0, 3):
        t[:, offset, offset] = cos
        t[:, offset, offset + 1] = sin
        t[:, offset + 1, offset] = -sin
        t[:, offset + 1, offset + 1] = cos
        t[:, offset + 2, offset + 2] = 1.0
    return t


def shear_parameter(EI: np.ndarray, kappa_GA: np.ndarray, L: np.ndarray) -> np.ndarray:
    """phi = 12 EI / (kappa G A L^2); kappa_GA = inf gives Euler-Bernoulli (phi = 0)."""
    return 12.0 * EI / (kappa_GA * L * L)


def beam_local_stiffness(EA, EI, L, phi) -> np.ndarray:
    """Exact Timoshenko beam stiffness in local axes, shape (n, 6, 6)."""
    EA, EI, L, phi = (np.asarray(a, dtype=float) for a in (EA, EI, L, phi))
    k = np.zeros((EA.shape[0], 6, 6))
    axial = EA / L
    k[:, 0, 0] = k[:, 3, 3] = axial
    k[:, 0, 3] = k[:, 3, 0] = -axial
    b = EI / (L**3 * (1.0 + phi))
    shear = 12.0 * b
    coupling = 6.0 * b * L
    near = (4.0 + phi) * b * L * L
    far = (2.0 - phi) * b * L * L
    k[:, 1, 1] = k[:, 4, 4] = shear
    k[:, 1, 4] = k[:, 4, 1] = -shear
    k[:, 1, 2] = k[:, 2, 1] = k[:, 1, 5] = k[:, 5, 1] = coupling
    k[:, 2, 4] = k[:, 4, 2] = k[:, 4, 5] = k[:, 5, 4] = -coupling
    k[:, 2, 2] = k[:, 5, 5] = near
    k[:, 2, 5] = k[:, 5, 2] = far
    return k


def condense_dof(k: np.ndarray, f: np.ndarray, mask: np.ndarray, dof: int) -> None:
    """Exact static condensation of local DOF ``dof`` for the elements in ``mask`` (in place).

    The element keeps the stiffness it has with that DOF free and unloaded (a moment release):
    a beam released at one end keeps 3EI/L (Timoshenko: the exact equivalent) at the other.
    """
    if not np.any(mask):
        return
    km, fm = k[mask], f[mask]
    pivot = km[:, dof, dof].copy()
    column = km[:, :, dof].copy()
    km -= column[:, :, None] * km[:, None, dof, :] / pivot[:, None, None]
    fm -= column * (fm[:, dof] / pivot)[:, None]
    km[:, dof, :] = 0.0
    km[:, :, dof] = 0.0
    fm[:, dof] = 0.0
    k[mask], f[mask] = km, fm


def shape_functions(xi, L, phi):
    """Exact (interdependent) Timoshenko shape functions at xi = x / L.

    Returns (Nv, Nr), each (n, 4) for the DOFs (v1, rz1, v2, rz2): transverse displacement and
    cross-section rotation of an unloaded span.  phi = 0 gives the Hermite cubics.
    """
    xi, L, phi = (np.asarray(a, dtype=float) for a in (xi, L, phi))
    c = 1.0 / (1.0 + phi)
    x2, x3 = xi * xi, xi * xi * xi
    nv = np.stack(
        [
            c * (2 * x3 - 3 * x2 - phi * xi + 1 + phi),
            c * L * (x3 - (2 + phi / 2) * x2 + (1 + phi / 2) * xi),
            -c * (2 * x3 - 3 * x2 - phi * xi),
            c * L * (x3 - (1 - phi / 2) * x2 - (phi / 2) * xi),
        ],
        axis=-1,
    )
    nr = np.stack(
        [
            6 * c / L * (x2 - xi),
            c * (3 * x2 - (4 + phi) * xi + 1 + phi),
            -6 * c / L * (x2 - xi),
            c * (3 * x2 - (2 - phi) * xi),
        ],
        axis=-1,
    )
    return nv, nr


def point_load_equivalent(a, L, phi, px, py, mz) -> np.ndarray:
    """Consistent nodal loads (n, 6), local axes, of a point load at distance ``a`` from start.

    px, py are local components; mz is a concentrated couple.  Because the shape functions are
    the exact homogeneous solutions, these equal minus the exact clamped-clamped end reactions
    (Betti), for Timoshenko as well as Euler-Bernoulli members.
    """
    xi = np.asarray(a, dtype=float) / np.asarray(L, dtype=float)
    nv, nr = shape_functions(xi, L, phi)
    bending = nv * np.asarray(py)[:, None] + nr * np.asarray(mz)[:, None]
    f = np.zeros((xi.shape[0], 6))
    f[:, 0] = (1.0 - xi) * px
    f[:, 3] = xi * px
    f[:, [1, 2, 4, 5]] = bending
    return f


def end_internal_forces(f_local: np.ndarray) -> np.ndarray:
    """(n, 6) local end forces -> (n, 6) internal [N0, V0, M0, NL, VL, ML] (see module doc)."""
    return np.stack(
        [-f_local[:, 0], f_local[:, 1], -f_local[:, 2], f_local[:, 3], -f_local[:, 4], f_local[:, 5]],
        axis=1,
    )


def internal_forces_along(end_local, x, load_positions, load_local, side="right"):
    """N, V, M arrays at stations ``x`` of one member from its local end forces and point loads.

    ``load_local`` rows are (px, py, mz) in local axes at ``load_positions``.  At a station that
    coincides with a load, ``side`` chooses the value just after ("right") or before ("left").
    """
    x = np.asarray(x, dtype=float)
    f1x, f1y, m1 = end_local[0], end_local[1], end_local[2]
    n = np.full_like(x, -f1x)
    v = np.full_like(x, f1y)
    m = -m1 + x * f1y
    if len(load_positions):
        a = np.asarray(load_positions, dtype=float)
        loads = np.asarray(load_local, dtype=float).reshape(-1, 3)
        passed = (a[None, :] <= x[:, None]) if side == "right" else (a[None, :] < x[:, None])
        w = passed.astype(float)
        n -= w @ loads[:, 0]
        v += w @ loads[:, 1]
        m += (w * (x[:, None] - a[None, :])) @ loads[:, 1] - w @ loads[:, 2]
    return n, v, m


# ---------------------------------------------------------------------------------------
# Deformation ("cantilever") form, used by the frame solver (fea.frame)
# ---------------------------------------------------------------------------------------
# A two-node flexural element from node a to node b is described by its CANTILEVER flexibility
# C (3x3, global axes): clamped at a, a wrench W = (Fx, Fy, M) at b gives b the displacement
# d = C W relative to the rigid motion of a, i.e. d = u_b - G u_a with
#     G = [[1, 0, -dy], [0, 1, dx], [0, 0, 1]],  (dx, dy) = r_b - r_a.
# The element's nodal forces are B^T k d with B = [-G, I] and k = C^-1: they balance exactly
# (forces and moments) whatever d is, and a rigid motion gives d = 0 exactly.  Forming d from
# the displacements in extended precision (the only cancellation there is) makes the element
# forces accurate to round-off of the element's OWN forces, however finely a member is meshed:
# that is what lets the solver iterate on the exact element equations (fea.frame.linalg).  A
# chain of elements is again a cantilever whose C is a sum of positive, transported element
# flexibilities (fea.frame.chains), so a whole member, straight or curved, is one element.


def cantilever_local(EA, EI, kGA, L):
    """Local cantilever flexibility terms (axial, transverse, coupling, rotation), each (...,).

    Exact for an unloaded Timoshenko span (kGA = inf: Euler-Bernoulli): a wrench (N, V, M) at the
    free end gives u = N L/EA, v = V (L^3/3EI + L/kGA) + M L^2/2EI, rz = V L^2/2EI + M L/EI.
    """
    over = L / EI
    return L / EA, over * (L * L) / 3.0 + L / kGA, over * L / 2.0, over


def stiffness_local(EA, EI, kGA, L):
    """Inverse of :func:`cantilever_local`: (EA/L, 12EI/(L^3(1+phi)), -6EI/(L^2(1+phi)),
    EI(4+phi)/(L(1+phi))), the exact Timoshenko stiffness of the end b with a clamped."""
    L2 = L * L
    phi = 12.0 * EI / (kGA * L2)
    b = EI / (L2 * L * (1.0 + phi))
    bL = b * L
    return EA / L, 12.0 * b, -6.0 * bL, (4.0 + phi) * bL * L


def rotate_sym(terms, cos, sin):
    """Global (..., 3, 3) symmetric matrix from local terms (xx, yy, y-rz, rz-rz) of a member whose
    local x axis is (cos, sin) (local y: x turned +90 degrees)."""
    axial, trans, coupling, rot = terms
    out = np.empty(np.shape(cos) + (3, 3))
    cc, ss, cs = cos * cos, sin * sin, cos * sin
    out[..., 0, 0] = axial * cc + trans * ss
    out[..., 1, 1] = axial * ss + trans * cc
    out[..., 0, 1] = out[..., 1, 0] = (axial - trans) * cs
    out[..., 0, 2] = out[..., 2, 0] = -sin * coupling
    out[..., 1, 2] = out[..., 2, 1] = cos * coupling
    out[..., 2, 2] = rot
    return out


def transport_flexibility(C, hx, hy):
    """H^T C H for the wrench transport H = I + e_rz h'^T, h' = (-hy, hx, 0): the flexibility C
    (at a point Q, symmetric) seen at a point b with r_b - r_Q = (hx, hy).  Every term is the
    flexibility of the same material seen through a lever arm; summing them over elements is exact."""
    cxr, cyr, crr = C[..., 0, 2], C[..., 1, 2], C[..., 2, 2]
    out = C.copy()
    xr = cxr - hy * crr                 # column rz: C e + (e^T C e) h'
    yr = cyr + hx * crr
    out[..., 0, 2] = out[..., 2, 0] = xr
    out[..., 1, 2] = out[..., 2, 1] = yr
    out[..., 0, 0] += -hy * (cxr + xr)
    out[..., 1, 1] += hx * (cyr + yr)
    xy = out[..., 0, 1] + hx * cxr - hy * yr
    out[..., 0, 1] = out[..., 1, 0] = xy
    return out


def inverse_sym3(F):
    """Inverse of stacked symmetric positive definite 3x3 matrices (..., 3, 3).

    Small stacks go to LAPACK (numpy's inv); large ones (a pose sweep: thousands of chains) are
    Jacobi-scaled to a unit diagonal and inverted by cofactors, 4-5 times faster than numpy's
    stacked inv, with the accuracy of an LU of the scaled matrix (its condition number is what
    the scaling leaves, ~1 to 10^3 for a beam's flexibility)."""
    if F.size <= 9 * 64:
        return np.linalg.inv(F)
    scale = 1.0 / np.sqrt(np.diagonal(F, axis1=-2, axis2=-1))
    S = F * scale[..., :, None] * scale[..., None, :]
    b, c, e = S[..., 0, 1], S[..., 0, 2], S[..., 1, 2]
    A, B, C = 1.0 - e * e, c * e - b, b * e - c
    D, E, G = 1.0 - c * c, b * c - e, 1.0 - b * b
    det = A + b * B + c * C
    out = np.empty_like(F)
    out[..., 0, 0], out[..., 1, 1], out[..., 2, 2] = A, D, G
    out[..., 0, 1] = out[..., 1, 0] = B
    out[..., 0, 2] = out[..., 2, 0] = C
    out[..., 1, 2] = out[..., 2, 1] = E
    out *= (scale / det[..., None])[..., :, None] * scale[..., None, :]
    return out


def wrench_at(W, hx, hy):
    """Wrench W at b moved to a point Q with r_b - r_Q = (hx, hy): same force, M + h x F."""
    out = W.copy()
    out[..., 2] += hx * W[..., 1] - hy * W[..., 0]
    return out


def release_projection(k, dx, dy, release):
    """Stiffness (..., 3, 3) with the released end rotations free, and the pieces for loads.

    A release at b frees the direction e_rz of d, one at a the direction g = (-dy, dx, 1) (the
    rotation of a moves b by g).  k_rel = k - kV (V^T k V)^-1 V^T k (exact static condensation:
    a beam released at one end keeps 3EI/L at the other).  Returns (k_rel, kV, S^-1) with the
    unreleased columns of V zero (S^-1 then acts as the identity on them)."""
    shape = k.shape[:-2]
    V = np.zeros(shape + (3, 2))
    V[..., 2, 0] = release[..., 1]
    V[..., 0, 1] = -dy * release[..., 0]
    V[..., 1, 1] = dx * release[..., 0]
    V[..., 2, 1] = release[..., 0]
    kV = k @ V
    S = np.swapaxes(V, -1, -2) @ kV
    both = release[..., 0] & release[..., 1]
    S[..., 0, 0] = np.where(release[..., 1], S[..., 0, 0], 1.0)
    S[..., 1, 1] = np.where(release[..., 0], S[..., 1, 1], 1.0)
    S[..., 0, 1] = np.where(both, S[..., 0, 1], 0.0)
    S[..., 1, 0] = np.where(both, S[..., 1, 0], 0.0)
    det = S[..., 0, 0] * S[..., 1, 1] - S[..., 0, 1] * S[..., 1, 0]
    S_inv = np.empty_like(S)
    S_inv[..., 0, 0], S_inv[..., 1, 1] = S[..., 1, 1] / det, S[..., 0, 0] / det
    S_inv[..., 0, 1], S_inv[..., 1, 0] = -S[..., 0, 1] / det, -S[..., 1, 0] / det
    k_rel = k - kV @ S_inv @ np.swapaxes(kV, -1, -2)
    return k_rel, kV, S_inv


def deformation_matrix(k, dx, dy):
    """The 6x6 global stiffness B^T k B (..., 6, 6) of a flexural element, B = [-G, I]
    (k symmetric)."""
    out = np.empty(k.shape[:-2] + (6, 6))
    kG = out[..., 3:, :3]                       # -k G, filled in place
    kG[...] = k
    kG[..., :, 2] += k[..., :, 1] * dx[..., None] - k[..., :, 0] * dy[..., None]   # k G
    top = out[..., :3, :3]
    top[...] = kG
    top[..., 2, :] += kG[..., 1, :] * dx[..., None] - kG[..., 0, :] * dy[..., None]  # G^T k G
    out[..., :3, 3:] = -np.swapaxes(kG, -1, -2)
    kG *= -1.0
    out[..., 3:, 3:] = k
    return out
