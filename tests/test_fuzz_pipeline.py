"""Random parameter sets never crash the pipeline: a clean result or one clean error line.

Hypothesis draws a few ``section.key`` overrides at a time (in range, just outside, NaN, inf,
huge, negative, zero, wrong types) and feeds them through ``load_config(overrides=...)`` as the
command line's ``--set`` would, then through the cheap pipeline steps: the kinematics pose
table, the three CAD solids, the beam sections cut from them and the frame analysis at the
middle of the stroke. Every outcome must be either a result or a ValueError/OSError whose
message is one line naming the parameter (or the pose) it is about; any other exception
(IndexError, ZeroDivisionError, TypeError, manifold3d's RuntimeError ...) is a validation gap.
"""

from __future__ import annotations

import math
import re
import warnings

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from linkfinger.cad import kinematics, solids
from linkfinger.cad.params import parameter_fields
from linkfinger.pipeline.config.loader import load_config, sections
from linkfinger.pipeline.finger.load_case import analyse_pose
from linkfinger.pipeline.finger.sections import finger_sections
from linkfinger.pipeline.report.kinematics import kinematics_data

# Every declared key: "section.key" -> (field metadata, default value).
FIELDS = {
    f"{name}.{f.name}": (f.metadata, getattr(obj, f.name))
    for name, obj in sections().items()
    for f in parameter_fields(obj)
}
# Fields whose in-range values make the solids or the frame expensive (finer meshes, more
# elements): in-range draws are kept near the cheap end so the test stays fast; out-of-range
# values are still drawn for them.
CHEAP_RANGE = {
    "parts.segments": (8, 64),
    "parts.fillet_steps": (1, 6),
    "parts.sweep_step_deg": (1.0, 10.0),
    "fea.elements_per_bone": (1, 10),
    "fea.elements_per_arm": (1, 10),
    "fea.stations_per_element": (2, 30),
    "fea.sweep_poses": (2, 50),
}
POSE_WORDS = re.compile(r"\b(CD|DG|poses|segments)\b")


def names_a_parameter(message: str) -> bool:
    """'linkage.AB', or a section and one of its keys ('material ... uts = 1 MPa'), or the pose."""
    for key in FIELDS:
        section, name = key.split(".")
        if key in message or (section in message and re.search(rf"\b{re.escape(name)}\b", message)):
            return True
    return bool(POSE_WORDS.search(message))


def _toml(value) -> str:
    """``value`` as the text after ``--set key=`` (a TOML value, or bare words the CLI accepts)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    return str(value)


def _numeric_values(key, meta, default):
    low = next((meta[k] for k in ("gt", "ge") if meta.get(k) is not None), None)
    high = next((meta[k] for k in ("lt", "le") if meta.get(k) is not None), None)
    integer = meta["kind"] is int
    if key in CHEAP_RANGE:
        lo, hi = CHEAP_RANGE[key]
        near = st.integers(lo, hi) if integer else st.floats(lo, hi)
        anywhere = near
    else:
        base = default if isinstance(default, (int, float)) and default else 1.0
        # close to the default most random designs stay assemblable, so the later steps run
        near = st.floats(0.7, 1.4).map(lambda f: base * f)
        near = near.map(round) if integer else near
        anywhere = near
        if low is not None and high is not None:
            anywhere = st.integers(int(low), int(high)) if integer else st.floats(low, high, allow_nan=False)
    edges = [b for b in (low, high) if b is not None]
    outside = [b + d for b in edges for d in (-1.0, -1e-9, 0.0, 1e-9, 1.0)]
    specials = st.sampled_from([0, -1, -1e6, 1e6, 1e308, 1e-300, float("nan"), float("inf"),
                                float("-inf")] + outside)
    return st.one_of(near, near, near, anywhere, specials)


def _wrong_types():
    return st.one_of(
        st.text(max_size=6),
        st.booleans(),
        st.lists(st.integers(-5, 5), max_size=3),
        st.just({"a": 1}),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-(10**20), 10**20),
    )


def values_for(key):
    meta, default = FIELDS[key]
    kind = meta["kind"]
    if meta.get("choices"):
        right = st.sampled_from(meta["choices"])
    elif kind is bool:
        right = st.booleans()
    elif kind is tuple:  # print.build_volume
        size = st.one_of(st.floats(1.0, 400.0), st.sampled_from([0.0, -1.0, float("nan"), 1e9]))
        right = st.lists(size, min_size=0, max_size=4)
    else:
        right = _numeric_values(key, meta, default)
    return st.one_of(right, right, right, right, _wrong_types())  # mostly the right type


def _assign(keys):
    return st.tuples(*(values_for(k).map(lambda v, k=k: f"{k}={_toml(v)}") for k in keys))


few_keys = st.lists(st.sampled_from(sorted(FIELDS)), min_size=1, max_size=4, unique=True).flatmap(_assign)
LINKAGE_LENGTHS = ("AB", "BH", "HJ", "AC", "AE", "BD", "BF", "GH", "HI", "JK", "LJ")


PART_SIZES = ("width", "height", "tongue_width", "lug_radius", "pad_radius", "pin_diameter", "fillet_radius",
              "string_diameter", "loop_hole_diameter", "min_wall")


@st.composite
def scaled_designs(draw):
    """The paper's finger scaled as a whole (linkage, and sometimes the part sizes, from tiny to
    huge) plus a few other keys: reaches the solids and the frame far more often than independent
    draws do."""
    scale = draw(st.one_of(st.floats(0.8, 30.0), st.floats(0.05, 1.0),
                           st.sampled_from([1e-3, 1e-6, 0.0, 1e3, 1e6])))
    linkage, parts = sections()["linkage"], sections()["parts"]
    texts = [f"linkage.{k}={_toml(getattr(linkage, k) * scale)}" for k in LINKAGE_LENGTHS]
    texts.append(f"linkage.stroke={_toml(draw(st.floats(0.05, 0.3)) * 7.0 * scale)}")
    if draw(st.booleans()):
        part_scale = min(scale, draw(st.floats(0.3, 3.5)))
        texts += [f"parts.{k}={_toml(getattr(parts, k) * part_scale)}" for k in PART_SIZES]
    return tuple(texts) + draw(few_keys)


overrides = st.one_of(few_keys, scaled_designs())


def _clean_error(exc: BaseException, texts) -> None:
    message = str(exc)
    assert isinstance(exc, (ValueError, OSError)), f"{type(exc).__name__} escaped for {texts}: {message}"
    assert message and "\n" not in message, f"not one line for {texts}: {message!r}"
    assert names_a_parameter(message), f"names no parameter for {texts}: {message}"


def run_pipeline(texts) -> str:
    """The cheap pipeline on ``--set`` overrides ``texts``; return how far it got."""
    config = load_config(overrides=list(texts))
    config.validate()
    linkage = config.design.linkage
    data = kinematics_data(linkage, kinematics.coupled_path(linkage, 4))
    assert all(math.isfinite(p["pip_deg"]) and math.isfinite(p["dip_deg"]) for p in data["poses"])
    parts = solids.build_parts(config.design)
    assert all(p.volume() > 0 for p in parts.values())
    beam_sections = finger_sections(config.design, config.fea.elements_per_bone)
    cd = sum(linkage.range_of("CD")) / 2
    dg = sum(linkage.range_of("DG")) / 2
    result = analyse_pose(config, beam_sections, cd, dg)
    assert result.max_von_mises >= 0 and not math.isnan(result.fos)
    return "analysed"


# derandomize: the same 500 examples every run, so CI is reproducible (widen with a local seed)
@settings(max_examples=500, deadline=None, database=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(overrides)
def test_random_parameter_sets_give_a_result_or_a_clean_error(texts):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            event(run_pipeline(texts))
        except AssertionError:
            raise
        except Exception as exc:  # noqa: BLE001 - the point is to classify whatever escapes
            event(f"clean {type(exc).__name__}")
            _clean_error(exc, texts)


def test_zero_tip_offset_is_refused_before_the_frame_is_built():
    # found by this fuzz test: JK = 0 gave the J-K member zero length, a NaN cut plane and a
    # RuntimeError from manifold3d out of finger_sections
    with pytest.raises(ValueError, match=r"linkage\.JK = 0 mm: must be > 0 mm for the frame FEA"):
        run_pipeline(("linkage.JK=0",))
    assert run_pipeline(("linkage.JK=0.5",)) == "analysed"  # a short tip member still works


def test_vanishing_positive_value_is_refused_by_name():
    # found by this fuzz test: loads.string_diameter = 1e-300 passed "> 0", its area underflowed to
    # 0 and the frame refused "A = 0.0" without naming the parameter
    with pytest.raises(ValueError, match=r"loads\.string_diameter = 1e-300 mm: .*>= 1e-09"):
        run_pipeline(("loads.string_diameter=1e-300",))


def test_pin_hole_wider_than_the_lug_window_still_analyses():
    # found by this fuzz test: a cut of the arm A-C inside a pin hole wider than the lug window
    # raised "misses the solid"; such cuts are now skipped like cuts a hole splits
    assert run_pipeline(("parts.pin_clearance=1.8567997440109982",)) == "analysed"
