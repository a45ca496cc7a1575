"""The numba cache guard drops the compiled modules' cache files when any of their sources changes."""

import os

from multifric import _cachestamp


def _pkg(tmp_path):
    pkg = tmp_path / "pkg"
    cache = pkg / "__pycache__"
    cache.mkdir(parents=True)
    for stem in _cachestamp.COMPILED_MODULES:
        (pkg / f"{stem}.py").write_text(f"# {stem}\n")
    return pkg, cache


def _cache_files(cache):
    names = ["_kernel.rhs-100.py311.nbi", "_kernel.rhs-100.py311.1.nbc",
             "fastsolve.dop_run-20.py311.nbi", "stiff.radau_run-9.py311.nbi",
             "other.f-1.py311.nbi",                       # not a compiled multifric module
             "_kernel.cpython-311.pyc"]                    # Python's own cache: kept
    for n in names:
        (cache / n).write_bytes(b"x")
    return names


def test_first_call_stamps_then_keeps_cache(tmp_path):
    pkg, cache = _pkg(tmp_path)
    _cachestamp.refresh(str(pkg))                 # no stamp yet: stamps (and drops any files)
    names = _cache_files(cache)
    assert _cachestamp.refresh(str(pkg)) is False  # sources unchanged: nothing dropped
    assert sorted(os.listdir(cache)) == sorted(names + [_cachestamp._STAMP])


def test_edit_of_kernel_alone_drops_every_dependent_cache(tmp_path):
    pkg, cache = _pkg(tmp_path)
    _cachestamp.refresh(str(pkg))
    _cache_files(cache)
    (pkg / "_kernel.py").write_text("# _kernel, edited\n")
    assert _cachestamp.refresh(str(pkg)) is True
    left = sorted(os.listdir(cache))
    # fastsolve's and stiff's cached loops inline the kernel: gone with it
    assert left == sorted(["other.f-1.py311.nbi", "_kernel.cpython-311.pyc", _cachestamp._STAMP])
    assert _cachestamp.refresh(str(pkg)) is False  # stamped anew


# ---------------------------------------------------------------------------
# the shared, content-keyed cache (one folder per version of the sources)

def _copy_sources(dest):
    """The package's .py files (no caches) under dest/multifric."""
    import shutil
    src = os.path.dirname(_cachestamp.__file__)
    shutil.copytree(src, dest / "multifric", ignore=shutil.ignore_patterns("__pycache__"))
    return dest / "multifric"


def test_shared_cache_folder_is_keyed_by_the_sources_not_the_path(tmp_path):
    """Two copies of the same sources map to one folder; an edit of any module with
    cached compiled code (here the integrator's, not a cross-module one) to another."""
    a = _copy_sources(tmp_path / "a")
    b = _copy_sources(tmp_path / "b")
    fa, fb = _cachestamp.shared_cache_dir(str(a)), _cachestamp.shared_cache_dir(str(b))
    assert fa == fb
    assert fa == _cachestamp.shared_cache_dir()          # the installed package's sources
    (b / "integrator.py").write_text((b / "integrator.py").read_text() + "\n# edited\n")
    assert _cachestamp.shared_cache_dir(str(b)) != fa
    (a / "contact" / "closest.py").write_text("# edited\n")
    assert _cachestamp.shared_cache_dir(str(a)) not in (fa, _cachestamp.shared_cache_dir(str(b)))


def test_compiled_functions_are_cached_in_the_shared_folder():
    """multifric's cached functions use the shared folder (or, with NUMBA_CACHE_DIR set,
    numba's own locator); functions of other packages keep numba's locators."""
    from numba import njit
    from numba.core import config
    from multifric import _kernel, fastsolve
    from multifric.contact import closest
    from multifric import integrator
    folder = _cachestamp.install_shared_cache()
    paths = [f._cache._cache_path for f in (_kernel.evaluate, fastsolve.dop_run,
                                            integrator._cone_samples)]
    if config.CACHE_DIR:
        assert folder is None
        assert all(p.startswith(os.path.abspath(config.CACHE_DIR)) for p in paths)
        return
    assert folder is not None
    assert paths == [folder] * 3
    sub = [v for v in vars(closest).values() if hasattr(v, "_cache")][0]
    assert sub._cache._cache_path == os.path.join(folder, "contact")

    def not_ours(x):
        return x + 1.0
    f = njit(cache=True)(not_ours)        # this test file: numba's in-tree __pycache__
    assert not f._cache._cache_path.startswith(os.path.dirname(folder))


def test_a_second_copy_of_the_sources_compiles_nothing(tmp_path):
    """Copy B of the package loads what copy A (or any earlier run of these sources)
    compiled: its first `multifric run sphere` prints no compile notice and reports no
    compile time.  The default cache root is used, so A normally loads what the rest of
    the suite compiled (it compiles, ~15 s, only if that root is cold).  With
    ``MULTIFRIC_AOT=0``: the copies hold the ahead-of-time kernel too (multifric._aot),
    which would compile nothing anyway; this is the just-in-time kernel's cache."""
    import subprocess
    import sys
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["MULTIFRIC_AOT"] = "0"
    runs = []
    for name in ("a", "b"):
        pkg = _copy_sources(tmp_path / name)
        code = ("import sys, multifric\n"
                f"assert multifric.__file__.startswith({str(pkg)!r}), multifric.__file__\n"
                "from multifric.cli import main\n"
                "sys.exit(main(['run', 'sphere']))\n")
        p = subprocess.run([sys.executable, "-c", code], env=dict(env, PYTHONPATH=str(pkg.parent)),
                           capture_output=True, text=True, timeout=600, cwd=tmp_path)
        assert p.returncode == 0, p.stderr
        runs.append(p)
    assert "compiling" not in runs[1].stderr, runs[1].stderr
    assert "one-time numba compile" not in runs[1].stdout
    assert "status      completed" in runs[1].stdout
    # nothing was written beside either copy's sources
    for name in ("a", "b"):
        pyc = tmp_path / name / "multifric" / "__pycache__"
        names = os.listdir(pyc) if pyc.exists() else []     # (no folder at all: nothing)
        assert not any(n.endswith((".nbi", ".nbc")) for n in names)
