"""Issue 13, the first run: the kernel's entry points compiled ahead of time at install
(``multifric._aot``, built by ``setup.py`` during ``pip install -e .``).

* the install built it, from exactly these sources, and the engine calls it;
* it gives the same numbers as numba's just-in-time kernel, bit for bit (the paper's
  sphere, a rattleback on the stiff solver, the sleeping top, scipy's RK45, LSODAc and BDF
  over the compiled right-hand side), and every signature in ``ENTRIES`` is the one the
  just-in-time dispatcher infers from the same runs;
* every compiled function the Python code calls is an entry (or on the short list that a
  run of a paper scene never calls), called through ``_aot.E``;
* arguments that do not match a signature go to the just-in-time dispatcher instead of
  crashing the ahead-of-time function; a stale or missing build, or one compiled for
  another CPU, is not used.
"""

import ast
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from multifric import _aot

SRC = pathlib.Path(_aot.__file__).resolve().parent

# the runs compared: (argv of `multifric run`), each small (~0.1-1 s once compiled)
RUNS = (
    ["sphere"],                                              # DOP853c, one event
    ["sphere", "--method", "RK45", "--t-end", "0.5"],        # scipy over _kernel.rhs
    ["sphere", "--method", "LSODAc", "--t-end", "0.5"],      # scipy's, guarded by the kernel
    ["sphere", "--method", "BDF", "--t-end", "0.3"],         # scipy's Jacobian: strided y
    ["rattleback", "--t-end", "0.3", "--method", "Radau5c"],  # the stiff solver
    ["sleeping-top", "--t-end", "0.05"],
)

_DRIVER = r"""
import contextlib, io, json, sys
from multifric.cli import main
from multifric import _aot
out = []
for k, argv in enumerate(json.loads(sys.argv[1])):
    path = sys.argv[2] + f"/run{k}.json"
    with contextlib.redirect_stdout(io.StringIO()):
        rc = main(["run", *argv, "--json", path])
    assert rc == 0, (argv, rc)
    out.append(json.load(open(path)))
sigs = {}
for module, name, _ in _aot.ENTRIES:
    d = _aot._dispatcher(module, name)
    sigs[name] = [str(s) for s in d.signatures]
from numba.core.registry import CPUDispatcher
from multifric import _kernel, fastsolve, stiff, _batch, integrator
loaded = sorted(m.__name__ + "." + k for m in (_kernel, fastsolve, stiff, _batch, integrator)
                for k, v in vars(m).items() if isinstance(v, CPUDispatcher) and v.signatures)
print(json.dumps({"status": _aot.status(), "fallbacks": _aot.FALLBACKS, "runs": out,
                  "jit_signatures": sigs, "jit_loaded": loaded}))
"""

# keys of a run's JSON summary that are wall-clock measurements (not results)
_TIMING = ("wall_s", "timing", "deferred_s", "compiled_s")


def _drive(tmp_path, aot: bool):
    env = dict(os.environ, MULTIFRIC_AOT="1" if aot else "0")
    d = tmp_path / ("aot" if aot else "jit")
    d.mkdir()
    p = subprocess.run([sys.executable, "-c", _DRIVER, json.dumps(RUNS), str(d)], env=env,
                       capture_output=True, text=True, timeout=1200)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout.splitlines()[-1])


def _strip(run):
    return {k: v for k, v in run.items() if k not in _TIMING}


def test_the_install_built_the_ahead_of_time_kernel():
    """``pip install -e .`` (the README's set-up) compiled it from these sources; if this
    fails after an edit of the kernel, ``python -m multifric._aot`` rebuilds it."""
    assert _aot.status().startswith("ahead-of-time kernel in use"), _aot.status()


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("aot")
    return _drive(tmp, aot=True), _drive(tmp, aot=False)


def test_ahead_of_time_and_just_in_time_give_the_same_numbers(both):
    aot, jit = both
    assert aot["status"].startswith("ahead-of-time kernel in use"), aot["status"]
    assert jit["status"].startswith("off (MULTIFRIC_AOT=0)"), jit["status"]
    assert aot["fallbacks"] == {}              # every call matched an entry's signature
    for argv, a, j in zip(RUNS, aot["runs"], jit["runs"]):
        assert a["status"] == "completed" and a["nfev"] > 0, argv
        assert _strip(a) == _strip(j), argv    # bit for bit: states, forces, events, nfev
    # the ahead-of-time process neither compiled nor loaded (from numba's cache) any of
    # the kernel's just-in-time code (the body formulas are plugin.py's own cfuncs)
    assert all(r["compiled_s"] == 0.0 for r in aot["runs"])
    assert aot["jit_loaded"] == [], aot["jit_loaded"]
    assert "multifric.fastsolve.dop_run" in jit["jit_loaded"]     # the check can see it


def test_entry_signatures_are_those_the_jit_infers(both):
    """Each ``ENTRIES`` signature is among those numba's dispatcher compiled for the same
    runs (so the ahead-of-time code is the same specialisation), and each entry the runs
    use has exactly one."""
    from numba.core import sigutils
    _, jit = both
    for module, name, sig in _aot.ENTRIES:
        args, _ = sigutils.normalize_signature(sig)
        seen = jit["jit_signatures"][name]
        if name == "contact_point_eval":       # Body.contact_point only (not in a run)
            continue
        assert seen, f"{name} was not called by the runs"
        assert str(tuple(args)) in seen, (name, str(tuple(args)), seen)


def _chain(node):
    """["a", "b", "c"] for the expression a.b.c (names and attributes only), else None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    return [node.id] + parts[::-1]


def _python_calls_of_dispatchers():
    """(module, dispatcher name, enclosing function, expression) for every reference to a
    numba dispatcher in plain (not compiled) Python code of the package: a call, an alias
    (``f = _K.rhs``), a callback, a function-local import -- anything but compiled code
    itself and ``_aot``'s own string-named lookups."""
    import importlib
    from numba.core.registry import CPUDispatcher
    found = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC.parent).with_suffix("")
        modname = ".".join(rel.parts).removesuffix(".__init__")
        try:
            mod = importlib.import_module(modname)
        except Exception:                      # optional stacks (dask, rerun) missing
            continue
        pkg = modname if path.name == "__init__.py" else modname.rpartition(".")[0]

        def visit(node, where, local):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                if "jit" in " ".join(ast.unparse(d) for d in node.decorator_list):
                    return                     # compiled code: calls stay dispatchers
                where, local = node.name, dict(local)
            if isinstance(node, ast.ImportFrom) and node.level:
                base = pkg
                for _ in range(node.level - 1):
                    base = base.rpartition(".")[0]
                src = importlib.import_module(base + ("." + node.module if node.module else ""))
                for al in node.names:
                    obj = getattr(src, al.name, None)
                    local[al.asname or al.name] = obj
                    if isinstance(obj, CPUDispatcher) and where != "<module>":
                        found.append((obj.py_func.__module__, obj.py_func.__name__, where,
                                      f"from ... import {al.name}"))
            parts = _chain(node)
            if parts and isinstance(node.ctx, ast.Load):
                if parts[:2] == ["_aot", "E"]:
                    return                     # the way in (a dispatcher when not built)
                obj = local.get(parts[0], getattr(mod, parts[0], None))
                for part in parts[1:]:         # a.b.c resolved as a whole: `f.py_func` is
                    obj = getattr(obj, part, None)   # not a use of the dispatcher f
                if isinstance(obj, CPUDispatcher) and where != "<module>":
                    found.append((obj.py_func.__module__, obj.py_func.__name__, where,
                                  ast.unparse(node)))
                return
            for child in ast.iter_child_nodes(node):
                visit(child, where, local)

        visit(ast.parse(path.read_text()), "<module>", {})
    return found


#: compiled functions plain Python uses directly: none is on a paper scene's run path
#: (the assembled matrices for tests and the Coulomb reference's kinematics, the
#: ellipsoid closest point and support search of the contact engine)
JIT_ONLY = {"assemble_body", "contact_kin", "finish_rhs", "kin_all", "normal_rate",
            "solve_all", "_closest", "_support_newton"}


def test_every_compiled_function_python_calls_goes_through_the_entries():
    calls = _python_calls_of_dispatchers()
    assert calls, "the scan found no call at all: it is broken"
    direct = {(m, n, f, t) for m, n, f, t in calls if n not in JIT_ONLY}
    assert not direct, f"call these through multifric._aot.E (and add them to ENTRIES): {direct}"
    # the entries are called through E somewhere (the scan above sees E's guards as
    # plain functions, not dispatchers, so look for the text)
    text = "\n".join(p.read_text() for p in SRC.rglob("*.py"))
    for _, name, _ in _aot.ENTRIES:
        assert f"_aot.E.{name}(" in text, name


def test_mismatched_arguments_go_to_the_jit_not_the_compiled_code():
    """A pycc function does not check its arguments (a float32 array crashes it): the
    guard sends anything but the exact signature to numba's dispatcher."""
    from multifric import integrator
    jit = integrator._unwrap_deg_into            # (n, bodies) angles, deg, unwrapped in place
    q = np.array([[0.0, 10.0], [350.0, 10.0], [-350.0, 10.0]])
    before = dict(_aot.FALLBACKS)
    np.testing.assert_array_equal(_aot.E._unwrap_deg_into(q.copy()), jit(q.copy()))
    assert _aot.FALLBACKS == before            # the exact signature: no fallback
    variants = (lambda: q.astype(np.float32),            # another dtype
                lambda: np.asfortranarray(q),            # not C-contiguous
                lambda: np.repeat(q, 2, axis=0)[::2])    # strided
    for make in variants:
        np.testing.assert_array_equal(_aot.E._unwrap_deg_into(make()), jit(make()))
    # a Python int where the signature says float64: the dispatcher, not a coercion
    f = np.array([[1.0, 0.3, 0.4], [2.0, 0.0, 0.1]])        # (n, 3) tau1, tau2, tau3, N
    args = lambda mu: (f, mu, np.empty(2), np.empty(2, np.int64), np.zeros(6, np.int64))
    assert _aot.E._cone_samples(*args(1)) == integrator._cone_samples(*args(1)) == 0.5
    if _aot._load()[0] is not None:
        assert _aot.FALLBACKS["_unwrap_deg_into"] - before.get("_unwrap_deg_into", 0) == 3
        assert _aot.FALLBACKS["_cone_samples"] - before.get("_cone_samples", 0) == 1


def test_a_stale_or_missing_build_is_not_used(monkeypatch):
    saved = dict(_aot._STATE)
    built = _aot._load()[0] is not None
    try:
        _aot._STATE.clear()
        monkeypatch.setattr(_aot, "_sources_digest", lambda: "0" * 64)   # other sources
        mod, why = _aot._load()
        assert mod is None
        assert why.startswith("stale" if built else "not built"), why
        if built:
            monkeypatch.undo()
            _aot._STATE.clear()
            monkeypatch.setattr(_aot, "_host_cpu", lambda: "i386 +x87")   # another machine
            mod, why = _aot._load()
            assert mod is None and why.startswith("built for another CPU"), why
            monkeypatch.undo()
            _aot._STATE.clear()
            here = _aot._toolchain()
            monkeypatch.setattr(_aot, "_toolchain",                      # another numba
                                lambda: "numba 0.0 llvmlite 0.0 cpu " + here.split(" cpu ")[1])
            mod, why = _aot._load()
            assert mod is None and why.startswith("built with numba "), why
        _aot._STATE.clear()
        monkeypatch.setattr(_aot, "MODULE", "_no_such_extension")
        mod, why = _aot._load()
        assert mod is None and why.startswith("not built"), why
        _aot._STATE.clear()
        monkeypatch.setenv("MULTIFRIC_AOT", "0")
        mod, why = _aot._load()
        assert mod is None and why.startswith("off"), why
    finally:
        _aot._STATE.clear()
        _aot._STATE.update(saved)
