"""Run a model at successive refinement levels and analyse every reported quantity."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

from tqdm import tqdm

from linkfinger.fea.convergence.results import QuantityResult, StudyResult
from linkfinger.fea.convergence.richardson import DEFAULT_ROUND_OFF, DEFAULT_SAFETY_FACTOR, richardson_triplet

from ..errors import InputError, InputTypeError

MIN_LEVELS = 3


@dataclass(frozen=True)
class LevelResult:
    """What a model builder reports for one refinement level.

    n_dof: number of degrees of freedom; h: representative element size (e.g. from
    ``representative_h``); values: quantity name -> scalar result at this level.
    """

    n_dof: int
    h: float
    values: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))


ModelBuilder = Callable[[int], "LevelResult | tuple[int, float, Mapping[str, float]]"]


def representative_h(measure: float, n_elements: int, dimension: int) -> float:
    """Celik's representative size h = (measure / N)^(1/d): length, area or volume per element."""
    if dimension not in (1, 2, 3):
        raise InputError(f"dimension must be 1, 2 or 3, got {dimension}")
    if not (math.isfinite(measure) and measure > 0.0):
        raise InputError(f"measure must be finite and > 0, got {measure}")
    if int(n_elements) != n_elements or n_elements < 1:
        raise InputError(f"n_elements must be a positive integer, got {n_elements}")
    return (measure / n_elements) ** (1.0 / dimension)


def _as_level(level: int, raw) -> LevelResult:
    if isinstance(raw, LevelResult):
        result = raw
    elif isinstance(raw, tuple) and len(raw) == 3:
        result = LevelResult(*raw)
    else:
        raise InputTypeError(
            f"model builder for level {level} must return LevelResult or (n_dof, h, values), "
            f"got {type(raw).__name__}"
        )
    if isinstance(result.n_dof, bool) or int(result.n_dof) != result.n_dof or result.n_dof < 1:
        raise InputError(f"n_dof at level {level} must be a positive integer, got {result.n_dof}")
    if not (math.isfinite(result.h) and result.h > 0.0):
        raise InputError(f"h at level {level} must be finite and > 0, got {result.h}")
    if not result.values:
        raise InputError(f"values at level {level} must name at least one quantity, got none")
    for name, value in result.values.items():
        if not math.isfinite(value):
            raise InputError(f"value of {name!r} at level {level} must be finite, got {value}")
    return result


def analyse_levels(
    levels: Sequence,
    *,
    safety_factor: float = DEFAULT_SAFETY_FACTOR,
    units: Mapping[str, str] | None = None,
    h_unit: str = "mm",
    refinement_ratio: float | None = None,
    ratio_tolerance: float = 0.1,
    round_off: float = DEFAULT_ROUND_OFF,
) -> StudyResult:
    """Analyse results already computed, coarse -> fine (LevelResult or (n_dof, h, values) each).

    If refinement_ratio is given, every h_coarse/h_fine must lie within ratio_tolerance
    (relative) of it; the analysis itself handles non-constant ratios (Celik 2008).
    """
    if len(levels) < MIN_LEVELS:
        raise InputError(f"levels must hold at least {MIN_LEVELS} refinement levels, got {len(levels)}")
    results = [_as_level(k, raw) for k, raw in enumerate(levels)]
    names = list(results[0].values)
    for k, result in enumerate(results[1:], start=1):
        if set(result.values) != set(names):
            raise InputError(
                f"quantities at level {k} must match level 0 ({sorted(names)}), got {sorted(result.values)}"
            )
    h = tuple(float(r.h) for r in results)
    for k in range(1, len(h)):
        if not h[k] < h[k - 1]:
            raise InputError(f"h must decrease with level, got h[{k - 1}]={h[k - 1]} and h[{k}]={h[k]}")
    n_dof = tuple(int(r.n_dof) for r in results)
    for k in range(1, len(n_dof)):
        if not n_dof[k] > n_dof[k - 1]:
            raise InputError(
                f"n_dof must increase with level, got n_dof[{k - 1}]={n_dof[k - 1]} and n_dof[{k}]={n_dof[k]}"
            )
    if refinement_ratio is not None:
        _check_ratios(h, refinement_ratio, ratio_tolerance)
    units = dict(units or {})
    unknown = set(units) - set(names)
    if unknown:
        raise InputError(f"units name unknown quantities {sorted(unknown)}; quantities are {sorted(names)}")

    quantities = []
    for name in names:
        values = tuple(float(r.values[name]) for r in results)
        triplets = tuple(
            richardson_triplet(values[k:k + 3][::-1], h[k:k + 3][::-1],
                               safety_factor=safety_factor, round_off=round_off)
            for k in range(len(values) - 2)
        )
        quantities.append(QuantityResult(name=name, unit=units.get(name, ""), n_dof=n_dof, h=h,
                                         values=values, triplets=triplets))
    return StudyResult(n_dof=n_dof, h=h, h_unit=h_unit, safety_factor=float(safety_factor),
                       quantities=tuple(quantities))


def _check_ratios(h: tuple[float, ...], nominal: float, tolerance: float) -> None:
    if not (math.isfinite(nominal) and nominal > 1.0):
        raise InputError(f"refinement_ratio must be finite and > 1, got {nominal}")
    if not (math.isfinite(tolerance) and tolerance >= 0.0):
        raise InputError(f"ratio_tolerance must be finite and >= 0, got {tolerance}")
    for k in range(1, len(h)):
        ratio = h[k - 1] / h[k]
        if abs(ratio / nominal - 1.0) > tolerance:
            raise InputError(
                f"h[{k - 1}]/h[{k}] = {ratio:.4g} must be within {tolerance:.0%} of "
                f"refinement_ratio={nominal:.4g}"
            )


def run_study(
    build: ModelBuilder,
    *,
    levels: int = 4,
    refinement_ratio: float | None = 2.0,
    ratio_tolerance: float = 0.1,
    safety_factor: float = DEFAULT_SAFETY_FACTOR,
    units: Mapping[str, str] | None = None,
    h_unit: str = "mm",
    progress: bool = True,
    round_off: float = DEFAULT_ROUND_OFF,
) -> StudyResult:
    """Call ``build(level)`` for level = 0 (coarsest) .. levels-1 and analyse the results.

    The builder chooses the mesh for each level; it should shrink h by refinement_ratio per
    level, which is checked against the h it reports (None skips the check). A tqdm bar is drawn
    on stderr while levels run unless progress=False or stderr is not a terminal.
    """
    if isinstance(levels, bool) or int(levels) != levels or levels < MIN_LEVELS:
        raise InputError(f"levels must be an integer >= {MIN_LEVELS}, got {levels}")
    if refinement_ratio is not None and not (math.isfinite(refinement_ratio) and refinement_ratio > 1.0):
        raise InputError(f"refinement_ratio must be finite and > 1, got {refinement_ratio}")
    if not callable(build):
        raise InputTypeError(f"build must be callable level -> LevelResult, got {type(build).__name__}")
    show = progress and sys.stderr.isatty()
    results = []
    with tqdm(total=int(levels), desc="mesh levels", unit="level", file=sys.stderr,
              disable=not show, leave=False) as bar:
        for level in range(int(levels)):
            result = _as_level(level, build(level))
            results.append(result)
            bar.set_postfix(N=result.n_dof, h=f"{result.h:.3g}")
            bar.update()
    return analyse_levels(results, safety_factor=safety_factor, units=units, h_unit=h_unit,
                          refinement_ratio=refinement_ratio, ratio_tolerance=ratio_tolerance,
                          round_off=round_off)
