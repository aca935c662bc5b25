"""Continuum solutions, cached on disk (``pipeline.cache``) by geometry and load pattern.

The plane and solid models are linear elastic under tractions and homogeneous supports: the
solution for loads s L on a material of modulus E is s E0 / E times the one for loads L at E0,
with the same stresses divided by nothing (stress scales with s only). So a model is solved, and
stored, once per (design, part, mesh settings, Poisson's ratio, load pattern L / s) at E0 and
unit scale; a design that differs only by the size of its loads (every part load times one factor)
or by the material's modulus reads the stored solution and scales it, with no new mesh or solve.
A load whose pattern changes (a different ratio of string tension to tip load, another pose) is
another entry. The key is the complete repr of the frozen inputs, so every parameter that shapes a
part is in it.
"""

from __future__ import annotations

import dataclasses

from skfem import MeshTet, MeshTri

from linkfinger.fea.continuum import IsotropicMaterial
from linkfinger.fea.continuum.base import p2_basis
from linkfinger.pipeline import cache
from linkfinger.pipeline.continuum.loads import PartLoads, PointLoad

E_UNIT = 1000.0  # MPa: the modulus the stored solutions are computed at
# The unit load pattern is rounded (it is both the key and what is solved) to DIGITS significant
# digits and to DECIMALS places: the frame's round-off (moments of 1e-16 N mm at a pin) differs from
# one load level to the next and would otherwise make every pattern new. Below 1e-10 of the
# reference force is far under the models' own ROUND_OFF filter.
DIGITS = 9
DECIMALS = 10


def _round(value: float) -> float:
    return float(f"{round(value, DECIMALS):.{DIGITS}g}") + 0.0  # + 0.0: no negative zero in the key


def unit_loads(loads: PartLoads) -> tuple[PartLoads, float]:
    """(loads / s, s) with s the loads' reference force (N); s = 1 when there is no load to scale by."""
    scale = loads.reference_force
    if not scale > 0.0:
        return loads, 1.0
    unit = tuple(PointLoad(p.name, p.point, (_round(p.force[0] / scale), _round(p.force[1] / scale)),
                           _round(p.moment / scale)) for p in loads.loads)
    reference = None if loads.reference is None else _round(loads.reference / scale)
    return PartLoads(loads.part, unit, reference), scale


def _pack(result) -> dict:
    extra = {f.name: getattr(result, f.name) for f in dataclasses.fields(result)
             if f.name not in ("basis", "material", "u", "reactions", "solver_info")}
    return {"class": type(result), "p": result.mesh.p, "t": result.mesh.t, "u": result.u,
            "reactions": result.reactions, "solver_info": result.solver_info, "extra": extra}


def _unpack(stored: dict, material: IsotropicMaterial):
    mesh = (MeshTri if stored["p"].shape[0] == 2 else MeshTet)(stored["p"], stored["t"])
    return stored["class"](basis=p2_basis(mesh), material=material, u=stored["u"], reactions=stored["reactions"],
                           solver_info={**stored["solver_info"], "cache": "hit"}, **stored["extra"])


def _scaled(result, material: IsotropicMaterial, scale: float):
    factor = scale * E_UNIT / material.E
    reactions = {name: tuple(scale * r for r in values) for name, values in result.reactions.items()}
    return dataclasses.replace(result, material=material, u=result.u * factor, reactions=reactions)


def solution(kind: str, inputs: tuple, loads: PartLoads, material: IsotropicMaterial, solve):
    """``solve(unit_loads, unit_material)`` for the pattern of ``loads``, scaled to ``loads`` and
    ``material``; read from the disk cache when (kind, inputs, pattern, nu) was solved before.

    ``inputs``: frozen values (dataclasses, numbers, strings) that with the loads fix the model."""
    unit, scale = unit_loads(loads)
    unit_material = IsotropicMaterial(E_UNIT, material.nu)
    name = cache.key(kind, repr((inputs, unit, unit_material.nu)))
    stored = cache.load(kind, name)
    if stored is not None:
        try:
            result = _unpack(stored, unit_material)
        except Exception:  # an entry of another layout: solve again and replace it
            stored = None
    if stored is None:
        result = solve(unit, unit_material)
        cache.store(kind, name, _pack(result))
        result = dataclasses.replace(result, solver_info={**result.solver_info, "cache": "miss"})
    return _scaled(result, material, scale)

