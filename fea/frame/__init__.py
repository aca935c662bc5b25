"""The frame-solve core: P poses of one 2D frame topology in one pass (a single solve is P = 1).

``fea.solve`` and ``fea.batch.solve_batch`` are thin wrappers around :func:`core.solve_poses`.
Modules: ``members`` (elements in deformation form), ``chains`` (exact condensation of beam
chains), ``mechanism`` (kinematic mechanism test), ``linalg`` (numbering, assembly, preconditioned
iteration on the element equations), ``core`` (the steps in order).
"""
