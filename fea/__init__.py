"""General 2D frame FEA (knows nothing about fingers): build a :class:`Frame`, call ``solve``."""

from linkfinger.fea.errors import EquilibriumError, FrameError, FrameInputError, MechanismError, StringIterationError
from linkfinger.fea.frame_toml import FrameDefinition, load_frame, loads_frame, result_to_dict
from linkfinger.fea.model import CompiledFrame, Frame, Member, MemberLoad, NodalLoad, Node
from linkfinger.fea.results import (
                        Conditioning,
                        Displacement,
                        EndForces,
                        Equilibrium,
                        FrameResult,
                        MemberForces,
                        Reaction,
)
from linkfinger.fea.solver import solve

__all__ = [
    "CompiledFrame", "Conditioning", "Displacement", "EndForces", "Equilibrium", "EquilibriumError",
    "Frame", "FrameDefinition", "FrameError", "FrameInputError", "FrameResult", "MechanismError",
    "Member", "MemberForces", "MemberLoad", "NodalLoad", "Node", "Reaction", "StringIterationError",
    "load_frame", "loads_frame", "result_to_dict", "solve",
]
