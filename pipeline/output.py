"""Writing results without ever leaving a half-written file behind.

Every file is written to a temporary sibling and renamed over the target, so a reader (or a
crash) sees either the old file or the complete new one.
"""

from __future__ import annotations

import io
import math
import os
import tempfile
from pathlib import Path

from linkfinger.pipeline.errors import InputError


class OutputError(InputError):
    """An output location cannot be created or written (one-line message)."""


def prepare_directory(path: str | Path, what: str = "--out") -> Path:
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"{what} '{path}': exists and is not a directory") from None
    except OSError as exc:
        raise OutputError(f"{what} '{path}': cannot create directory ({exc.strerror})") from None
    if not path.is_dir():
        raise OutputError(f"{what} '{path}': exists and is not a directory")
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError(f"{what} '{path}': directory is not writable")
    return path


def write_atomic(path: str | Path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same directory and an atomic rename."""
    path = Path(path)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    prepare_directory(path.parent, what="output directory")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(f"output '{path}': cannot write ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise OutputError(f"output '{path}': cannot write ({exc.strerror})") from None
    return path


def figure_png(figure, dpi: int = 120) -> bytes:
    """A matplotlib figure as PNG bytes, with metadata stripped so equal figures give equal bytes."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi, metadata={"Software": None})
    return buffer.getvalue()


def json_safe(value):
    """``value`` with numpy arrays/scalars as lists/numbers and non-finite floats as None (JSON has no inf)."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "tolist"):
        return json_safe(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "to_dict"):
        return json_safe(value.to_dict())
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
