"""The whole command as the user sees it: ``multifric run sphere`` as a process
against ``python -c "import numpy, scipy.integrate, numba"`` (medians, same run).

Run:  python benchmarks/startup.py [repeats]

Both are started ``repeats`` times, interleaved, after one untimed start of
each (which pays any numba compilation and warms the file cache); the ratio of
the medians is printed (issue 13's target: <= 1.3).
"""

import shutil
import statistics
import subprocess
import sys
import time


def _time(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(repeats=7):
    exe = shutil.which("multifric")
    run = [exe, "run", "sphere"] if exe else [sys.executable, "-m", "multifric.cli", "run", "sphere"]
    base = [sys.executable, "-c", "import numpy, scipy.integrate, numba"]
    _time(run)
    _time(base)
    tr, tb = [], []
    for _ in range(repeats):
        tr.append(_time(run))
        tb.append(_time(base))
    mr, mb = statistics.median(tr), statistics.median(tb)
    print(f"| command | wall (median of {repeats}) |")
    print("|---|---:|")
    print(f"| `{' '.join(['multifric'] + run[-2:])}` | {mr:.2f} s |")
    print(f"| `python -c \"import numpy, scipy.integrate, numba\"` | {mb:.2f} s |")
    print(f"| ratio | {mr / mb:.2f} |")
    return mr / mb


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
