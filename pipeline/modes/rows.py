"""One failure mode at one place: what it is, where (in a designer's words), at which pose, its FoS."""

from __future__ import annotations

import math
from dataclasses import dataclass

LOAD_CASE = "pinch"  # the paper's case: the tip force at K (the only load case so far)

_ARMS = {"AC": "string-anchor lug at C", "BD": "string-anchor lug at D", "HG": "string-anchor lug at G",
         "AE": "rubber-loop post at E", "BF": "rubber-loop post at F", "HI": "rubber-loop post at I"}
_BONES = {"AB": "proximal bone A-B", "BH": "intermediate bone B-H", "HJ": "distal bone H-J",
          "JK": "fingertip pad J-K"}
_JOINTS = {"A": "MCP pin A", "B": "PIP pin B", "H": "DIP pin H"}
_STRINGS = {"CD": "proximal flexor string C-D", "DG": "distal flexor string D-G"}
_LOOPS = {"E": "rubber-loop hole at E", "F": "rubber-loop hole at F", "I": "rubber-loop hole at I"}


def member_words(member: str, part: str) -> str:
    """'the string-anchor lug at C (proximal)' for the frame member 'AC' (or its element 'AC.5')."""
    base = member.split(".")[0]
    what = _ARMS.get(base) or _BONES.get(base) or base
    return f"the {what}" + ("" if base in _BONES else f" of the {part}")


def joint_words(point: str) -> str:
    return f"the {_JOINTS[point]}"


def string_words(name: str) -> str:
    return f"the {_STRINGS[name]}"


def hole_words(part: str, point: str, role: str) -> str:
    """'the PIP pin hole B of the intermediate (tongue)'."""
    if role == "loop":
        return f"the {_LOOPS[point]} of the {part}"
    return f"the {_JOINTS[point].replace('pin', 'pin hole')} of the {part}"


@dataclass(frozen=True)
class ModeRow:
    mode: str  # "member stress", "pin shear", ...
    location: str  # where, in a designer's words
    pose: dict  # {"CD", "DG", "pip_deg", "dip_deg"} where this mode is worst
    demand: float
    capacity: float
    unit: str  # of demand and capacity: "MPa" or "N"
    basis: str  # the formula or model, and its source
    load_case: str = LOAD_CASE

    @property
    def fos(self) -> float:
        if self.demand <= 0.0:
            return math.inf
        return self.capacity / self.demand

    def to_dict(self) -> dict:
        return {"mode": self.mode, "location": self.location, "pose": dict(self.pose), "demand": self.demand,
                "capacity": self.capacity, "unit": self.unit, "fos": self.fos, "basis": self.basis,
                "load_case": self.load_case}


def pose_of(sweep_pose) -> dict:
    return {"CD": sweep_pose.CD, "DG": sweep_pose.DG, "pip_deg": sweep_pose.pip_deg, "dip_deg": sweep_pose.dip_deg}


def most_critical_first(rows) -> list[ModeRow]:
    return sorted(rows, key=lambda r: (r.fos, r.mode, r.location))
