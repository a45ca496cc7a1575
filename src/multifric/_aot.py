"""The kernel's entry points compiled ahead of time, at install (issue 13: the first run).

numba compiles the kernel (``_kernel``, ``fastsolve``, ``stiff``, ``_batch``, ...) the
first time it runs on a machine: 20-40 s of numba's own typing and lowering, in
proportion to the code (measured per function in the README's Performance section), and
no part of it can be trimmed by half.  So the functions Python calls into (:data:`ENTRIES`,
with their exact signatures) are compiled *ahead of time* by :mod:`numba.pycc` into the
extension module ``multifric._kernel_aot`` when the package is installed (``setup.py``
runs :func:`build`; by hand: ``python -m multifric._aot``), as scipy's compiled parts are
built at install.  The first run then compiles only a body's contact formula (~1 s,
:mod:`multifric.plugin`).

:data:`E` is the namespace the Python code calls the kernel through
(``_aot.E.dop_run(...)``).  Each name there is, on first use,

* a guard around the ahead-of-time function, when ``_kernel_aot`` imports, was built from
  exactly these sources (the SHA-256 of every module with code in it, :data:`AOT_MODULES`,
  compiled into it as ``sources_digest()``), with this numba and llvmlite and for this
  CPU (``built_for()``), and
  ``MULTIFRIC_AOT`` is not ``0``.  The guard checks every argument against the signature
  (a numpy array of that dtype, number of dimensions, C-contiguous and writeable; a
  Python or numpy scalar of that kind) and calls numba's just-in-time dispatcher when one
  does not match (:data:`FALLBACKS` counts those calls): a pycc function does not check
  its arguments itself, and a float32 array would crash it;
* else numba's just-in-time dispatcher itself (compiled on first use, cached on disk).

Both run the same machine code paths with the same LLVM optimisation; the results are
bit-identical (``tests/test_aot.py``), and :func:`status` says which one is in use.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import os
import sys

__all__ = ["ENTRIES", "E", "FALLBACKS", "AOT_MODULES", "build", "status", "MODULE"]

#: The extension module's name (in the package).  Its ``sources_digest()`` returns the
#: digest of the sources it was built from (:func:`_sources_digest`).
MODULE = "_kernel_aot"

_A1 = "f8[::1]"       # 1-d float64, C-contiguous
_A2 = "f8[:, ::1]"    # 2-d float64, C-contiguous
_A3 = "f8[:, :, ::1]"
_I1 = "i8[::1]"       # 1-d int64
_B1 = "b1[::1]"       # 1-d bool
_C2 = "c16[:, ::1]"   # 2-d complex128

# The arguments shared by the integration loops, the packed model of eq. (28):
# bp (nb, BP_SIZE) bodies, lp (nb, LP_SIZE) laws, sp (nb, SP_SIZE) surfaces, g m/s^2,
# beta rad, qg (ns, NQ) generated-formula slots, form int (the Sec. VI reduction).
_MODEL = f"{_A2}, {_A2}, {_A2}, f8, f8, f8, i8"

#: (module, function, numba signature): every compiled function the Python code calls.
#: Each is the signature the just-in-time dispatcher infers from the calls the engine
#: makes (``tests/test_aot.py`` checks that none is missing).
ENTRIES = (
    ("_kernel", "contact_point_eval", f"void({_A1}, f8, f8, f8, f8, f8, f8, {_A1})"),
    ("_kernel", "contact_kin_C", f"void({_A1}, i8, {_A1}, f8, {_A1}, {_A1})"),
    ("_kernel", "evaluate", f"i8({_A1}, {_A2}, {_A2}, {_A2}, f8, f8, i8, {_A2}, {_A2})"),
    ("_kernel", "rhs", f"i8({_A1}, {_MODEL}, {_A1}, {_A2}, {_A2})"),
    ("_kernel", "solve_body", f"b1({_A1}, i8, {_A1}, {_A1}, {_A1}, f8, i8, {_A1}, {_A2})"),
    ("fastsolve", "start",
     f"Tuple((i8, f8, i8, b1))(f8, {_A1}, {_A1}, f8, f8, f8, f8, {_MODEL}, {_A2}, {_A2}, "
     f"i8, {_A2}, {_I1}, b1)"),
    ("fastsolve", "dop_run",
     f"UniTuple(i8, 2)({_A1}, {_A1}, {_A1}, f8, f8, f8, f8, {_MODEL}, {_A2}, {_I1}, i8, b1, "
     f"{_A1}, {_A2}, {_A3}, {_I1}, {_A2}, {_A2}, {_B1}, b1)"),
    ("fastsolve", "dense_eval",
     f"i8(f8, i8, {_A1}, {_A2}, {_A3}, {_B1}, {_MODEL}, {_A2}, {_A2}, {_A1})"),
    ("fastsolve", "_signs_changed",
     f"i8({_A1}, {_A2}, {_A2}, {_A2}, f8, f8, i8, {_A2}, {_I1}, {_A2}, {_A2})"),
    ("stiff", "radau_run",
     f"UniTuple(i8, 2)({_A1}, {_A1}, {_A1}, f8, f8, f8, f8, {_MODEL}, {_A2}, {_I1}, i8, b1, "
     f"{_A1}, {_A2}, {_A3}, {_I1}, {_A2}, {_A2}, {_A2}, {_A2}, {_I1}, {_C2}, {_I1}, {_A2}, "
     f"{_A1})"),
    ("stiff", "radau_dense", f"void(f8, i8, {_A1}, {_A2}, {_A3}, {_A1})"),
    ("stiff", "_jacobian", f"i8({_A1}, {_A1}, {_MODEL}, {_A2}, {_A2}, {_A2}, {_A1}, {_A1})"),
    ("_batch", "outputs_kernel",
     f"f8(i8, i8, {_A1}, {_I1}, i8, i8, {_A1}, {_A2}, {_A3}, {_B1}, {_MODEL}, {_A2}, {_A2}, "
     f"{_A2}, {_A3}, {_A2}, {_A3}, {_A3}, {_A2}, {_A1}, {_A1}, {_I1})"),
    ("integrator", "_unwrap_deg_into", f"{_A2}({_A2})"),
    ("integrator", "_cone_samples", f"f8({_A2}, f8, {_A1}, {_I1}, {_I1})"),
)

#: Calls that went to the just-in-time dispatcher because an argument did not match the
#: ahead-of-time signature: {name: count}.
FALLBACKS: dict = {}

_PKG_DIR = os.path.dirname(os.path.abspath(__file__))
_STATE: dict = {}


#: The modules whose compiled code is in the extension (paths relative to the package,
#: without ``.py``): its digest, :func:`_sources_digest`, is of their sources.
AOT_MODULES = ("_kernel", "plugin", "fastsolve", "stiff", "_batch", "integrator", "_aot")


def _sources_digest() -> str:
    from ._cachestamp import _digest
    return _digest(_PKG_DIR, AOT_MODULES)


def _toolchain() -> str:
    """The numba and llvmlite versions and this machine's CPU: what a ``host`` build of
    the extension was compiled with and for."""
    import llvmlite
    import numba
    return f"numba {numba.__version__} llvmlite {llvmlite.__version__} cpu {_host_cpu()}"


def _stale_toolchain(built_for: str) -> str:
    """"" if an extension stamped ``built_for`` (:func:`_toolchain` at its build, or the
    same with ``cpu generic``) runs here as built; else what differs, for the status."""
    b_tool, _, b_cpu = built_for.partition(" cpu ")
    h_tool, _, h_cpu = _toolchain().partition(" cpu ")
    if b_tool != h_tool:
        return f"with {b_tool}, this is {h_tool}"
    if b_cpu != "generic" and b_cpu != h_cpu:
        return (f"for another CPU ({b_cpu.split()[0]}, this one is {h_cpu.split()[0]}"
                + (" with other features)" if b_cpu.split()[0] == h_cpu.split()[0] else ")"))
    return ""


def _host_cpu() -> str:
    """This machine's CPU as LLVM sees it: ``"<model> <feature flags>"`` (what numba's JIT
    compiles for, and what a ``host`` build of the extension was compiled for)."""
    import llvmlite.binding as ll
    return f"{ll.get_host_cpu_name()} {ll.get_host_cpu_features().flatten()}"


def _export_name(module: str, name: str) -> str:
    return module.replace("/", "_") + "__" + name


def _load():
    """(extension module or None, one-line status) -- computed once per process."""
    if "loaded" in _STATE:
        return _STATE["loaded"]
    mod, why = None, ""
    if os.environ.get("MULTIFRIC_AOT", "1").strip() == "0":
        why = "off (MULTIFRIC_AOT=0): the kernel is compiled just in time"
    else:
        try:
            found = importlib.util.find_spec("multifric." + MODULE)
        except (ImportError, ValueError):
            found = None
        if found is None:
            why = ("not built (no multifric/" + MODULE + " extension; `pip install -e .` or "
                   "`python -m multifric._aot` builds it): the kernel is compiled just in time")
        else:
            try:
                ext = importlib.import_module("multifric." + MODULE)
                stamp, cpu = ext.sources_digest(), ext.built_for()
            except Exception as e:     # ImportError, or an extension without its stamps
                ext, stamp = None, f"({type(e).__name__}: {e})"
            if ext is None:
                why = f"not importable {stamp}: the kernel is compiled just in time"
            elif stamp != _sources_digest():
                why = ("stale (built from other sources than these; `python -m multifric._aot` "
                       "rebuilds it): the kernel is compiled just in time")
            elif skew := _stale_toolchain(cpu):
                why = (f"built {skew} (`python -m multifric._aot` rebuilds it): the kernel is "
                       "compiled just in time")
            else:
                mod = ext
                why = "ahead-of-time kernel in use (" + os.path.basename(ext.__file__) + ")"
    _STATE["loaded"] = (mod, why)      # one store: another thread sees both or neither
    return mod, why


def status() -> str:
    """One line: whether the ahead-of-time kernel is in use, and if not, why."""
    return _load()[1]


def _dispatcher(module: str, name: str):
    return getattr(importlib.import_module("multifric." + module.replace("/", ".")), name)


_NP_SCALARS = {"float64": "_np.float64", "int64": "_np.int64", "bool": "_np.bool_"}
_PY_SCALARS = {"float64": "float", "int64": "int", "bool": "bool"}


def _guard_source(name, params, argtypes):
    """Source of ``def name(params): if <every argument matches>: return aot(...); ...``."""
    from numba.core import types
    conds = []
    for p, t in zip(params, argtypes):
        if isinstance(t, types.Array):
            dt = str(t.dtype)
            conds.append(f"type({p}) is _nd and {p}.dtype is _DT_{dt} and {p}.ndim == {t.ndim}"
                         f" and {p}.flags.c_contiguous and {p}.flags.writeable")
        else:
            k = "bool" if isinstance(t, types.Boolean) else str(t)
            py = f"type({p}) is {_PY_SCALARS[k]}"
            if k == "int64":      # a Python int beyond int64: the JIT (uint64 or an error)
                py += f" and -9223372036854775808 <= {p} <= 9223372036854775807"
            conds.append(f"({py} or type({p}) is {_NP_SCALARS[k]})")
    args = ", ".join(params)
    body = " and\n            ".join(conds) or "True"
    return (f"def {name}({args}):\n"
            f"    if ({body}):\n"
            f"        return _aot({args})\n"
            f"    _FALLBACKS[{name!r}] = _FALLBACKS.get({name!r}, 0) + 1\n"
            f"    return _jit({args})\n")


def _resolve(module: str, name: str, sig: str):
    jit = _dispatcher(module, name)
    mod, _ = _load()
    if mod is None:
        return jit
    import numpy as np
    from numba.core import sigutils
    argtypes, _ = sigutils.normalize_signature(sig)
    params = list(inspect.signature(jit.py_func).parameters)
    if len(params) != len(argtypes):      # cannot happen for a stamp-matched build
        return jit
    ns = {"_nd": np.ndarray, "_np": np, "_aot": getattr(mod, _export_name(module, name)),
          "_jit": jit, "_FALLBACKS": FALLBACKS,
          "_DT_float64": np.dtype(np.float64), "_DT_int64": np.dtype(np.int64),
          "_DT_bool": np.dtype(np.bool_),
          "_DT_complex128": np.dtype(np.complex128)}
    exec(compile(_guard_source(name, params, argtypes), f"<multifric._aot {name}>", "exec"), ns)
    fn = ns[name]
    fn.__doc__ = jit.py_func.__doc__
    fn.__wrapped__ = jit
    return fn


class _Entries:
    """The kernel's entry points (:data:`ENTRIES`), each resolved on first use."""

    _by_name = {name: (module, name, sig) for module, name, sig in ENTRIES}

    def __getattr__(self, name):
        try:
            spec = self._by_name[name]
        except KeyError:
            raise AttributeError(f"multifric._aot.E has no entry {name!r}") from None
        fn = _resolve(*spec)
        setattr(self, name, fn)
        return fn

    def __repr__(self):
        return f"<multifric kernel entries ({len(self._by_name)}): {status()}>"


E = _Entries()


def build(output_dir: str | None = None, output_file: str | None = None,
          verbose: bool = False) -> str:
    """Compile :data:`ENTRIES` ahead of time into the extension ``multifric._kernel_aot``.

    Parameters
    ----------
    output_dir : str, optional
        Where the extension goes (default: the package directory).
    output_file : str, optional
        The extension's file name (default: numba's, e.g.
        ``_kernel_aot.cpython-311-x86_64-linux-gnu.so``).
    verbose : bool
        Let numba.pycc print the compiler commands.

    Returns
    -------
    str
        The extension's path.  It holds the digest of the sources it was compiled from
        (``sources_digest()``), so a build from other sources is never used.
    """
    import time
    import warnings
    output_dir = output_dir or _PKG_DIR
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # numba.pycc's pending-deprecation notice
        from numba.pycc import CC
    from ._compile import WATCH
    WATCH.announced = True        # numba's compile events fire here too: no first-run notice
    t0 = time.perf_counter()
    cc = CC(MODULE, source_module=__name__)
    cc.output_dir = output_dir
    if output_file:
        cc.output_file = output_file
    cc.verbose = verbose
    # this machine's CPU model by default, the code numba's JIT generates (the generic
    # x86-64 model measured 3-8 % slower on the explicit path, within the noise:
    # benchmarks/aot_cpu_model.py); MULTIFRIC_AOT_CPU=generic for a portable build
    cpu = os.environ.get("MULTIFRIC_AOT_CPU", "host").strip() or "host"
    if cpu not in ("host", "generic"):
        raise ValueError(f"MULTIFRIC_AOT_CPU={cpu!r}: must be 'host' or 'generic'")
    cc.target_cpu = "" if cpu == "generic" else "host"
    built_for = _toolchain() if cpu == "host" else _toolchain().split(" cpu ")[0] + " cpu generic"
    for module, name, sig in ENTRIES:
        cc.export(_export_name(module, name), sig)(_dispatcher(module, name).py_func)
    # the stamp travels inside the binary (setuptools copies only the extension itself
    # from its build folder into an editable install's source tree)
    ns: dict = {}
    exec(f"def sources_digest():\n    return {_sources_digest()!r}\n"
         f"def built_for():\n    return {built_for!r}\n", ns)
    cc.export("sources_digest", "unicode_type()")(ns["sources_digest"])
    cc.export("built_for", "unicode_type()")(ns["built_for"])
    # numba's AOT codegen gives a "host" build the CPU model's name but no feature flags
    # (the model's defaults): pass this machine's own, exactly as its JIT does, so a VM
    # that masks a feature of its model gets no instruction it lacks
    from numba.core import codegen as _cg
    plain = _cg.AOTCPUCodegen._customize_tm_features
    if cpu == "host":
        _cg.AOTCPUCodegen._customize_tm_features = lambda self: _host_cpu().split(" ", 1)[1]
    try:
        cc.compile()
    finally:
        _cg.AOTCPUCodegen._customize_tm_features = plain
    print(f"multifric: compiled the kernel ahead of time in {time.perf_counter() - t0:.1f} s "
          f"({os.path.join(output_dir, cc.output_file)})", file=sys.stderr)
    return os.path.join(output_dir, cc.output_file)


if __name__ == "__main__":
    build(verbose="-v" in sys.argv[1:])
