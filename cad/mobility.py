"""Chebychev-Grübler-Kutzbach mobility of a planar mechanism (eq. 1 of the paper).

F = 3 (n - j - 1) + sum(f_i), with n links counting the frame, j joints and f_i the freedom of
joint i. A joint that connects k links counts as k - 1 joints (the usual rule for multiple joints),
which the paper's count of "twelve joints" for Figure 5(a) does not do.
"""

from __future__ import annotations

from dataclasses import dataclass

from linkfinger.cad.params import ParameterError

JOINT_FREEDOM = {"revolute": 1, "prismatic": 1}


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str
    links: tuple[str, ...]


@dataclass(frozen=True)
class Mechanism:
    name: str
    links: tuple[str, ...]
    joints: tuple[Joint, ...]

    def mobility(self) -> dict:
        known = set(self.links)
        simple_joints = 0
        freedom = 0
        for joint in self.joints:
            if joint.kind not in JOINT_FREEDOM:
                raise ParameterError(
                    f"joint {joint.name}.kind", joint.kind, f"must be one of {sorted(JOINT_FREEDOM)}"
                )
            missing = [link for link in joint.links if link not in known]
            if missing or len(joint.links) < 2:
                raise ParameterError(
                    f"joint {joint.name}.links", list(joint.links), "must name >= 2 declared links"
                )
            count = len(joint.links) - 1
            simple_joints += count
            freedom += count * JOINT_FREEDOM[joint.kind]
        n = len(self.links)
        dof = 3 * (n - simple_joints - 1) + freedom
        return {"mechanism": self.name, "n": n, "j": simple_joints, "sum_f": freedom, "F": dof}


def simplified_finger() -> Mechanism:
    """Figure 5(b): the bones only (proximal as frame), revolute PIP and DIP."""
    return Mechanism(
        "simplified structure (Figure 5b)",
        ("proximal", "intermediate", "distal"),
        (
            Joint("B (PIP)", "revolute", ("proximal", "intermediate")),
            Joint("H (DIP)", "revolute", ("intermediate", "distal")),
        ),
    )


def full_finger() -> Mechanism:
    """Figure 5(a): bones plus the four length-varying links, each a two-part prismatic dyad."""
    links = ["proximal", "intermediate", "distal"]
    joints = [
        Joint("B (PIP)", "revolute", ("proximal", "intermediate")),
        Joint("H (DIP)", "revolute", ("intermediate", "distal")),
    ]
    ends = {
        "CD": ("proximal", "intermediate"),
        "EF": ("proximal", "intermediate"),
        "DG": ("intermediate", "distal"),
        "FI": ("intermediate", "distal"),
    }
    attachments: dict[str, list[str]] = {}
    for name, (body_a, body_b) in ends.items():
        part_a, part_b = f"{name}:1", f"{name}:2"
        links += [part_a, part_b]
        joints.append(Joint(f"{name} slide", "prismatic", (part_a, part_b)))
        attachments.setdefault((name[0], body_a), []).append(part_a)
        attachments.setdefault((name[1], body_b), []).append(part_b)
    for (point, body), parts in attachments.items():
        joints.append(Joint(point, "revolute", (body, *parts)))
    return Mechanism("full structure (Figure 5a)", tuple(links), tuple(joints))
