"""The pipeline's two error roots, and every root the command line catches.

``InputError``: what the user gave cannot be used (a config file, a ``--set`` override, a command
line, an output path). ``AnalysisError``: the input is valid but an analysis step failed (the
finger cannot carry the load case at some pose, a section cannot be cut from the solids).

cad and fea know nothing of the pipeline or of each other, so each has its own two roots
(``linkfinger.cad.errors``, ``linkfinger.fea.errors``); ``BAD_INPUT`` and ``FAILED_ANALYSIS`` are the
three roots of each kind, which is all the command line needs to catch.
"""

from __future__ import annotations

from linkfinger.cad import errors as cad_errors
from linkfinger.fea import errors as fea_errors


class InputError(ValueError):
    """Something the user gave cannot be used (one-line message naming it)."""


class AnalysisError(RuntimeError):
    """Valid input, but an analysis step failed (one-line message saying where and why)."""


BAD_INPUT = (InputError, cad_errors.InputError, fea_errors.InputError)
FAILED_ANALYSIS = (AnalysisError, cad_errors.AnalysisError, fea_errors.AnalysisError)
