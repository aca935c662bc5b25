"""What to change when a design fails or is marginal: the sensitivity of the FoS to every parameter
a designer may change, and the smallest single change that passes, checked by re-running the gate.

``fast`` is the gate cut down for the search (the 2D Kt held, the governing cases at their critical
poses, no print readiness), ``parameters`` which parameters and their valid ranges, ``search`` the
sensitivities, the per-parameter search and the verification (:func:`advise`).
"""

from linkfinger.pipeline.advice.search import advise

__all__ = ["advise"]
