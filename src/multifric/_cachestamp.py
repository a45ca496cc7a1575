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

**One cache per version of the sources, shared by every copy of them**
(:func:`install_shared_cache`).  numba keeps its cache beside each source file
(``__pycache__``), so every clone, git worktree, virtual environment or
cluster node with its own checkout compiled the whole kernel again (tens of
seconds) although the code was the same.  multifric's compiled functions are
instead cached under ``<cache root>/numba/<numba version>-<digest>/``: the
cache root is the generated formulas' (``$MULTIFRIC_CACHE_DIR``, else
``$XDG_CACHE_HOME/multifric`` or ``~/.cache/multifric``) and the digest is the
SHA-256 of the sources of every module with cached compiled code
(:data:`CACHED_MODULES`), so a copy with the same sources loads what another
copy compiled, and any edit to one of them starts a new folder (the stale
cross-module case above cannot arise there).  numba still checks each file's
own content stamp and the CPU before loading.  ``NUMBA_CACHE_DIR``, when set,
wins (numba's own locator); so does an unwritable cache root (``__pycache__``,
with :func:`refresh`'s guard).  A folder unused for :data:`KEEP_DAYS` days is
removed (by age, not by count: another process may still be using an older
version's folder).
"""

from __future__ import annotations

import hashlib
import os

__all__ = ["refresh", "COMPILED_MODULES", "CACHED_MODULES", "install_shared_cache",
           "shared_cache_dir"]

#: Modules whose numba-cached functions call into each other (file stems in
#: the package directory).
COMPILED_MODULES = ("_kernel", "plugin", "fastsolve", "stiff", "_batch")

#: Every module with numba-cached functions (paths relative to the package
#: directory, without ``.py``): the shared cache's folder is keyed by their sources.
CACHED_MODULES = COMPILED_MODULES + ("integrator", "contact/closest")

#: Shared-cache folders (source versions) unused for this many days are removed.
KEEP_DAYS = 30

_PKG_DIR = os.path.dirname(os.path.abspath(__file__))

_STAMP = "multifric-numba-sources.sha256"


def _digest(pkg_dir: str, modules=COMPILED_MODULES) -> str:
    h = hashlib.sha256()
    for stem in modules:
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


# ---------------------------------------------------------------------------
# the shared, content-keyed cache

def _cache_root() -> str:
    base = os.environ.get("MULTIFRIC_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "multifric")
    return os.path.join(base, "numba")


def shared_cache_dir(pkg_dir: str | None = None) -> str:
    """The shared cache folder of this version of the sources (not created).

    ``<cache root>/numba/<numba version>-<first 16 hex digits of the digest of
    CACHED_MODULES>``.
    """
    import numba

    digest = _digest(pkg_dir or _PKG_DIR, CACHED_MODULES)
    return os.path.join(_cache_root(), f"{numba.__version__}-{digest[:16]}")


def _prune(root: str, current: str, keep_days: float = KEEP_DAYS) -> None:
    """Mark ``current`` as used now; remove version folders under root unused for
    ``keep_days`` days (each use of a folder touches it)."""
    import shutil
    import time

    try:
        os.utime(current)
        old = time.time() - keep_days * 86400.0
        for d in os.listdir(root):
            path = os.path.join(root, d)
            if path != current and os.path.isdir(path) and os.path.getmtime(path) < old:
                shutil.rmtree(path, ignore_errors=True)
    except OSError:
        pass


_INSTALLED: list = []


def install_shared_cache() -> str | None:
    """Cache multifric's compiled functions in :func:`shared_cache_dir`.

    Puts a cache locator first in numba's list, for functions defined in this
    package only (others keep numba's usual locators).  Must run before the
    first ``@njit(cache=True)`` of the package is decorated (``_kernel`` calls
    it on import).  Returns the folder, or None when numba's own locators stay
    in charge (``NUMBA_CACHE_DIR`` set, the folder not writable, or a numba
    without this extension point).
    """
    if _INSTALLED:
        return _INSTALLED[0]
    try:
        from numba.core import caching, config
        base = getattr(caching, "CacheImpl", None) or caching._CacheImpl   # 0.68: CacheImpl
        mixin, locator_base = caching._SourceFileBackedLocatorMixin, caching._CacheLocator
        base._locator_classes.insert
    except (ImportError, AttributeError):
        return None
    if config.CACHE_DIR:
        return None
    folder = shared_cache_dir()
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError:
        return None

    class SharedCacheLocator(mixin, locator_base):
        """numba cache locator: multifric's functions in the shared folder."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            rel = os.path.relpath(os.path.dirname(os.path.abspath(py_file)), _PKG_DIR)
            self._cache_path = os.path.normpath(os.path.join(folder, rel))

        def get_cache_path(self):
            return self._cache_path

        @classmethod
        def from_function(cls, py_func, py_file):
            path = os.path.abspath(py_file)
            if os.path.commonpath([path, _PKG_DIR]) != _PKG_DIR:
                return None                   # not multifric's: numba's usual locators
            return super().from_function(py_func, py_file)   # None if not writable

    SharedCacheLocator.__qualname__ = "multifric._cachestamp.SharedCacheLocator"
    base._locator_classes.insert(0, SharedCacheLocator)
    _prune(os.path.dirname(folder), folder)
    _INSTALLED.append(folder)
    return folder
