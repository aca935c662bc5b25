"""The corner stress concentrations the gate uses: at every re-entrant corner, Kt x the frame's stress.

Beam theory gives the nominal stress where a section steps, nothing about the peak in the corner.
Every inside corner of the solids is filleted with ``parts.corner_fillet_radius``
(``cad.solids_lug_roots``, ``cad.solids_joint_cuts``); the frame has a station where each fillet ends on its narrow side
(``finger.sections.corner_stations``), and each such station gets a factor:

- lug roots (finger plane, x-y), measured on the plane model of the part at the pose
  (``gate_models``, its mesh refined at the fillets): the peak von Mises near the fillets, scaled
  from the model's thickness to the real one there (stress in a plate goes as 1 / thickness), over
  the frame's von Mises at the arm's root station. The peak holds all the loads' contributions (the
  lug's bending and the bone's passing the corner); the factor assumes they keep their proportion at
  other poses, so the gate measures it again at the worst pose the factors give (``verdict``);
- thickness steps (x-z): a tongue shoulder and a fork's slot bottom. The bone's in-plane bending
  stress is uniform across z, so each layer is a flat bar in tension stepping from the wide to the
  narrow thickness: the Kt of a ``SteppedBar`` (tongue) or ``SlottedBar`` (fork) in tension,
  measured with the plane-stress model (``fea.continuum.stepped_bar``, checked against Peterson's
  chart in the tests), the wide thickness capped at ``STEP_RATIO_CAP`` x the narrow one (beyond it
  Kt rises by < 2 %, measured to 10).

The gate multiplies the frame's stress at each station by its factor at every pose of the sweep. A
sharp corner (radius 0) has no Kt: the peak there is singular, so the gate fails and says so.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from functools import lru_cache

from linkfinger.cad.solids_joint_cuts import FORK_SLOT_BOTTOM, TONGUE_SHOULDER
from linkfinger.fea.continuum.stepped_bar import SlottedBar, SteppedBar, shoulder_kt
from linkfinger.fea.stress import max_von_mises
from linkfinger.pipeline import cache
from linkfinger.pipeline.continuum import plane
from linkfinger.pipeline.continuum.gate_models import gate_models
from linkfinger.pipeline.finger.load_case import DEPTH_SAMPLES
from linkfinger.pipeline.finger.sections import LUG_ROOT, corner_stations

STEP_RATIO_CAP = 6.0
ROUND_OFF = 1e-9  # of the part's stress scale: a station that carries less takes no factor


@dataclass(frozen=True)
class CornerKt:
    name: str
    kind: str
    part: str
    member: str  # the frame member whose station takes the factor
    position: float  # mm from the member's start
    fillet_radius: float
    peak_MPa: float | None  # lug roots: the plane model's peak, scaled to the real thickness
    station_MPa: float | None  # the frame's von Mises at the station (lug roots)
    kt: float | None  # the factor the gate applies there (None: a sharp corner, no Kt)
    step: tuple | None = None  # thickness steps: (kind, wide, narrow mm)
    note: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


def bar(kind: str, wide: float, narrow: float, r: float):
    if kind == FORK_SLOT_BOTTOM:  # the cheeks are the narrow side, the slot between them
        cap = min(wide, STEP_RATIO_CAP * narrow + (wide - narrow))
        return SlottedBar(cap, cap - narrow, r)
    return SteppedBar(min(wide, STEP_RATIO_CAP * narrow), narrow, r)


@lru_cache(maxsize=32)
def step_kt(kind: str, wide: float, narrow: float, r: float) -> float:
    """Kt in tension of a thickness step ``wide`` -> ``narrow`` (mm) with fillets of radius r > 0."""
    return shoulder_kt(bar(kind, wide, narrow, r), "tension").kt


def _station_von_mises(model, frame_result, member: str, position: float) -> float:
    name, x = model.element_at(member, position)
    station = next(st for st in model.element_stations[name] if abs(st.x - x) < 1e-6)
    f = frame_result.member_forces(name, [x])
    return max_von_mises(station.section, f.N[0], f.V[0], f.M[0], DEPTH_SAMPLES).value


def _local_thickness(design, corner) -> float:
    """The real thickness at a lug-root corner: the lug's, or the bone's there if thinner (a tongue)."""
    tongue = [s for s in corner_stations(design) if s.part == corner.part and s.kind == TONGUE_SHOULDER]
    reach = max((v[0] for v in corner.geometry.corners), default=0.0) + corner.geometry.fillet_radius
    bone = design.parts.tongue_width if tongue and reach < tongue[0].position else design.parts.width
    return min(corner.geometry.thickness, bone)


# on disk: the report's worker lists these factors beside its mesh studies, after the main process
# computed them for the gate (~2.6 s, mostly the three plane models and the frame at the pose)
@cache.persistent("corner-kts", maxsize=8)
def corner_kts(config, pose: tuple[float, float]) -> tuple[CornerKt, ...]:
    """Every corner station's factor at ``pose`` (lug roots: measured there; steps: geometric)."""
    design = config.design
    models = gate_models(config, pose)
    pose_result, frame_result = models["frame"]
    out = []
    for corner in corner_stations(design):
        r = corner.geometry.fillet_radius
        peak = vm = kt = step = None
        note = ""
        if corner.kind == LUG_ROOT:
            geometry, _, result = models["parts"][corner.part]
            lug = next((c for c in geometry.corners if c.member == corner.member), None)
            if lug is None:  # the lug leaves the bone with no inside corner (wider than the boss)
                out.append(CornerKt(corner.name, corner.kind, corner.part, corner.member, corner.position, r,
                                    None, None, 1.0, None, "no re-entrant corner"))
                continue
            peak = plane.corner_peak(result, lug).value * geometry.thickness / _local_thickness(design, corner)
            vm = _station_von_mises(pose_result.model, frame_result, corner.member, corner.position)
            scale = max(1e-300, max(m.max_von_mises for m in pose_result.members))
            if r > 0:
                if vm > ROUND_OFF * scale:
                    kt = max(1.0, peak / vm)
                else:
                    kt, note = 1.0, "the lug carries no stress at this pose"
        else:
            step = corner.step
            if r > 0:
                kt = step_kt(*step, r)
        if r <= 0:
            note = "sharp corner (parts.corner_fillet_radius = 0): the stress there is singular, no Kt exists"
        out.append(CornerKt(corner.name, corner.kind, corner.part, corner.member, corner.position, r, peak, vm,
                            kt, step, note))
    return tuple(out)


def corner_factors(corners) -> dict:
    """{(member, position): factor} for the sweep, the largest where stations coincide (sharp corners
    have none: the gate refuses them)."""
    out = {}
    for c in corners:
        if c.kt is not None:
            key = (c.member, c.position)
            out[key] = max(out.get(key, 1.0), c.kt)
    return out


def merged_corners(first, second) -> tuple[CornerKt, ...]:
    """Station by station, the corner measured with the larger factor (the same corners in the same order)."""
    return tuple(b if (a.kt is not None and b.kt is not None and b.kt > a.kt) else a for a, b in zip(first, second))
