"""The whole command as the user sees it: ``multifric run sphere`` as a process
against ``python -c "import numpy, scipy.integrate, numba"`` (medians, same run).

Run:  python benchmarks/startup.py [repeats]

Both are started ``repeats`` times, interleaved, after one untimed start of
each (which pays any numba compilation and warms the file cache); the ratio of
the medians is printed (issue 13's target: <= 1.3).  A third line shows
numba's own floor: the same imports plus the first call of one trivial cached
``@njit`` function (numba initialises its compiler target on the first call,
even when it only loads machine code from the cache).
"""

import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _time(cmd):
    """(wall s, CPU s) of one run of ``cmd``; CPU time is the robust one on a busy machine."""
    c0 = _cpu_children()
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0, _cpu_children() - c0


def main(repeats=7):
    exe = shutil.which("multifric")
    run = [exe, "run", "sphere"] if exe else [sys.executable, "-m", "multifric.cli", "run", "sphere"]
    base = [sys.executable, "-c", "import numpy, scipy.integrate, numba"]
    tmp = tempfile.mkdtemp()
    Path(tmp, "_mf_probe.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x + 1.0\n")
    floor = [sys.executable, "-c", f"import sys; sys.path.insert(0, {tmp!r}); "
             "import numpy, scipy.integrate, numba, _mf_probe; _mf_probe.f(1.0)"]
    _time(run)
    _time(base)
    _time(floor)
    tr, tb, tf = [], [], []
    for _ in range(repeats):
        tr.append(_time(run))
        tb.append(_time(base))
        tf.append(_time(floor))
    mr, mb = statistics.median(t[0] for t in tr), statistics.median(t[0] for t in tb)
    cr, cb = statistics.median(t[1] for t in tr), statistics.median(t[1] for t in tb)
    print(f"| command | wall (median of {repeats}) | CPU (median) |")
    print("|---|---:|---:|")
    print(f"| `{' '.join(['multifric'] + run[-2:])}` | {mr:.2f} s | {cr:.2f} s |")
    print(f"| `python -c \"import numpy, scipy.integrate, numba\"` | {mb:.2f} s | {cb:.2f} s |")
    mf_, cf = statistics.median(t[0] for t in tf), statistics.median(t[1] for t in tf)
    print(f"| the same + first call of one cached `@njit` function | {mf_:.2f} s | {cf:.2f} s |")
    print(f"| ratio run / imports | {mr / mb:.2f} | {cr / cb:.2f} |")
    print(f"| ratio run / imports + first jit call | {mr / mf_:.2f} | {cr / cf:.2f} |")
    return mr / mb


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
