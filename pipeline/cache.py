"""A results cache on disk, in the user's cache directory, for the slow continuum solves.

An entry is keyed by a SHA-256 of everything its value depends on: the caller's inputs (given as
a JSON-able value or reprs of frozen dataclasses) and the code that computes it (a digest of every
source file of the installed linkfinger and the versions of the numerical libraries it calls).
A new linkfinger, a changed parameter or a new scikit-fem therefore misses, never reads a stale
entry.

Safe against two runs at once and against a killed run: an entry is written to a temporary file
in its own folder and renamed into place (``os.replace`` is atomic on one file system), so a
reader sees a whole entry or none; two runs that compute the same entry both write it, and the
second rename wins with an equal value. An entry that cannot be read (truncated by a full disk,
written by another Python) counts as a miss and is replaced. A cache that cannot be written (a
read-only home) is skipped: the cache only ever saves time.

At most MAX_BYTES are kept: the least recently used entries go first.

Where: ``$LINKFINGER_CACHE_DIR`` if set, else the platform's user cache folder
(``platformdirs.user_cache_dir("linkfinger")``: ``~/.cache/linkfinger`` on Linux).
``LINKFINGER_NO_CACHE=1`` (what ``--no-cache`` sets) bypasses it: nothing is read or written.
Environment variables, so that the report's worker process, which is spawned, sees them too.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
import time
from functools import lru_cache, wraps
from importlib import metadata
from pathlib import Path

DIR_ENV = "LINKFINGER_CACHE_DIR"
OFF_ENV = "LINKFINGER_NO_CACHE"
# the libraries whose numbers end up in a cached value
LIBRARIES = ("numpy", "scipy", "scikit-fem", "tetgen", "triangle", "manifold3d", "trimesh", "pypardiso", "pyamg")
STALE_TEMP_S = 3600.0  # a temporary file older than this was left by a killed run
# the default design's entries take ~20 MB; beyond this the least recently used are deleted
MAX_BYTES = 2_000_000_000


def enabled() -> bool:
    return os.environ.get(OFF_ENV, "") in ("", "0")


def directory() -> Path:
    configured = os.environ.get(DIR_ENV)
    if configured:
        return Path(configured)
    import platformdirs

    return Path(platformdirs.user_cache_dir("linkfinger", appauthor=False))


@lru_cache(maxsize=1)
def code_digest() -> str:
    """SHA-256 of the installed linkfinger's source files and of the numerical libraries' versions."""
    root = Path(__file__).resolve().parent.parent  # the folder holding cad/, fea/, pipeline/
    digest = hashlib.sha256()
    for package in ("cad", "fea", "pipeline"):
        for path in sorted((root / package).rglob("*.py")):
            digest.update(str(path.relative_to(root)).encode())
            digest.update(path.read_bytes())
    for library in LIBRARIES:
        try:
            version = metadata.version(library)
        except metadata.PackageNotFoundError:
            version = "-"
        digest.update(f"{library}={version}".encode())
    return digest.hexdigest()


def key(kind: str, inputs: str) -> str:
    """The entry's name: kind, code digest and ``inputs`` (a complete text of the inputs) hashed."""
    return hashlib.sha256(f"{kind}\0{code_digest()}\0{inputs}".encode()).hexdigest()


def _path(kind: str, name: str) -> Path:
    return directory() / kind / name[:2] / f"{name}.pickle"


def load(kind: str, name: str):
    """The stored value, or None (a miss: absent, unreadable, or the cache is off)."""
    if not enabled():
        return None
    path = _path(kind, name)
    try:
        with open(path, "rb") as handle:
            value = pickle.load(handle)
    except FileNotFoundError:
        return None
    except Exception:  # a damaged entry is a miss; the caller's store replaces it
        return None
    try:
        os.utime(path)  # recently used: kept the longest when the cache is pruned
    except OSError:
        pass
    return value


def store(kind: str, name: str, value) -> None:
    """Write ``value`` atomically (temporary file, then rename); any OS error skips the cache."""
    if not enabled():
        return
    path = _path(kind, name)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        _remove_stale_temporaries(path.parent)
        handle = tempfile.NamedTemporaryFile("wb", dir=path.parent, prefix=".tmp-", suffix=".pickle", delete=False)
        try:
            with handle:
                pickle.dump(value, handle, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(handle.name, path)
        except BaseException:
            Path(handle.name).unlink(missing_ok=True)
            raise
        prune()
    except OSError:
        return


def prune(limit: int = MAX_BYTES) -> None:
    """Delete the least recently used entries until the cache holds at most ``limit`` bytes (another
    run may delete the same entry: a vanished file is skipped)."""
    entries = []
    for path in directory().glob("*/*/*.pickle"):
        try:
            stat = path.stat()
        except OSError:
            continue
        entries.append((stat.st_mtime, stat.st_size, path))
    total = sum(size for _, size, _ in entries)
    for _, size, path in sorted(entries):
        if total <= limit:
            return
        path.unlink(missing_ok=True)
        total -= size


def _remove_stale_temporaries(folder: Path) -> None:
    now = time.time()
    for temp in folder.glob(".tmp-*"):
        try:
            if now - temp.stat().st_mtime > STALE_TEMP_S:
                temp.unlink()
        except OSError:
            pass


def cached(kind: str, inputs: str, compute):
    """``compute()``'s value, read from the cache when an entry for (kind, inputs, code) exists."""
    name = key(kind, inputs)
    value = load(kind, name)
    if value is None:
        value = compute()
        store(kind, name, value)
    return value


def persistent(kind: str, maxsize: int = 16):
    """Decorator: ``function(*args)`` memoised in this process and kept on disk under ``kind``, keyed
    by the repr of its (hashable, positional) arguments: for pure results that both of the report's
    processes need, or that a later run reuses."""
    def decorate(function):
        @lru_cache(maxsize=maxsize)
        @wraps(function)
        def memoised(*args):
            return cached(kind, repr(args), lambda: function(*args))
        return memoised
    return decorate
