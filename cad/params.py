"""Declared, range-checked design parameters.

Every user-settable number in linkfinger is a dataclass field declared with :func:`param`: its
default, unit, one-line meaning and valid range live in one place, so validation, the commented
``linkfinger init`` file, ``--set`` overrides and the README table are all generated from the same
declaration and cannot drift apart.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import MISSING, Field
from typing import Any

from linkfinger.cad.errors import InputError

TINY = 1e-9  # smallest value a strictly positive float parameter may take


class ParameterError(InputError):
    """A parameter has a value outside what is allowed.

    The message is one line naming the parameter, the offending value and what is allowed, e.g.
    ``linkage.AB = -5 mm: must be > 0 and <= 1000 mm``.
    """

    def __init__(self, name: str, value: Any, allowed: str, unit: str = ""):
        self.name = name
        self.value = value
        self.allowed = allowed
        shown = _format_value(value)
        if unit and isinstance(value, (int, float)) and not isinstance(value, bool):
            shown = f"{shown} {unit}"
        super().__init__(f"{name} = {shown}: {allowed}")


def _format_value(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, str):
        return repr(value)
    return str(value)


def param(
    default: Any,
    *,
    unit: str = "",
    doc: str = "",
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    choices: tuple[str, ...] | None = None,
    kind: type | None = None,
    auto: str = "",
    what: str = "size",
) -> Any:
    """Declare a parameter field.

    Its type is the type of ``default`` unless ``kind`` is given. A default of None means the value
    is derived from other parameters unless set; ``auto`` says how (shown in docs and errors).
    ``what`` names the thing in a few words for the message about a positive length under a tenth of its
    lower bound ("0.04 mm is far below a plausible finger link"), which is how metres typed for mm show.
    """
    if kind is None:
        if default is None:
            raise TypeError("a parameter with a None default needs an explicit kind")
        kind = tuple if isinstance(default, tuple) else type(default)
    meta = dict(unit=unit, doc=doc, gt=gt, ge=ge, lt=lt, le=le, choices=choices, kind=kind, auto=auto,
                what=what)
    if isinstance(default, (list, dict, set)):
        raise TypeError("mutable defaults are not allowed for parameters")
    return dataclasses.field(default=default, metadata=meta)


def describe_range(meta: dict) -> str:
    """Human form of a field's allowed values, e.g. 'must be > 0 and <= 1000 mm'."""
    unit = f" {meta['unit']}" if meta.get("unit") else ""
    if meta.get("choices"):
        return "must be one of " + ", ".join(repr(c) for c in meta["choices"])
    kind = meta.get("kind")
    if kind is bool:
        return "must be true or false"
    if kind is str:
        return "must be a string"
    parts = []
    for key, symbol in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        bound = meta.get(key)
        if bound is not None:
            parts.append(f"{symbol} {_format_value(float(bound))}")
    noun = "an integer" if kind is int else "a finite number"
    text = f"must be {noun}" if not parts else f"must be {noun} " + " and ".join(parts) + unit
    if meta.get("auto"):
        text += f" (or left out: {meta['auto']})"
    return text


def parameter_fields(obj_or_cls) -> Iterator[Field]:
    """The declared parameter fields of a parameter dataclass (fields made with :func:`param`)."""
    for f in dataclasses.fields(obj_or_cls):
        if "kind" in f.metadata:
            yield f


def check_value(name: str, value: Any, meta: dict) -> Any:
    """Validate (and normalise int -> float) one value against its declaration; return it."""
    kind = meta["kind"]
    unit = meta.get("unit", "")
    allowed = describe_range(meta)
    if value is None and meta.get("auto"):
        return None
    if kind is bool:
        if not isinstance(value, bool):
            raise ParameterError(name, value, allowed)
        return value
    if kind is str:
        if not isinstance(value, str):
            raise ParameterError(name, value, allowed)
        if meta.get("choices") and value not in meta["choices"]:
            raise ParameterError(name, value, allowed)
        return value
    if kind is tuple:
        if not isinstance(value, (tuple, list)):
            raise ParameterError(name, value, "must be a list")
        return tuple(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, value, allowed)
    if kind is int:
        if isinstance(value, float):
            if not value.is_integer():
                raise ParameterError(name, value, allowed, unit)
            value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(name, value, allowed, unit)
    bounds_ok = (
        (meta.get("gt") is None or value > meta["gt"])
        and (meta.get("ge") is None or value >= meta["ge"])
        and (meta.get("lt") is None or value < meta["lt"])
        and (meta.get("le") is None or value <= meta["le"])
    )
    if not bounds_ok:
        low = next((meta[k] for k in ("gt", "ge") if meta.get(k) is not None), None)
        if unit == "mm" and low is not None and 0.0 < value < 0.1 * low:
            # a length this far under its floor is most often metres typed for mm
            raise ParameterError(name, value, f"lengths are in mm; {value:g} mm is far below a plausible "
                                 f"{meta.get('what') or 'size'}; {allowed}")
        raise ParameterError(name, value, allowed, unit)
    if meta.get("gt") == 0.0 and kind is not int and value < TINY:
        # a "positive" 1e-300 vanishes in the squares and powers derived from it (areas, inertias)
        raise ParameterError(name, value, f"{allowed} (and >= {TINY:g}: smaller values vanish in the analysis)", unit)
    return value


def check_fields(obj, section: str) -> None:
    """Check every declared field of ``obj`` against its range; raise ParameterError on the first bad one."""
    for f in parameter_fields(obj):
        check_value(f"{section}.{f.name}", getattr(obj, f.name), f.metadata)


def defaults_of(cls) -> dict[str, Any]:
    return {f.name: f.default for f in parameter_fields(cls) if f.default is not MISSING}
