"""Built walking references kept on disk, so that each is built once per machine, not per node.

A walking reference takes seconds to build (:class:`~brhl_ros.sim.walking_reference.
WalkingReference`), and a walking run builds the same one in three nodes and again in its
report. Once built it is read only, so it is kept as a pickle under :func:`cache_dir`, named by
the SHA-256 of everything it is made from:

- the rig's URDF (its bytes), geometry, the cadence, the start phase and the design
  (``repr`` of the frozen dataclasses, floats to the last bit), the subject's gait table (its
  bytes) if the design names one;
- the code that builds it: the bytes of every module of ``brhl_ros/sim`` and ``brhl_ros/models``
  and the shipped tables, with the versions of Python, numpy and PyBullet.

Any change to one of them is another name, so a stale reference is never read. A file that
cannot be read or unpickled is rebuilt and written again; one that cannot be written is only
not kept (a read-only home, a full disk): the cache saves time and never fails a run. Files are
written to a temporary name and renamed, so a reader never sees half a file, and nodes building
the same reference at once each write a whole one.

Where: ``$BRHL_CACHE_DIR``, else ``$XDG_CACHE_HOME/brhl_ros``, else ``~/.cache/brhl_ros``
(``walking_reference/`` in it). ``BRHL_CACHE_DIR=`` (empty) turns it off.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import platform
import tempfile
from pathlib import Path
from typing import Any, Iterable

#: The environment variable naming the cache directory (empty: no cache).
CACHE_DIR_ENV = "BRHL_CACHE_DIR"

_CODE: str | None = None


def cache_dir() -> Path | None:
    """Return the directory references are kept in, or None when the cache is off."""
    given = os.environ.get(CACHE_DIR_ENV)
    if given is not None:
        return Path(given) / "walking_reference" if given else None
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "brhl_ros" / "walking_reference"


def code_fingerprint() -> str:
    """Return the SHA-256 of the code and tables a reference is built by (once per process)."""
    global _CODE
    if _CODE is None:
        import numpy
        import pybullet

        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256()
        for part in (platform.python_version(), numpy.__version__,
                     str(getattr(pybullet, "getAPIVersion", lambda: "")())):
            h.update(part.encode())
        files = sorted([*(root / "sim").glob("*.py"), *(root / "models").glob("*.py"),
                        *(root / "data").glob("*.csv"), root / "tables.py", root / "units.py"])
        for f in files:
            h.update(f.name.encode())
            h.update(f.read_bytes())
        _CODE = h.hexdigest()
    return _CODE


def reference_key(parts: Iterable[Any], files: Iterable[Path]) -> str:
    """Return the name of a reference made from ``parts`` (their ``repr``) and ``files``' bytes."""
    h = hashlib.sha256(code_fingerprint().encode())
    for part in parts:
        h.update(repr(part).encode())
    for f in files:
        h.update(Path(f).read_bytes())
    return h.hexdigest()


def load(key: str) -> Any | None:
    """Return the reference kept under ``key``, or None (none kept, or not readable)."""
    directory = cache_dir()
    if directory is None:
        return None
    try:
        with open(directory / f"{key}.pkl", "rb") as f:
            return pickle.load(f)
    except Exception:  # absent, truncated or from another layout: built again
        return None


def store(key: str, reference: Any) -> None:
    """Keep ``reference`` under ``key`` (written whole, renamed into place; failures ignored)."""
    directory = cache_dir()
    if directory is None:
        return
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{key}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump(reference, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, directory / f"{key}.pkl")
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        return
