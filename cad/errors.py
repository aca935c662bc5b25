"""The two roots of every error cad raises on purpose, each with a one-line message.

``InputError``: a value given to cad is out of range, inconsistent or missing (a design parameter,
a mesh, a print setting, a cut outside the solid). ``AnalysisError``: the input was valid but a
step could not produce its result (an external slicer run failed). cad knows nothing of fea or of
the pipeline, so its roots are its own; the pipeline's command line catches them with the others
(``linkfinger.pipeline.errors``).
"""

from __future__ import annotations


class InputError(ValueError):
    """A value given to cad cannot be used."""


class InputTypeError(InputError, TypeError):
    """A value given to cad has the wrong type."""


class AnalysisError(RuntimeError):
    """Valid input, but a cad step could not produce its result."""
