"""Output files are written to a temporary name and renamed when complete.

Their paths are checked before any work starts (:func:`check_output_file`,
:func:`check_output_dir`): a run must not end, after minutes of work, in a
traceback about a path the user mistyped.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager

from .errors import ParameterError

__all__ = ["atomic_write_text", "atomic_path", "check_output_file", "check_output_dir"]


def _nearest_dir(path):
    """The nearest existing ancestor of ``path`` (its parent when that exists)."""
    where = os.path.dirname(path)
    while not os.path.exists(where) and os.path.dirname(where) != where:
        where = os.path.dirname(where)
    return where


def _probe(name, value, where, rule):
    """Raise unless a directory can be created (and is removed at once) in ``where``.

    Writability is tried, not read from permission bits: as root ``os.access``
    passes on ``/proc`` and on read-only mounts."""
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".multifric-probe-", dir=where))
    except OSError as e:
        why = e.strerror or type(e).__name__
        # the OS's own words (on /proc: "No such file or directory" although it exists)
        raise ParameterError(name, value, f"{rule} ({where} is not writable: creating an "
                             f"entry there failed with {why!r})") from None


def _probe_creatable(name, value, path, verb, parent):
    """Raise unless ``path`` (absent) can be made: its nearest existing ancestor is a
    writable directory (``verb``, ``parent``: the message's words)."""
    where = _nearest_dir(path)
    if not os.path.isdir(where):
        raise ParameterError(name, value, f"cannot be {verb}: {where} is a file, not a "
                             f"directory")
    rule = (f"{parent} must be a writable directory" if where == os.path.dirname(path)
            else f"{parent} must be creatable: its nearest existing ancestor {where} must "
                 f"be a writable directory")
    _probe(name, value, where, rule)


def _abs(name, value, what):
    try:
        path = os.fspath(value)
    except TypeError:
        raise ParameterError(name, value, f"must be a {what} path") from None
    if not isinstance(path, str) or not path.strip():
        raise ParameterError(name, value, f"must be a {what} path (it is empty)")
    return os.path.abspath(path)


def check_output_file(value, name: str, suffix: str = None) -> str:
    """Check, before any work, that a file can be written at ``value``; its absolute path.

    ``value`` is not an existing directory, and its parent exists as a writable
    directory or can be made (its nearest existing ancestor is one: the missing
    folders are created when the file is written, :func:`atomic_path`).  Nothing is
    left behind.  With ``suffix`` (e.g. ``".rrd"``) the name must end in it (a rerun
    recording named ``x.json`` would be taken for the JSON summary).

    Raises
    ------
    ParameterError
        Named ``name`` (the CLI option or the keyword), with the value and the rule.
    """
    path = _abs(name, value, "file")
    if os.path.isdir(path):
        raise ParameterError(name, value, "must be a file path; it is an existing directory")
    if suffix and not path.lower().endswith(suffix):
        raise ParameterError(name, value, f"must be a {suffix} file (a rerun recording)"
                             if suffix == ".rrd" else f"must end in {suffix}")
    _probe_creatable(name, value, path, "written", "its folder")
    return path


#: the most samples a .rrd recording takes (``floor(t_end rate) + 1``): ~70 min of
#: motion at 240 Hz; each sample holds the states, contact points and forces (a few
#: hundred bytes), and a run of t_end 1e6 s at 240 Hz asked for 25 GiB after its work
MAX_RECORD_SAMPLES = 1_000_000


def check_record_rate(rate, t_end: float, name: str = "record_rate",
                      max_rate: float = None, t_name: str = "t_end") -> float:
    """Check, before any work, a recording's sample rate (Hz) against ``t_end`` (s).

    Raises
    ------
    ParameterError
        Named ``name`` if the rate is not a positive number or exceeds ``max_rate``;
        named ``t_name`` (with the rate in the rule) if the recording would take more
        than :data:`MAX_RECORD_SAMPLES` samples over ``[0, t_end]``.
    """
    import math
    from .errors import check_positive
    rate = check_positive(name, rate)
    if max_rate is not None and rate > max_rate:
        raise ParameterError(name, rate, f"must be <= {max_rate:g} samples per second")
    n = math.floor(rate * float(t_end) + 1e-9) + 1
    if n > MAX_RECORD_SAMPLES:
        raise ParameterError(t_name, float(t_end), f"a recording at {rate:g} Hz would take "
                             f"{n:,} samples; at most {MAX_RECORD_SAMPLES:,} "
                             f"(t_end <= {(MAX_RECORD_SAMPLES - 1) / rate:g} s at this rate)")
    return rate


def check_output_dir(value, name: str, exist_ok: bool = True) -> str:
    """Check, before any work, that files can be written under directory ``value``.

    ``value`` is a writable directory (``exist_ok``), or can be created: its
    nearest existing ancestor is a writable directory.  Nothing is created.

    Raises
    ------
    ParameterError
        Named ``name``, with the value and the rule broken.
    """
    path = _abs(name, value, "directory")
    if os.path.exists(path):
        if not os.path.isdir(path):
            raise ParameterError(name, value, "must be a directory; it is an existing file")
        if not exist_ok:
            raise ParameterError(name, value, "must not exist yet")
        _probe(name, value, path, "must be a writable directory")
    else:
        _probe_creatable(name, value, path, "created", "its parent")
    return path


@contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it to ``path`` on success.

    On any exception (KeyboardInterrupt included) the temporary file is
    removed, so ``path`` is either complete or untouched.
    """
    path = os.fspath(path)
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".part", dir=d)
    os.close(fd)
    # mkstemp creates 0600; give the file the mode an ordinary open() would
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def atomic_write_text(path, text: str):
    with atomic_path(path) as tmp:
        with open(tmp, "w") as f:
            f.write(text)
