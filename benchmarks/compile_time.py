"""First-run compile time on a fresh clone (issue 13): ``multifric run sphere`` and
``multifric reproduce`` with empty caches, CPU and wall seconds, for one or more commits
run back to back (same load).

Run:  python benchmarks/compile_time.py [--repeat N] [--also-jit] [COMMIT ...]   (default: HEAD)
      e.g.  python benchmarks/compile_time.py --repeat 3 --also-jit dc8b63c HEAD

Since the ahead-of-time kernel (``multifric._aot``) a clone is first *built* as
``pip install`` builds it (``python -m multifric._aot``, timed and printed apart: it is
the install's cost, not the first run's); ``--also-jit`` runs such a commit a second time
with ``MULTIFRIC_AOT=0``, numba's just-in-time kernel, as before it.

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

``--second-clone``: the same commands in a *second* fresh clone of each commit, after a
first one ran them, with the caches of a user's machine: ``NUMBA_CACHE_DIR`` unset (numba
caches where the commit tells it to) and one ``MULTIFRIC_CACHE_DIR`` for both clones,
empty before the first.  Up to dc8b63c and beyond, numba cached beside the sources, so
the second clone compiled everything again; since the shared cache
(``multifric._cachestamp.install_shared_cache``, one folder per version of the sources)
it loads what the first clone compiled.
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


def first_run(src: Path, argv, tmp: Path, root: Path | None = None, aot: str = "1"):
    """(wall s, CPU s, return code) of ``multifric argv`` from ``src`` with empty caches,
    or (``root`` given) with ``MULTIFRIC_CACHE_DIR=root`` and ``NUMBA_CACHE_DIR`` unset.
    ``aot="0"``: with ``MULTIFRIC_AOT=0`` (the just-in-time kernel even where the clone
    has built the ahead-of-time one)."""
    if root is None:
        cache = Path(tempfile.mkdtemp(dir=tmp))
        env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(cache / "numba"),
                   MULTIFRIC_CACHE_DIR=str(cache / "multifric"), MULTIFRIC_AOT=aot)
    else:
        env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
        env.update(PYTHONPATH=str(src), MULTIFRIC_CACHE_DIR=str(root), MULTIFRIC_AOT=aot)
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


def _clone(commit, dest):
    subprocess.run(["git", "clone", "-q", str(REPO), str(dest)], check=True)
    subprocess.run(["git", "-C", str(dest), "checkout", "-q", commit], check=True)
    return subprocess.run(["git", "-C", str(dest), "rev-parse", "--short", "HEAD"],
                          check=True, capture_output=True, text=True).stdout.strip()


def second_clone(commits):
    """Each commit: clone A runs the commands (empty cache root), then clone B."""
    tmp = Path(tempfile.mkdtemp(prefix="mf-compile-"))
    print("| commit | command | first clone CPU s / wall s | second clone CPU s / wall s |")
    print("|---|---|---:|---:|")
    for commit in commits:
        root = tmp / f"cache-{commit}"
        rev = _clone(commit, tmp / f"a-{commit}")
        _clone(commit, tmp / f"b-{commit}")
        for argv in COMMANDS:
            cells = []
            for side in ("a", "b"):
                wall, cpu, rc = first_run(tmp / f"{side}-{commit}" / "src", argv, tmp, root)
                cells.append(f"{cpu:.1f} / {wall:.1f}" + ("" if rc == 0 else f" (exit {rc})"))
            print(f"| {rev} | `multifric {' '.join(argv)}` | {cells[0]} | {cells[1]} |",
                  flush=True)


def build_aot(src: Path, tmp: Path):
    """(wall s, CPU s) of the install-time ahead-of-time build (``python -m
    multifric._aot``, what ``setup.py`` runs in ``pip install``) of a clone that has one,
    else None."""
    if not (src / "multifric" / "_aot.py").exists():
        return None
    cache = Path(tempfile.mkdtemp(dir=tmp))
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(cache / "numba"),
               MULTIFRIC_CACHE_DIR=str(cache / "multifric"))
    c0, t0 = _child_cpu(), time.perf_counter()
    subprocess.run([sys.executable, "-m", "multifric._aot"], env=env, cwd=tmp, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0, _child_cpu() - c0


def main(commits, repeat=1, also_jit=False):
    tmp = Path(tempfile.mkdtemp(prefix="mf-compile-"))
    clones = {}
    for commit in commits:
        clone = tmp / f"clone-{commit}"
        subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
        subprocess.run(["git", "-C", str(clone), "checkout", "-q", commit], check=True)
        rev = subprocess.run(["git", "-C", str(clone), "rev-parse", "--short", "HEAD"],
                             check=True, capture_output=True, text=True).stdout.strip()
        built = build_aot(clone / "src", tmp)
        if built:
            print(f"{rev}: install-time ahead-of-time build (python -m multifric._aot) "
                  f"CPU {built[1]:.1f} s, wall {built[0]:.1f} s", flush=True)
        clones[commit] = (clone, rev, built is not None)
    print("\n| commit | kernel | command | CPU s | wall s | load (1 min) |")
    print("|---|---|---|---:|---:|---:|")
    runs = {}
    for _ in range(repeat):
        for commit in commits:
            clone, rev, has_aot = clones[commit]
            modes = (["1", "0"] if also_jit else ["1"]) if has_aot else ["1"]
            for aot in modes:
                kernel = "ahead of time" if has_aot and aot == "1" else "just in time"
                for argv in COMMANDS:
                    wall, cpu, rc = first_run(clone / "src", argv, tmp, aot=aot)
                    flag = "" if rc == 0 else f" (exit {rc})"
                    runs.setdefault((rev, kernel, " ".join(argv)), []).append((cpu, wall))
                    print(f"| {rev} | {kernel} | `multifric {' '.join(argv)}`{flag} | {cpu:.1f} |"
                          f" {wall:.1f} | {os.getloadavg()[0]:.1f} |", flush=True)
    if repeat > 1:
        print(f"\nMedians of {repeat} interleaved runs:\n")
        print("| commit | kernel | command | CPU s | wall s |")
        print("|---|---|---|---:|---:|")
        for (rev, kernel, cmd), v in runs.items():
            print(f"| {rev} | {kernel} | `multifric {cmd}` | "
                  f"{statistics.median(c for c, _ in v):.1f} | "
                  f"{statistics.median(w for _, w in v):.1f} |")


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser(description="first-run compile time of commits, each on a "
                                 "fresh clone with an empty numba cache")
    ap.add_argument("--repeat", type=int, default=1, metavar="N",
                    help="run the commits in turn N times and report medians")
    ap.add_argument("--second-clone", action="store_true",
                    help="time a second fresh clone after a first, with a user's caches")
    ap.add_argument("--also-jit", action="store_true",
                    help="also run commits that have the ahead-of-time kernel with "
                         "MULTIFRIC_AOT=0 (numba's just-in-time kernel)")
    ap.add_argument("commits", nargs="*", default=["HEAD"])
    a = ap.parse_args()
    if a.repeat < 1:
        ap.error(f"--repeat={a.repeat}: must be >= 1")
    if a.second_clone:
        second_clone(a.commits)
    else:
        main(a.commits, a.repeat, a.also_jit)
