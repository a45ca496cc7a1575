"""First-run compile time on a fresh clone (issue 13): ``multifric run sphere`` and
``multifric reproduce`` with empty caches, CPU and wall seconds, for one or more commits
run back to back (same load).

Run:  python benchmarks/compile_time.py [--repeat N] [COMMIT ...]      (default: HEAD)
      e.g.  python benchmarks/compile_time.py --repeat 3 dc8b63c HEAD

Each commit is cloned (``git clone`` of this repository) into a temporary directory, and
each command runs in a fresh process with ``PYTHONPATH`` at the clone's ``src``, an empty
``NUMBA_CACHE_DIR`` (numba's on-disk cache) and an empty ``MULTIFRIC_CACHE_DIR`` (the
generated body/law formulas, ``multifric.plugin``): a user's first run after cloning.
The time is the whole command (imports, compile, the run itself); the runs take ~0.2 s
(``run sphere``) and ~4-5 s (``reproduce``) with a warm cache, so the rest is compiling.
CPU time (user + system of the child) is the more robust figure on a shared machine, but
other processes on the same cores still move it by +-20-30 %: with ``--repeat N`` the
commits are run in turn N times (interleaved, so each sees the same load drift) and the
medians are printed after the single runs.  The load average is printed beside each run.
Slow: ~1-2 min per commit and repeat on a 2-core machine.
"""

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
COMMANDS = (["run", "sphere"], ["reproduce"])


def _child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def first_run(src: Path, argv, tmp: Path):
    """(wall s, CPU s, return code) of ``multifric argv`` from ``src`` with empty caches."""
    cache = Path(tempfile.mkdtemp(dir=tmp))
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(cache / "numba"),
               MULTIFRIC_CACHE_DIR=str(cache / "multifric"))
    code = ("import sys, multifric\n"
            f"assert multifric.__file__.startswith({str(src)!r}), multifric.__file__\n"
            "from multifric.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    c0, t0 = _child_cpu(), time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code, *argv], env=env, cwd=tmp,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall, cpu = time.perf_counter() - t0, _child_cpu() - c0
    if p.returncode:
        print(p.stderr[-2000:], file=sys.stderr)
    return wall, cpu, p.returncode


def main(commits, repeat=1):
    tmp = Path(tempfile.mkdtemp(prefix="mf-compile-"))
    clones = {}
    for commit in commits:
        clone = tmp / f"clone-{commit}"
        subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
        subprocess.run(["git", "-C", str(clone), "checkout", "-q", commit], check=True)
        rev = subprocess.run(["git", "-C", str(clone), "rev-parse", "--short", "HEAD"],
                             check=True, capture_output=True, text=True).stdout.strip()
        clones[commit] = (clone, rev)
    print("| commit | command | CPU s | wall s | load (1 min) |")
    print("|---|---|---:|---:|---:|")
    runs = {}
    for _ in range(repeat):
        for commit in commits:
            clone, rev = clones[commit]
            for argv in COMMANDS:
                wall, cpu, rc = first_run(clone / "src", argv, tmp)
                flag = "" if rc == 0 else f" (exit {rc})"
                runs.setdefault((rev, " ".join(argv)), []).append((cpu, wall))
                print(f"| {rev} | `multifric {' '.join(argv)}`{flag} | {cpu:.1f} | {wall:.1f} | "
                      f"{os.getloadavg()[0]:.1f} |", flush=True)
    if repeat > 1:
        print(f"\nMedians of {repeat} interleaved runs:\n")
        print("| commit | command | CPU s | wall s |")
        print("|---|---|---:|---:|")
        for (rev, cmd), v in runs.items():
            print(f"| {rev} | `multifric {cmd}` | {statistics.median(c for c, _ in v):.1f} | "
                  f"{statistics.median(w for _, w in v):.1f} |")


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser(description="first-run compile time of commits, each on a "
                                 "fresh clone with an empty numba cache")
    ap.add_argument("--repeat", type=int, default=1, metavar="N",
                    help="run the commits in turn N times and report medians")
    ap.add_argument("commits", nargs="*", default=["HEAD"])
    a = ap.parse_args()
    if a.repeat < 1:
        ap.error(f"--repeat={a.repeat}: must be >= 1")
    main(a.commits, a.repeat)
