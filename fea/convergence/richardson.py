"""Three-level Richardson extrapolation and the Grid Convergence Index (GCI).

Procedure of Celik, Ghia, Roache, Freitas, Coleman & Raad (2008), "Procedure for estimation and
reporting of uncertainty due to discretization in CFD applications", J. Fluids Eng. 130(7) 078001,
with the coarse-level GCI and asymptotic-range check of Roache (1998) as used on the NASA NPARC
page "Examining spatial (grid) convergence".

Index 1 is the finest level and 3 the coarsest, as in the paper; e21 = f2 - f1, e32 = f3 - f2.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from enum import StrEnum

from scipy.optimize import brentq

from ..errors import InputError

DEFAULT_SAFETY_FACTOR = 1.25
# Differences below this fraction of the largest |f| are treated as round-off (or, when the caller
# raises it, as the noise floor of its solutions, e.g. re-meshing).
DEFAULT_ROUND_OFF = 1e-12
# Without an observed order, Roache's factor of safety for an assumed one: the GCI of a quantity
# whose finest change is below the noise floor is bounded by this times that change.
UNOBSERVED_ORDER_SAFETY_FACTOR = 3.0
# An order this high only arises from differences at noise level; it also bounds r^p in floats.
MAX_ORDER = 200.0


class Convergence(StrEnum):
    CONVERGED = "converged"
    MONOTONE = "monotone"
    OSCILLATORY = "oscillatory"
    DIVERGENT = "divergent"

    @property
    def label(self) -> str:
        return _LABELS[self]


_LABELS = {
    Convergence.CONVERGED: "converged, at the noise floor",
    Convergence.MONOTONE: "monotone",
    Convergence.OSCILLATORY: "oscillatory",
    Convergence.DIVERGENT: "singular / mesh-dependent",
}


@dataclass(frozen=True)
class TripletResult:
    """Richardson/GCI estimate from three levels; tuples are ordered (fine, medium, coarse).

    convergence_ratio is R = (f2 - f1)/(f3 - f2) as defined by Celik; the classification uses it
    scaled by ln(r32)/ln(r21) so that non-constant refinement ratios are judged fairly (identical to
    R when r21 == r32). Relative errors and GCIs are fractions (0.01 = 1 %); error_band is the
    fine-level GCI in the units of f. Fields that do not apply are None. For oscillatory
    sequences p uses s = -1 and the extrapolate the ordinary formula, as in Celik's Table 1; both
    are rougher there than for monotone sequences.
    """

    h: tuple[float, float, float]
    values: tuple[float, float, float]
    r21: float
    r32: float
    convergence_ratio: float | None
    classification: Convergence
    observed_order: float | None
    extrapolated: float | None
    approx_relative_error: float | None
    extrapolated_relative_error: float | None
    gci_fine: float | None
    gci_coarse: float | None
    asymptotic_ratio: float | None
    error_band: float | None
    note: str

    @property
    def label(self) -> str:
        return self.classification.label

    def to_dict(self) -> dict:
        data = asdict(self)
        data["classification"] = self.classification.value
        data["label"] = self.label
        data["h"] = list(self.h)
        data["values"] = list(self.values)
        return data


def _check_triplet(values, h, safety_factor: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if len(values) != 3 or len(h) != 3:
        raise InputError(
            f"values and h must each hold 3 entries (fine, medium, coarse), got {len(values)} and {len(h)}"
        )
    f = tuple(float(v) for v in values)
    hh = tuple(float(v) for v in h)
    if not all(math.isfinite(v) for v in f):
        raise InputError(f"values must be finite, got {f}")
    if not all(math.isfinite(v) and v > 0.0 for v in hh):
        raise InputError(f"h must be finite and > 0, got {hh}")
    if not hh[0] < hh[1] < hh[2]:
        raise InputError(f"h must increase from fine to coarse (h1 < h2 < h3), got {hh}")
    if not (math.isfinite(safety_factor) and safety_factor > 0.0):
        raise InputError(f"safety_factor must be finite and > 0, got {safety_factor}")
    return f, hh


def _log_rp_minus_s(r: float, p: float, s: float) -> float:
    """ln(r^p - s) written as p ln r + ln(1 - s r^-p): no overflow at large p, exact near p = 0."""
    x = p * math.log(r)
    return x + (math.log(-math.expm1(-x)) if s > 0 else math.log1p(math.exp(-x)))


def _q(p: float, r21: float, r32: float, s: float) -> float:
    if p == 0.0:
        # limit p -> 0: ln r21 / ln r32 for s = +1, ln(2/2) = 0 for s = -1
        return math.log(math.log(r21) / math.log(r32)) if s > 0 else 0.0
    return _log_rp_minus_s(r21, p, s) - _log_rp_minus_s(r32, p, s)


def observed_order(
    e21: float,
    e32: float,
    r21: float,
    r32: float,
    *,
    tolerance: float = 1e-14,
    max_iterations: int = 500,
) -> float:
    """Observed order p from Celik's fixed point p = |ln|e32/e21| + q(p)| / ln r21.

    The fixed-point map does not contract when r32 is much larger than r21 (its slope tends to
    1 - ln r32/ln r21); the same equation is then solved by bracketing. p is unique because
    ln|e32/e21| = p ln r21 - q(p) increases monotonically with p for either sign s.
    """
    if e21 == 0.0 or e32 == 0.0:
        raise InputError(f"e21 and e32 must be non-zero to define an order, got e21={e21}, e32={e32}")
    if not (r21 > 1.0 and r32 > 1.0 and math.isfinite(r21) and math.isfinite(r32)):
        raise InputError(f"refinement ratios r21 and r32 must be finite and > 1, got r21={r21}, r32={r32}")
    s = math.copysign(1.0, e32 / e21)
    ln_ratio = math.log(abs(e32 / e21))
    ln_r21 = math.log(r21)

    def residual(p: float) -> float:
        return p * ln_r21 - _q(p, r21, r32, s) - ln_ratio

    if residual(0.0) >= 0.0:
        raise InputError(
            f"no positive order: |e32/e21| = {abs(e32 / e21):.6g} does not exceed its p -> 0 limit "
            f"for r21={r21:.6g}, r32={r32:.6g} (sequence is not converging)"
        )
    p = abs(ln_ratio) / ln_r21
    for _ in range(max_iterations):
        p_next = abs(ln_ratio + _q(p, r21, r32, s)) / ln_r21
        if not p_next <= MAX_ORDER:
            break
        if abs(p_next - p) <= tolerance * max(1.0, p_next):
            # The outer |.| admits a spurious fixed point where ln|e32/e21| + q(p) < 0.
            if abs(residual(p_next)) <= 1e-9 * max(1.0, abs(ln_ratio)):
                return p_next
            break
        p = p_next
    upper = 1.0
    while residual(upper) < 0.0:
        upper *= 2.0
        if upper > MAX_ORDER:
            raise InputError(f"observed order must be <= {MAX_ORDER:g}, got more for e21={e21}, e32={e32}")
    return brentq(residual, 0.0, upper, xtol=1e-15, rtol=1e-15, maxiter=500)


def classify(e21: float, e32: float, r21: float, r32: float, scale: float, round_off: float) -> Convergence:
    """Monotone 0 < R < 1, oscillatory R < 0 (|R| < 1), divergent otherwise; R scaled as described."""
    tiny = round_off * scale
    fine_static = abs(e21) <= tiny
    coarse_static = abs(e32) <= tiny
    if fine_static:
        return Convergence.CONVERGED
    if coarse_static:
        return Convergence.DIVERGENT
    ratio = e21 / e32
    if ratio < 0.0:
        return Convergence.OSCILLATORY if abs(ratio) < 1.0 else Convergence.DIVERGENT
    scaled = ratio * math.log(r32) / math.log(r21)
    return Convergence.MONOTONE if scaled < 1.0 else Convergence.DIVERGENT


def richardson_triplet(
    values,
    h,
    *,
    safety_factor: float = DEFAULT_SAFETY_FACTOR,
    round_off: float = DEFAULT_ROUND_OFF,
) -> TripletResult:
    """Celik (2008) procedure for three levels given fine-first as (f1, f2, f3) and (h1, h2, h3)."""
    (f1, f2, f3), (h1, h2, h3) = _check_triplet(values, h, safety_factor)
    if not (math.isfinite(round_off) and 0.0 <= round_off < 1.0):
        raise InputError(f"round_off must be in [0, 1), got {round_off}")
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    ratio = e21 / e32 if e32 != 0.0 else None
    scale = max(abs(f1), abs(f2), abs(f3))
    kind = classify(e21, e32, r21, r32, scale, round_off)
    common = dict(h=(h1, h2, h3), values=(f1, f2, f3), r21=r21, r32=r32, convergence_ratio=ratio,
                  classification=kind)

    if kind is Convergence.CONVERGED:
        relative = _relative(e21, f1)
        bound = None if relative is None else UNOBSERVED_ORDER_SAFETY_FACTOR * relative
        return TripletResult(
            **common, observed_order=None, extrapolated=f1, approx_relative_error=relative,
            extrapolated_relative_error=None, gci_fine=bound, gci_coarse=None,
            asymptotic_ratio=None, error_band=UNOBSERVED_ORDER_SAFETY_FACTOR * abs(e21),
            note=(f"finest two levels differ by less than the noise floor ({round_off:.3g} of |f|): no order "
                  f"can be observed; GCI bounded by {UNOBSERVED_ORDER_SAFETY_FACTOR:g} x the last change"),
        )
    if kind is Convergence.DIVERGENT:
        return TripletResult(
            **common, observed_order=None, extrapolated=None, approx_relative_error=_relative(e21, f1),
            extrapolated_relative_error=None, gci_fine=None, gci_coarse=None, asymptotic_ratio=None,
            error_band=None,
            note="differences do not shrink under refinement: singular or mesh-dependent, no GCI",
        )

    p = observed_order(e21, e32, r21, r32)
    r21p_minus_1 = math.expm1(p * math.log(r21))
    r32p_minus_1 = math.expm1(p * math.log(r32))
    extrapolated = f1 - e21 / r21p_minus_1  # = (r21^p f1 - f2)/(r21^p - 1), less cancellation
    e_a21 = _relative(e21, f1)
    e_a32 = _relative(e32, f2)
    gci_fine = None if e_a21 is None else safety_factor * e_a21 / r21p_minus_1
    gci_coarse = None if e_a32 is None else safety_factor * e_a32 / r32p_minus_1
    if gci_fine is not None and gci_fine > 0.0 and gci_coarse is not None:
        asymptotic = gci_coarse / ((r21p_minus_1 + 1.0) * gci_fine)
    else:
        asymptotic = None
    note = ""
    if kind is Convergence.OSCILLATORY:
        note = ("oscillatory: p from |R| (s = -1); Celik et al. advise confirming with further "
                "levels, the GCI is less reliable")
    if e_a21 is None:
        note = (note + "; " if note else "") + "f1 = 0: relative errors undefined, see error_band"
    return TripletResult(
        **common, observed_order=p, extrapolated=extrapolated, approx_relative_error=e_a21,
        extrapolated_relative_error=_relative(extrapolated - f1, extrapolated),
        gci_fine=gci_fine, gci_coarse=gci_coarse, asymptotic_ratio=asymptotic,
        error_band=safety_factor * abs(e21) / r21p_minus_1, note=note,
    )


def _relative(difference: float, reference: float) -> float | None:
    return abs(difference / reference) if reference != 0.0 else None
