"""Issue 13, the whole command: what ``multifric run sphere`` imports, and the pieces that
let it skip scipy.integrate / scipy.optimize give scipy's numbers bit for bit.

(The start-up time itself is measured by ``benchmarks/startup.py``, not here.)
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest


def _run_code(code, keys, env=None):
    """Run ``code`` in a fresh interpreter; (the process, {key: rest of its line}) for
    the stdout lines starting with one of ``keys`` ("RC ", ...)."""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=600, env=None if env is None else {**os.environ, **env})
    assert p.returncode == 0, p.stderr
    return p, dict(ln.split(" ", 1) for ln in p.stdout.splitlines() if ln.startswith(keys))


def test_run_sphere_imports_only_what_it_uses():
    """The paper's sphere through the real command line: no recording, plotting,
    symbolic or sweep stack, no contact engine, and no scipy.integrate / scipy.optimize
    (their import is ~0.5 s each on a 2-core machine, the run itself ~0.1 s)."""
    code = ("import sys\n"
            "from multifric.cli import main\n"
            "rc = main(['run', 'sphere'])\n"
            "heavy = ('rerun', 'matplotlib', 'sympy', 'dask', 'distributed', 'pandas',\n"
            "         'scipy.integrate', 'scipy.optimize', 'multifric.contact')\n"
            "print('RC', rc)\n"
            "print('HEAVY', sorted(m for m in heavy if m in sys.modules))\n")
    p, lines = _run_code(code, ("RC ", "HEAVY "))
    assert lines["RC"] == "0"
    assert lines["HEAVY"] == "[]"
    # it did run: the report's status line
    assert "status      completed" in p.stdout


def test_dop853_coefficients_are_scipys():
    """fastsolve reads scipy's dop853_coefficients from its file (without importing the
    scipy.integrate package): the very same arrays."""
    from scipy.integrate._ivp import dop853_coefficients as dc
    from multifric import fastsolve as fs
    for ours, theirs in ((fs._A, dc.A), (fs._B, dc.B), (fs._C, dc.C), (fs._E3, dc.E3),
                         (fs._E5, dc.E5), (fs._D, dc.D)):
        assert ours.dtype == np.float64
        assert np.array_equal(ours, np.asarray(theirs, dtype=np.float64))


def _cases():
    rng = np.random.default_rng(13)
    fs = [
        (lambda x: (x - 0.3) ** 2, 0.0, 1.0, 1e-5),
        (lambda x: math.cos(3 * x) + 0.1 * x, -2.0, 2.0, 1e-9),
        (lambda x: abs(x - 0.123456789), 0.0, 1.0, 1e-12),        # kink: golden steps
        (lambda x: -math.exp(-((x - 1e-3) / 1e-4) ** 2), 0.0, 0.01, 1e-12),  # narrow dip
        (lambda x: 1.0, 0.0, 1.0, 1e-8),                          # flat
        (lambda x: x, 2.0, 2.0, 1e-8),                            # empty interval
    ]
    for _ in range(6):
        c = rng.normal(size=4)
        lo = float(rng.uniform(-1, 0))
        fs.append((lambda x, c=c: float(np.polyval(c, x)), lo, lo + float(rng.uniform(0.1, 3)),
                   float(10 ** rng.uniform(-12, -4))))
    return fs


@pytest.mark.parametrize("case", _cases())
def test_minimize_bounded_is_scipys_bit_for_bit(case):
    """The event engine's bounded Brent (multifric._minscalar) against scipy's
    minimize_scalar(method='bounded'): same x, f(x) and evaluation count, exactly
    (an exact port: no tolerance)."""
    from scipy.optimize import minimize_scalar
    from multifric._minscalar import minimize_bounded
    f, a, b, xatol = case
    ref = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": xatol})
    x, fx, nfev = minimize_bounded(f, a, b, xatol=xatol)
    assert float(x) == float(ref.x)
    assert float(fx) == float(ref.fun)
    assert nfev == ref.nfev


def test_methods_mapping_resolves_scipy_solvers_on_demand():
    """integrator.METHODS imports scipy's classes on first look-up; the names and the
    classes are as before."""
    import scipy.integrate as si
    from multifric.integrator import METHODS
    from multifric.fastsolve import CompiledDOP853, GuardedScipy
    from multifric.stiff import CompiledRadau
    assert sorted(METHODS) == sorted(["DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA",
                                      "DOP853c", "LSODAc", "Radauc", "BDFc", "Radau5c"])
    for name in ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"):
        assert METHODS[name] is getattr(si, name)
    for name in ("LSODAc", "Radauc", "BDFc"):
        assert issubclass(METHODS[name], GuardedScipy)
        assert METHODS[name].base is getattr(si, name[:-1])
        assert METHODS[name] is METHODS[name]          # built once
    assert METHODS["DOP853c"] is CompiledDOP853 and METHODS["Radau5c"] is CompiledRadau
    assert "nope" not in METHODS
    with pytest.raises(KeyError):
        METHODS["nope"]


@pytest.mark.parametrize("aot", ["0", "1"])
def test_run_sphere_does_not_compile_the_stiff_solver(aot):
    """First-run compile time (issue 13): ``run sphere`` (the explicit DOP853c path)
    neither compiles nor loads the stiff solver's loop and helpers.  Checked in a subprocess by numba's
    compile events (a cold cache: every compiled function, callees included) and by
    the dispatchers' signatures (a warm one: what was loaded for a call from Python).
    With the ahead-of-time kernel (``multifric._aot``, ``aot="1"``) it neither compiles
    nor loads any of the kernel's just-in-time code."""
    code = (
        "from numba.core import event as ev\n"
        "from numba.core.registry import CPUDispatcher\n"
        "seen = set()\n"
        "class L(ev.Listener):\n"
        "    def on_start(self, e):\n"
        "        f = e.data['dispatcher'].py_func\n"
        "        seen.add(f.__module__ + '.' + f.__name__)\n"
        "    def on_end(self, e):\n"
        "        pass\n"
        "ev.register('numba:compile', L())\n"
        "from multifric.cli import main\n"
        "rc = main(['run', 'sphere'])\n"
        "from multifric import _kernel, fastsolve, stiff, _batch\n"
        "for m in (_kernel, fastsolve, stiff, _batch):\n"
        "    for k, v in vars(m).items():\n"
        "        if isinstance(v, CPUDispatcher) and v.signatures:\n"
        "            seen.add(m.__name__ + '.' + k)\n"
        "from multifric import _aot\n"
        "print('RC', rc)\n"
        "print('AOT', _aot.status())\n"
        "print('USED', ' '.join(sorted(seen)))\n")
    p, lines = _run_code(code, ("RC ", "USED ", "AOT "), env={"MULTIFRIC_AOT": aot})
    assert lines["RC"] == "0"
    used = set(lines.get("USED", "").split())
    if aot == "1":
        assert lines["AOT"].startswith("ahead-of-time kernel in use"), lines["AOT"]
        assert "status      completed" in p.stdout
        assert not {u for u in used if not u.startswith("multifric_formula")}, sorted(used)
        return
    # the run did go through the compiled explicit solver and its outputs
    assert {"multifric.fastsolve.dop_run", "multifric._batch.outputs_kernel"} <= used
    unused = {"multifric.stiff." + n for n in ("radau_run", "_newton", "_factor", "_lu",
                                               "_lu_solve", "_jacobian", "_wrms")}
    assert not (used & unused), sorted(used & unused)

