"""What one line of scalar code costs numba to compile (issue 13's compile-time floor).

Run:  python benchmarks/numba_op_cost.py

Compiles generated functions of N lines each (after one warm-up compile, which pays
numba's one-time initialisation) and prints the CPU milliseconds per line, for lines
of three kinds: ``s = s * x + y * k`` (three float operations), ``s += a[k % 5]`` (one
1-D load and an add) and ``s += A[k % 3, k % 2]`` (a 2-D load and an add).  The cost is
numba's typing and lowering in Python plus LLVM, per statement, roughly linear in N:
together with the number of IR statements numba types for a run (the typed-statement
count of ``python benchmarks/compile_profile.py --statements run sphere``) it bounds
how far the first-run compile time can fall without compiling ahead of time.
"""

import math
import time

import numpy as np
from numba import njit

KINDS = {
    "3 float ops": "    s = s * x + y * {k}.0",
    "1-D load + add": "    s += a[{m5}]",
    "2-D load + add": "    s += A[{m3}, {m2}]",
}


def _make(line, n):
    body = [line.format(k=k, m5=k % 5, m3=k % 3, m2=k % 2) for k in range(n)]
    src = "def f(A, a, x, y):\n    s = 0.0\n" + "\n".join(body) + "\n    return s\n"
    ns = {"math": math}
    exec(src, ns)
    return ns["f"]


def main():
    args = (np.zeros((3, 3)), np.zeros(5), 1.0, 2.0)
    njit(_make(KINDS["3 float ops"], 5))(*args)           # numba's one-time set-up
    print("| line | N = 100 | N = 200 | N = 400 |")
    print("|---|---:|---:|---:|")
    for name, line in KINDS.items():
        cells = []
        for n in (100, 200, 400):
            f = _make(line, n)
            t0 = time.process_time()
            njit(f)(*args)
            cells.append(f"{(time.process_time() - t0) * 1e3 / n:.2f} ms")
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
