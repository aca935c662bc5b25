"""Linear static solve of one 2D frame: ``solve(frame, **options) -> FrameResult``.

The mathematics is :mod:`fea.frame` (one core for P poses of one topology; a single solve is
P = 1): chains of beams condensed exactly in flexibility form, the remaining element equations
iterated to convergence with their residual formed element by element, mechanisms found from the
kinematics, a tension-only active set and an equilibrium check.
"""

from __future__ import annotations

import numpy as np

from linkfinger.fea.frame.core import Options, check_options, solve_poses
from linkfinger.fea.model import Frame
from linkfinger.fea.results import Equilibrium, FrameResult


def solve(frame: Frame, *, condense_chains: bool = True, refinement_steps: int = 2,
          max_string_iterations: int | None = None, equilibrium_tol: float = 1e-9,
          estimate_condition: bool = True) -> FrameResult:
    """Linear static solution of ``frame``.

    condense_chains: replace every chain of beams (runs through nodes that carry nothing else: no
    support, load, release or third member) by one exact element; results at their interior nodes
    are recovered exactly.  With False every element stays in the solved system, which is then
    solved to the same accuracy by iteration (slower on fine meshes; a check of the condensation;
    measured exact up to 33,334 elements in one member, 10^5 DOF; at 10^5 elements in one member
    the iteration stalls and the equilibrium check refuses the result).  refinement_steps:
    iterative-refinement steps at least (more while they converge, then conjugate gradients if
    needed).  max_string_iterations: limit of the tension-only active-set
    loop (default 2 * strings + 10).  estimate_condition: report 1-norm condition numbers of the
    solved system.  Raises MechanismError for a structure that can move without straining any
    element, StringIterationError if the active set does not settle and EquilibriumError if
    reactions and loads differ by more than ``equilibrium_tol`` (relative).
    """
    options = Options(condense_chains, refinement_steps, max_string_iterations, equilibrium_tol, estimate_condition)
    check_options(refinement_steps, max_string_iterations, equilibrium_tol)     # before compiling
    cf = frame.compile()
    solution = solve_poses(cf, cf.xy[None], cf.nodal_force[None], options)
    sums = solution.equilibrium_sums[0]
    lb = cf.load_beam
    beam_loads = {int(i): (cf.load_at[lb == i], solution.load_local[0][lb == i]) for i in np.unique(lb)} if (
        lb.size) else {}
    return FrameResult(
        node_names=cf.node_names, displacement_array=solution.displacements[0], reaction_array=solution.reactions[0],
        supported=cf.fixed.any(axis=1), beam_names=cf.beam_names, beam_end_local=solution.beam_end_local[0],
        beam_length=solution.beam_length[0], beam_loads=beam_loads, axial_names=cf.axial_names,
        axial_kind=cf.axial_kind, axial_force=solution.axial_force[0], axial_elongation=solution.axial_elongation[0],
        axial_length=solution.axial_length[0], slack=solution.slack[0],
        equilibrium=Equilibrium(float(sums[0]), float(sums[1]), float(sums[2]),
                                float(solution.equilibrium_residual[0])),
        conditioning=solution.conditioning, iterations=int(solution.iterations[0]),
        inactive_rotations=solution.inactive_rotations, condensed_chains=solution.condensed_chains,
        reactivated_strings=[n for n, r in zip(cf.axial_names, solution.reactivated[0]) if r],
    )
