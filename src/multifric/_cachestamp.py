"""Keep numba's on-disk cache of the compiled kernel consistent across edits.

numba's cache (``__pycache__/*.nbi``, ``*.nbc``) checks only the source file
of the function it caches.  The compiled loops in ``fastsolve.py``,
``stiff.py`` and ``_batch.py`` inline the kernel of ``_kernel.py`` (and
``plugin.py``'s call hook), so after an edit to ``_kernel.py`` alone -- an
upgrade, a merge, a local change -- their cached machine code would still run
the old kernel.  :func:`refresh` hashes the sources of every module whose
compiled code depends on another one's and, when the hash differs from the one
stamped beside the cache, removes those modules' cache files, so numba
recompiles them once (the usual first-run notice, ``multifric._compile``).

Nothing here is needed for correctness on a fresh clone (an empty cache); it
costs one hash of ~200 kB of source per process.
"""

from __future__ import annotations

import hashlib
import os

__all__ = ["refresh", "COMPILED_MODULES"]

#: Modules whose numba-cached functions call into each other (file stems in
#: the package directory).
COMPILED_MODULES = ("_kernel", "plugin", "fastsolve", "stiff", "_batch")

_STAMP = "multifric-numba-sources.sha256"


def _digest(pkg_dir: str) -> str:
    h = hashlib.sha256()
    for stem in COMPILED_MODULES:
        path = os.path.join(pkg_dir, stem + ".py")
        try:
            with open(path, "rb") as f:
                h.update(stem.encode() + b"\0" + f.read())
        except OSError:
            h.update(stem.encode() + b"\0missing")
    return h.hexdigest()


def refresh(pkg_dir: str | None = None) -> bool:
    """Drop stale cache files of the compiled modules; True if any were dropped.

    Parameters
    ----------
    pkg_dir : str, optional
        The package directory (default: this module's).  Its ``__pycache__``
        holds numba's cache and the stamp.
    """
    pkg_dir = pkg_dir or os.path.dirname(os.path.abspath(__file__))
    cache = os.path.join(pkg_dir, "__pycache__")
    stamp = os.path.join(cache, _STAMP)
    digest = _digest(pkg_dir)
    try:
        with open(stamp) as f:
            if f.read().strip() == digest:
                return False
    except OSError:
        pass
    dropped = False
    try:
        for name in os.listdir(cache):
            if name.endswith((".nbi", ".nbc")) and name.split(".", 1)[0] in COMPILED_MODULES:
                try:
                    os.remove(os.path.join(cache, name))
                    dropped = True
                except OSError:
                    pass
    except OSError:
        pass                       # no cache directory yet: nothing stale
    try:
        os.makedirs(cache, exist_ok=True)
        tmp = stamp + f".{os.getpid()}.tmp"
        with open(tmp, "w") as f:
            f.write(digest + "\n")
        os.replace(tmp, stamp)
    except OSError:
        pass                       # read-only install: numba caches elsewhere, or not at all
    return dropped
