"""The ahead-of-time kernel's CPU model (multifric._aot): generic x86-64 against this
machine's, and against numba's JIT, on the integration alone.

Run:  python benchmarks/aot_cpu_model.py [rounds]        (default 4)

Two copies of this checkout's ``src`` are made in a temporary folder and each gets its
extension built (``python -m multifric._aot``), one with ``MULTIFRIC_AOT_CPU=generic``
(the portable model, pycc's default), one with ``host`` (the default since: this CPU's
model and feature flags, as the JIT compiles).  Then, in ``rounds`` interleaved rounds,
a fresh process per variant (generic, host, and the JIT: ``MULTIFRIC_AOT=0``) times the
integration (``Result.timing["integration"]``) of the rolling rattleback (DOP853c, tol
1e-5, 5 s), the sphere (eps_v 1e-5, tol 1e-10, 1 s) and the continuous rattleback
(Radau5c, tol 1e-6, 5 s), best of 15 / 30 / 2 warm runs; the best of the rounds is
printed per variant (the machines are shared: the minimum is the least disturbed).
Slow: two builds (~1 min each on 2 cores) and ~1 min per round.
"""

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

_TIMER = r"""
import json, multifric as mf
from multifric import _aot
def best(make, t_end, n, **kw):
    mf.simulate(make(), t_end, **kw)
    return min(mf.simulate(make(), t_end, **kw).timing["integration"] for _ in range(n))
r = best(lambda: mf.scenes.build("rattleback", law="rolling"), 5.0, 15, rtol=1e-5, atol=1e-5)
s = best(lambda: mf.scenes.build("sphere", eps_v=1e-5), 1.0, 30, rtol=1e-10, atol=1e-10)
c = best(lambda: mf.scenes.build("rattleback", law="continuous", eps_v=1e-5), 5.0, 2,
         rtol=1e-6, atol=1e-6)
print(json.dumps({"rolling": r, "sphere": s, "continuous": c, "status": _aot.status()}))
"""


def _copy(dest: Path, cpu: str) -> Path:
    shutil.copytree(REPO / "src", dest / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "_kernel_aot*", "*.egg-info"))
    env = dict(os.environ, PYTHONPATH=str(dest / "src"), MULTIFRIC_AOT_CPU=cpu)
    subprocess.run([sys.executable, "-m", "multifric._aot"], env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return dest / "src"


def main(rounds=4):
    import json
    tmp = Path(tempfile.mkdtemp(prefix="mf-aotcpu-"))
    host = _copy(tmp / "host", "host")
    variants = {"generic": (_copy(tmp / "generic", "generic"), "1"),
                "host": (host, "1"),
                "jit": (host, "0")}         # the same sources, MULTIFRIC_AOT=0
    best: dict = {}
    for k in range(rounds):
        for name, (src, aot) in variants.items():
            env = dict(os.environ, PYTHONPATH=str(src), MULTIFRIC_AOT=aot)
            p = subprocess.run([sys.executable, "-c", _TIMER], env=env, capture_output=True,
                               text=True, check=True)
            d = json.loads(p.stdout.splitlines()[-1])
            expect = "off" if aot == "0" else "ahead-of-time kernel in use"
            assert d.pop("status").startswith(expect), name
            print(f"round {k + 1} {name:8s} " + "  ".join(f"{q} {v * 1e3:.2f} ms"
                                                         for q, v in d.items()), flush=True)
            for q, v in d.items():
                best[(name, q)] = min(best.get((name, q), float("inf")), v)
    print(f"\nBest of {rounds} interleaved rounds, integration ms (load "
          f"{os.getloadavg()[0]:.1f}):\n")
    print("| kernel | rolling rattleback | sphere | continuous rattleback (Radau5c) |")
    print("|---|---:|---:|---:|")
    for name in variants:
        print(f"| {name} | " + " | ".join(f"{best[(name, q)] * 1e3:.2f}"
                                          for q in ("rolling", "sphere", "continuous")) + " |")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 4)
