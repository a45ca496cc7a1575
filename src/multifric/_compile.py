"""Noticing numba compiling multifric's kernel (a cold cache): say so once, time it.

numba fires a ``numba:compile`` event only when a function is really
compiled, not when its machine code is loaded from the on-disk cache
(``__pycache__``).  :data:`WATCH` listens to those events: on the first
compile of a multifric function in the process it prints one line on stderr
saying that the kernel is being compiled and roughly how long that takes, and
it adds up the wall time of every compile of a multifric function (outermost
only: nested compiles are inside it), so :func:`multifric.simulate` can report
a run's one-time compile time apart from its cost (``Result.compiled_s``).
"""

from __future__ import annotations

import sys
import time

from numba.core import event as _ev

__all__ = ["WATCH", "CompileWatch", "COMPILE_ESTIMATE"]

#: Rough just-in-time compile time on a 2-core machine (fresh clones with
#: ``MULTIFRIC_AOT=0``, ``benchmarks/compile_time.py --also-jit``, README's Performance
#: section, fifth pass: ``run sphere`` ~28 s, ``reproduce`` ~42 s in all): the explicit
#: solver path, and the extra for the stiff (Radau5c) path.  Printed only when the
#: ahead-of-time kernel (multifric._aot) is not in use.
COMPILE_ESTIMATE = "about 15-30 s for the explicit solvers, about 10-15 s more for the stiff one"


def _is_ours(event) -> bool:
    disp = (event.data or {}).get("dispatcher")
    mod = getattr(getattr(disp, "py_func", None), "__module__", "") or ""
    return mod == "multifric" or mod.startswith("multifric.")


class CompileWatch(_ev.Listener):
    """Listener of numba's ``numba:compile`` events.

    Attributes
    ----------
    total_s : float
        Wall time, s, spent compiling multifric functions in this process.
    announced : bool
        Whether the one-line notice has been printed.
    """

    def __init__(self, stream=None):
        self.total_s = 0.0
        self.count = 0
        self.announced = False
        self.stream = stream
        self._depth = 0
        self._t0 = 0.0

    def on_start(self, event):
        if self._depth == 0:
            if not _is_ours(event):
                return
            self._t0 = time.perf_counter()
            if not self.announced:
                self.announced = True
                from ._cachestamp import _INSTALLED
                where = f" in {_INSTALLED[0]}" if _INSTALLED else ""
                # also printed when a warm cache lacks only one solver's code (a first
                # --method LSODAc, a first Coulomb reference): then it takes seconds
                from . import _aot
                aot, why = _aot._load()
                if aot is not None:     # a function outside _aot.ENTRIES, or a fallback
                    msg = ("compiling a part of the numba kernel that the ahead-of-time one "
                           f"does not hold (code not in the cache yet; cached{where} for "
                           "later runs)")
                else:
                    msg = (f"compiling the numba kernel (code not in the cache yet; with an "
                           f"empty cache {COMPILE_ESTIMATE}; cached{where} for later runs; "
                           f"the ahead-of-time kernel is {why.split(':')[0]})")
                print("multifric: " + msg, file=self.stream or sys.stderr, flush=True)
        self._depth += 1

    def on_end(self, event):
        if self._depth == 0:
            return
        self._depth -= 1
        if self._depth == 0:
            self.total_s += time.perf_counter() - self._t0
            self.count += 1

    def elapsed(self) -> float:
        """Compile time so far, s (including a compile in progress)."""
        extra = time.perf_counter() - self._t0 if self._depth else 0.0
        return self.total_s + extra


WATCH = CompileWatch()
_ev.register("numba:compile", WATCH)
