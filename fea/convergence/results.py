"""Immutable results of a convergence study, serialisable to JSON through ``to_dict()``."""

from __future__ import annotations

from dataclasses import dataclass

from linkfinger.fea.convergence.richardson import Convergence, TripletResult


@dataclass(frozen=True)
class QuantityResult:
    """One quantity over all levels; tuples run coarse -> fine (the order the levels were run).

    triplets[k] uses levels k, k+1, k+2, so triplets[-1] (the three finest) carries the reported
    order, extrapolate and GCI; the earlier triplets show whether the classification is stable.
    """

    name: str
    unit: str
    n_dof: tuple[int, ...]
    h: tuple[float, ...]
    values: tuple[float, ...]
    triplets: tuple[TripletResult, ...]

    @property
    def estimate(self) -> TripletResult:
        return self.triplets[-1]

    @property
    def classification(self) -> Convergence:
        return self.estimate.classification

    @property
    def label(self) -> str:
        return self.estimate.label

    @property
    def observed_order(self) -> float | None:
        return self.estimate.observed_order

    @property
    def extrapolated(self) -> float | None:
        return self.estimate.extrapolated

    @property
    def gci_fine(self) -> float | None:
        return self.estimate.gci_fine

    @property
    def classifications(self) -> tuple[Convergence, ...]:
        return tuple(t.classification for t in self.triplets)

    def to_dict(self) -> dict:
        finest = self.estimate
        return {
            "name": self.name,
            "unit": self.unit,
            "n_dof": list(self.n_dof),
            "h": list(self.h),
            "values": list(self.values),
            "classification": finest.classification.value,
            "label": finest.label,
            "convergence_ratio": finest.convergence_ratio,
            "observed_order": finest.observed_order,
            "extrapolated": finest.extrapolated,
            "approx_relative_error": finest.approx_relative_error,
            "extrapolated_relative_error": finest.extrapolated_relative_error,
            "gci_fine": finest.gci_fine,
            "gci_coarse": finest.gci_coarse,
            "asymptotic_ratio": finest.asymptotic_ratio,
            "error_band": finest.error_band,
            "note": finest.note,
            "triplet_classifications": [c.value for c in self.classifications],
            "triplets": [t.to_dict() for t in self.triplets],
        }


@dataclass(frozen=True)
class StudyResult:
    """All quantities of one study; n_dof and h per level, coarse -> fine; h in ``h_unit``."""

    n_dof: tuple[int, ...]
    h: tuple[float, ...]
    h_unit: str
    safety_factor: float
    quantities: tuple[QuantityResult, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(q.name for q in self.quantities)

    def __getitem__(self, name: str) -> QuantityResult:
        for quantity in self.quantities:
            if quantity.name == name:
                return quantity
        raise KeyError(f"quantity {name!r} not in study; available: {', '.join(self.names)}")

    @property
    def refinement_ratios(self) -> tuple[float, ...]:
        return tuple(coarse / fine for coarse, fine in zip(self.h[:-1], self.h[1:]))

    def to_dict(self) -> dict:
        return {
            "n_dof": list(self.n_dof),
            "h": list(self.h),
            "h_unit": self.h_unit,
            "refinement_ratios": list(self.refinement_ratios),
            "safety_factor": self.safety_factor,
            "quantities": {q.name: q.to_dict() for q in self.quantities},
        }
