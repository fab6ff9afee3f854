"""How every kernel of the compiled core is compiled, and where its machine code is cached.

Kernels are compiled by numba on first use and cached on disk, so that only the first call
after an installation (or after a change to the core) pays for compilation. The cache lives
in a folder named after a hash of the core's sources and numba's version: numba checks only
the time stamp of the file that defines a function, not of the kernels it calls from other
files, so a change anywhere in the core starts a fresh cache rather than reusing stale code.

Where: ``$CABLESAG_CACHE_DIR``, else ``$NUMBA_CACHE_DIR/cablesag``, else the user's cache
folder (``$XDG_CACHE_HOME`` or ``~/.cache``, ``%LOCALAPPDATA%`` on Windows) under
``cablesag/``. When that folder cannot be written, numba's own locations are used.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, TypeVar, cast

import numba
from numba.core import config as _numba_config

__all__ = ["cache_dir", "jit"]

F = TypeVar("F", bound=Callable[..., Any])

_HERE = Path(__file__).resolve().parent
_CONFIG: Any = _numba_config  # (numba's settings module: its attributes are made at import)


def _source_key() -> str:
    digest = hashlib.sha256(numba.__version__.encode())
    for path in sorted(_HERE.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _cache_root() -> Path:
    own = os.environ.get("CABLESAG_CACHE_DIR")
    if own:
        return Path(own)
    numba_dir = os.environ.get("NUMBA_CACHE_DIR")
    if numba_dir:
        return Path(numba_dir) / "cablesag"
    if sys.platform == "win32" and os.environ.get("LOCALAPPDATA"):
        return Path(os.environ["LOCALAPPDATA"]) / "cablesag"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "cablesag"


_CACHE_DIR = _cache_root() / f"numba-{_source_key()}"


def cache_dir() -> Path:
    """The folder where this version of the core keeps its compiled kernels."""
    return _CACHE_DIR


@contextlib.contextmanager
def _cache_location() -> Iterator[None]:
    """numba's cache folder set to ours while a kernel's cache is made, then restored (the
    folder is fixed when the cache is made: a user's own numba code keeps its settings)."""
    saved = _CONFIG.CACHE_DIR
    _CONFIG.CACHE_DIR = str(_CACHE_DIR)
    try:
        yield
    finally:
        _CONFIG.CACHE_DIR = saved


def jit(func: F | None = None, *, parallel: bool = False) -> Any:
    """Compile a kernel of the core: nopython, GIL released, numpy's float semantics (a
    division by zero gives inf or nan, never an exception), cached on disk.

    ``parallel=True`` for batch kernels whose ``numba.prange`` loops share the work between
    the cores.
    """

    def wrap(f: F) -> F:
        kernel = numba.njit(f, nogil=True, error_model="numpy", parallel=parallel, cache=False)
        enable = getattr(kernel, "enable_caching", None)
        if enable is not None:  # (None under NUMBA_DISABLE_JIT: plain Python, nothing to cache)
            with _cache_location():
                enable()
        return cast(F, kernel)

    return wrap if func is None else wrap(func)
