"""Python function calls made while numba compiles one multifric command (issue 13).

Run with an empty cache, e.g.:
    NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/numba_python_calls.py run sphere

Prints cProfile's total call count for the command and the seconds spent in llvmlite's
FFI (LLVM).  The call count is nearly deterministic (to ~0.1 %), unlike CPU time on a
shared machine, so it compares two versions of the compiled code's size for numba's
Python side (typing and lowering); the README's subroutine experiment was measured so.
"""
import contextlib
import cProfile
import io
import pstats
import sys

from multifric.cli import main

if __name__ == "__main__":
    pr = cProfile.Profile()
    with contextlib.redirect_stdout(io.StringIO()):
        pr.enable()
        try:
            main(sys.argv[1:] or ["run", "sphere"])
        except SystemExit:
            pass
        pr.disable()
    st = pstats.Stats(pr)
    ffi = sum(v[2] for k, v in st.stats.items() if k[0].endswith("ffi.py") and k[2] == "__call__")
    print(f"calls {st.total_calls / 1e6:.2f} million, LLVM (ffi) {ffi:.2f} s, "
          f"profiled total {st.total_tt:.1f} s")
