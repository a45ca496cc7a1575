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
