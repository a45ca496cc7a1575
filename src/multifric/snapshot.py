"""Pictures of a recording, rendered by rerun's own viewer, headless.

``multifric snapshot FILE.rrd --at 0,2.5,5 --out DIR`` and the rendered
playback test (``tests/test_playback_render.py``) both go through
:class:`HeadlessViewer`: it starts rerun 0.41's *native* viewer without a
window, bound to loopback::

    rerun --headless --bind 127.0.0.1 --port P --window-size 1280x800 --hide-welcome-screen

and drives it with ``rerun.experimental.ViewerClient`` (open the file, read
the views, move the time cursor, take PNG screenshots of one view or of the
whole viewer).  On a machine without a GPU the viewer renders with Mesa's
software Vulkan driver, lavapipe (Debian/Ubuntu package
``mesa-vulkan-drivers``); without any Vulkan driver it falls back to GL and
exits (status 102, "Failed to get render context"), which is reported as a
one-line :class:`ViewerUnavailable`.

The viewer runs with private ``XDG_CONFIG_HOME`` / ``XDG_DATA_HOME`` /
``XDG_CACHE_HOME`` directories (a temporary directory, removed afterwards) in
which ``rerun analytics disable`` has been run: no usage analytics are sent,
the user's own rerun settings are not touched, and no stored layout of an
earlier session changes the pictures.  ``RUST_LOG=error``: the viewer's info
and warning messages would otherwise be drawn as notifications over the
pictures for their first ~10 s.

Timeouts (each stated, none unbounded): starting the viewer and its first
answer, ``timeout`` s (default :data:`DEFAULT_TIMEOUT`); loading a file,
``timeout`` s; every other viewer call, rerun's own 15 s, tried twice if the
viewer is still running (30 s at most).  The viewer process
is always killed on exit (``with`` block, error or interrupt).

Measured on the 2-core development machine (software rendering): viewer start
to first answer 0.6-0.7 s idle, 2-6 s under load from other jobs; opening a
0.64 MB recording 0.2-1.6 s; a screenshot of the 3-D view 0.2-0.7 s idle
(1.7 s for the first, which compiles shaders), 1-9 s under load;
``multifric snapshot`` of a 5 s rattleback at three times, end to end, 9 s
idle and 14-30 s under load.
"""

from __future__ import annotations

import math
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

from .errors import ParameterError

__all__ = [
    "DEFAULT_TIMEOUT",
    "WINDOW_SIZE",
    "ViewerUnavailable",
    "HeadlessViewer",
    "recording_time_range",
    "parse_times",
    "check_viewer_url",
    "snapshot",
    "free_port",
    "vulkan_driver_present",
    "viewer_unavailable_reason",
]

#: Seconds allowed for the viewer to start and answer, and for a file to load.
DEFAULT_TIMEOUT = 30.0

#: The viewer's window size, logical points (width, height).
WINDOW_SIZE = (1280, 800)


class ViewerUnavailable(ParameterError):
    """The headless viewer cannot be had: no ``rerun`` executable, no renderer
    (no Vulkan driver), or it does not answer within the timeout."""


def free_port() -> int:
    """A TCP port free on 127.0.0.1 at the time of the call."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def viewer_unavailable_reason():
    """Why rerun's headless viewer cannot run here (a sentence), or None when it can:
    its executable must be on PATH and a Vulkan driver present."""
    import shutil
    if shutil.which("rerun") is None:
        return "rerun's viewer executable is not on PATH (pip install rerun-sdk==0.41.0)"
    if not vulkan_driver_present():
        return ("no Vulkan driver for rerun's viewer (Debian/Ubuntu: apt-get install "
                "mesa-vulkan-drivers; .ci/run installs it when run as root)")
    return None


def vulkan_driver_present() -> bool:
    """Whether a Vulkan driver manifest (an ICD, e.g. Mesa's lavapipe) is installed.

    Looks where the Vulkan loader looks on Linux (``VK_ICD_FILENAMES`` /
    ``VK_DRIVER_FILES`` first, then ``/usr/share/vulkan/icd.d``,
    ``/etc/vulkan/icd.d``, ``/usr/local/share/vulkan/icd.d``).  Other
    platforms have their own drivers: True.
    """
    if not sys.platform.startswith("linux"):
        return True
    env = os.environ.get("VK_DRIVER_FILES") or os.environ.get("VK_ICD_FILENAMES")
    if env:
        return any(os.path.isfile(p) for p in env.split(os.pathsep))
    for d in ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d"):
        if os.path.isdir(d) and any(f.endswith(".json") for f in os.listdir(d)):
            return True
    return False


def recording_time_range(path, timeline: str = None):
    """Check that ``path`` is a readable rerun recording; return its time range.

    Read with rerun's own reader (``rerun.chunk.RrdReader``), without a viewer.

    Parameters
    ----------
    path : str or path
    timeline : str, optional
        Default :data:`multifric.recording.TIMELINE` (``sim_time``, a duration).

    Returns
    -------
    (t0, t1) : tuple of float
        First and last time on the timeline, s.

    Raises
    ------
    ParameterError
        Missing file, not a readable ``.rrd``, or no data on the timeline.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):  # before importing rerun: a quick answer
        raise ParameterError("file", path, "does not exist or is not a file")
    import warnings

    import pyarrow as pa
    from rerun.chunk import RrdReader

    from .recording import TIMELINE
    timeline = timeline or TIMELINE
    lo, hi = math.inf, -math.inf
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            reader = RrdReader(path)
            chunks = reader.store().stream()
            for ch in chunks:
                if timeline in ch.timeline_names:
                    col = ch.to_record_batch().column(timeline).cast(pa.int64())
                    vals = col.to_numpy(zero_copy_only=False)
                    if vals.size:
                        lo, hi = min(lo, int(vals.min())), max(hi, int(vals.max()))
    except Exception as e:  # rerun's reader raises RuntimeError/ValueError on bad files
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ParameterError("file", path, f"is not a readable rerun recording ({msg})") from None
    if lo > hi:
        raise ParameterError("file", path, f"has no data on the timeline {timeline!r} "
                             "(not a multifric recording?)")
    return lo * 1e-9, hi * 1e-9


def parse_times(text: str, t_range=None):
    """``"0,2.5,5"`` -> ``[0.0, 2.5, 5.0]``, each inside ``t_range`` (s) if given.

    Raises
    ------
    ParameterError
        Not a comma-separated list of finite numbers, or a time outside the
        recording (1e-9 s allowance: the timeline is stored in nanoseconds).
    """
    ts = []
    for part in str(text).split(","):
        try:
            t = float(part)
        except ValueError:
            raise ParameterError("--at", text, "must be comma-separated times in s, "
                                 "e.g. 0,2.5,5") from None
        if not math.isfinite(t):
            raise ParameterError("--at", part, "must be a finite time in s")
        ts.append(t)
    if t_range is not None:
        t0, t1 = t_range
        for t in ts:
            if not (t0 - 1e-9 <= t <= t1 + 1e-9):
                raise ParameterError("--at", t, f"is outside the recording: "
                                     f"its sim_time runs from {t0:g} to {t1:g} s")
    return ts


#: URL schemes of rerun's viewer, as ``rerun.experimental.ViewerClient.connect`` takes them
VIEWER_SCHEMES = ("rerun+http", "rerun+https", "rerun")


def check_viewer_url(url, name: str = "--viewer") -> str:
    """Check the form of a running viewer's URL, ``rerun+http://HOST:PORT/proxy``.

    The form rerun documents for ``ViewerClient.connect``: scheme ``rerun+http``,
    ``rerun+https`` or ``rerun``, a host, an optional port 1-65535, path ``/proxy``.
    Checked before any connection: rerun's client rejects a malformed URL at once,
    but the start loop would have retried it for the whole timeout.

    Raises
    ------
    ParameterError
        Named ``name`` (the CLI's option), with the value and the rule broken.
    """
    from urllib.parse import urlsplit
    rule = ("must be a viewer URL rerun+http://HOST:PORT/proxy (or rerun+https://, "
            "rerun://), e.g. rerun+http://127.0.0.1:9876/proxy")
    if not isinstance(url, str):
        raise ParameterError(name, url, rule)
    try:
        u = urlsplit(url.strip())
        port = u.port   # ValueError when not a number in 0-65535
    except ValueError:
        raise ParameterError(name, url, rule) from None
    if (u.scheme.lower() not in VIEWER_SCHEMES or not u.hostname or u.path != "/proxy"
            or u.query or u.fragment or u.username is not None or port == 0):
        raise ParameterError(name, url, rule)
    return url.strip()


def _viewer_binary():
    """Path of rerun's viewer binary itself, or None.

    The ``rerun`` on PATH is a Python entry point (often behind a pyenv shim) that
    starts the real binary as a *child* and waits: killing the process we started
    then orphaned the viewer, which kept running.  rerun-sdk ships the binary as
    ``rerun_cli/rerun``; ``RERUN_CLI_PATH`` overrides it as in rerun's own launcher.
    """
    path = os.environ.get("RERUN_CLI_PATH")
    if path and not (os.path.isfile(path) and os.access(path, os.X_OK)):
        # falling back to the launcher on PATH would bring back the orphaned viewer
        raise ViewerUnavailable("RERUN_CLI_PATH", path, "is not an executable file")
    if not path:
        try:
            import rerun_cli
        except ImportError:
            rerun_cli = None
        if rerun_cli is not None:
            path = os.path.join(os.path.dirname(rerun_cli.__file__),
                                "rerun" + (".exe" if sys.platform.startswith("win") else ""))
    if path and os.path.isfile(path) and os.access(path, os.X_OK):
        return path
    return shutil.which("rerun")


def _die_with_parent() -> list:
    """The command prefix that has Linux kill the viewer when this process dies.

    ``close()`` (and the ``with`` block) stops the viewer on a normal exit or Ctrl-C;
    a process killed outright (SIGKILL, a CI timeout, a closed terminal) runs no Python,
    and its headless viewer stayed alive holding a port and a CPU.  util-linux's
    ``setpriv --pdeathsig KILL`` sets ``PR_SET_PDEATHSIG`` and execs the viewer in
    place (same pid), so the kernel does that cleanup.  (A ``preexec_fn`` calling
    prctl would do the same but is unsafe once rerun's threads are running.)  The
    signal fires when the *thread* that started the viewer ends: start it from a
    thread that lives as long as the viewer is used (the main thread in the CLI and
    the tests).  Without Linux or setpriv this is ``[]`` and ``close()`` still applies.
    """
    if not sys.platform.startswith("linux"):
        return []
    exe = shutil.which("setpriv")
    return [exe, "--pdeathsig", "KILL"] if exe else []


class HeadlessViewer:
    """rerun's native viewer, headless on 127.0.0.1, driven through ``ViewerClient``.

    Use as a context manager; the process is killed on exit.

    Parameters
    ----------
    size : (int, int)
        Window size, logical points (default :data:`WINDOW_SIZE`).
    timeout : float
        Seconds allowed for the start (and for each file to load), > 0.
    url : str, optional
        Connect to this already-running viewer (``rerun+http://HOST:PORT/proxy``)
        instead of starting one; nothing is killed then.
    exe : str, optional
        The ``rerun`` executable (default: the one on PATH).

    Attributes
    ----------
    client : rerun.experimental.ViewerClient
    start_s : float
        Wall time from start to the viewer's first answer, s.
    """

    def __init__(self, size=WINDOW_SIZE, timeout: float = DEFAULT_TIMEOUT, url: str = None,
                 exe: str = None):
        if not (isinstance(timeout, (int, float)) and math.isfinite(timeout) and timeout > 0):
            raise ParameterError("timeout", timeout, "must be a finite number of seconds > 0")
        self.size = (int(size[0]), int(size[1]))
        self.timeout = float(timeout)
        self.url = None if url is None else check_viewer_url(url, "url")
        self.exe = exe
        self.proc = None
        self.client = None
        self.start_s = math.nan
        self._home = None
        self._log = None

    # -- process -----------------------------------------------------------
    def __enter__(self):
        try:
            self.start()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()

    def start(self):
        """Start the viewer (unless ``url`` was given) and wait for its first answer."""
        import rerun.experimental as rx
        t0 = time.perf_counter()
        if self.url is None:
            exe = self.exe or _viewer_binary()
            if exe is None:
                raise ViewerUnavailable("viewer", "rerun", "executable not found on PATH "
                                        "(it comes with pip install rerun-sdk==0.41.0)")
            self._home = tempfile.mkdtemp(prefix="multifric-viewer-")
            env = dict(os.environ)
            for var, sub in (("XDG_CONFIG_HOME", "config"), ("XDG_DATA_HOME", "data"),
                             ("XDG_CACHE_HOME", "cache")):
                env[var] = os.path.join(self._home, sub)
            # errors only: info/warning log lines become toasts drawn over the pictures
            env["RUST_LOG"] = "error"
            port = free_port()
            self.url = f"rerun+http://127.0.0.1:{port}/proxy"
            self._log = open(os.path.join(self._home, "viewer.log"), "w+b")
            try:
                subprocess.run([exe, "analytics", "disable"], env=env, capture_output=True,
                               timeout=self.timeout, check=False)
                self.proc = subprocess.Popen(
                    _die_with_parent() + [
                        exe, "--headless", "--bind", "127.0.0.1", "--port", str(port),
                        "--window-size", f"{self.size[0]}x{self.size[1]}",
                        "--hide-welcome-screen"],
                    stdin=subprocess.DEVNULL, stdout=self._log, stderr=subprocess.STDOUT,
                    env=env)
            except (OSError, subprocess.SubprocessError) as e:
                raise ViewerUnavailable("viewer", exe, f"cannot be started ({e})") from None
        deadline = t0 + self.timeout
        last = None
        while True:
            if self.proc is not None and self.proc.poll() is not None:
                raise ViewerUnavailable("viewer", self.url, self._exit_reason())
            try:
                c = rx.ViewerClient.connect(self.url)
            except ValueError as e:  # "Invalid URI ...": no retry makes it valid
                msg = str(e).strip().splitlines()[0][:160] if str(e).strip() else "invalid"
                raise ViewerUnavailable("viewer", self.url, f"is not a viewer URL ({msg})") \
                    from None
            except Exception as e:  # not listening yet / refused
                last, c = e, None
            if c is not None:
                try:
                    c.get_state()
                    self.client = c
                    break
                except Exception as e:  # not answering yet
                    last = e
            if time.perf_counter() > deadline:
                why = str(last).strip().splitlines()[0][:120] if last is not None else ""
                raise ViewerUnavailable("viewer", self.url,
                                        f"did not answer within {self.timeout:g} s ({why})")
            time.sleep(0.2)
        # the viewer's server answers before its renderer is up: render one small
        # picture, so a missing driver shows here and not in the first real shot
        self._call(self.client.take_screenshot, max_size=16)
        self.start_s = time.perf_counter() - t0
        return self

    def _call(self, fn, *args, retry: bool = True, **kwargs):
        """Call the viewer; a dead or silent viewer becomes a one-line ViewerUnavailable.

        ``retry``: one more attempt if the viewer is alive but did not answer in
        rerun's 15 s (software rendering on a heavily loaded machine can take ~10 s a
        frame), so a call takes 30 s at most.
        """
        try:
            return fn(*args, **kwargs)
        except Exception as e:
            alive = self.proc is None or self.proc.poll() is None
            if retry and alive:
                return self._call(fn, *args, retry=False, **kwargs)
            if self.proc is not None:
                try:
                    self.proc.wait(timeout=2.0)
                except subprocess.TimeoutExpired:
                    pass
                if self.proc.poll() is not None:
                    raise ViewerUnavailable("viewer", self.url, self._exit_reason()) from None
            msg = str(e).strip().splitlines()[0][:160] if str(e).strip() else type(e).__name__
            raise ViewerUnavailable("viewer", self.url, f"failed: {msg}") from None

    def _exit_reason(self) -> str:
        text = ""
        if self._log is not None:
            self._log.flush()
            self._log.seek(0)
            text = self._log.read().decode("utf-8", "replace")
        lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
        hint = ""
        if "render context" in text or "graphics adapter" in text.lower() or \
                self.proc.returncode == 102:
            hint = "; no renderer: install a Vulkan driver (Debian/Ubuntu: apt-get install " \
                   "mesa-vulkan-drivers)"
        key = [ln for ln in lines if "panicked" in ln or "error" in ln.lower()]
        msg = (key[0] if key else lines[-1])[:160] if lines else "no output"
        return f"exited at start with status {self.proc.returncode} ({msg}){hint}"

    def close(self):
        """Kill the viewer this object started (if any) and remove its private directories."""
        self.client = None
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:  # pragma: no cover - kill is not refused
                pass
            self.proc = None
        if self._log is not None:
            self._log.close()
            self._log = None
        if self._home is not None:
            shutil.rmtree(self._home, ignore_errors=True)
            self._home = None

    # -- driving -----------------------------------------------------------
    def open(self, path):
        """Open ``path``, wait for it to load, show it with its own stored layout.

        Returns
        -------
        rerun.experimental.ViewerState
        """
        path = os.path.abspath(os.fspath(path))
        c = self.client
        self._call(c.open, path)
        deadline = time.perf_counter() + self.timeout
        while True:
            st = self._call(c.get_state)
            rec = [r for r in st.recordings if r.store_id == st.active_recording]
            if not st.loading and rec and rec[0].timelines:
                break
            if time.perf_counter() > deadline:
                raise ViewerUnavailable("file", path, f"did not load within {self.timeout:g} s")
            time.sleep(0.1)
        # Files opened through the viewer's catalog share one blueprint slot: ask for
        # the file's own (default) layout, then wait until its views are up.
        self._call(c.run_command, "recording.reset_blueprint_to_default")
        want = self._stored_view_names(path)
        while True:
            st = self._call(c.get_state)
            names = sorted(v.name for v in st.views)
            if want is None or names == want:
                return st
            if time.perf_counter() > deadline:
                raise ViewerUnavailable("file", path, f"its layout did not show within "
                                        f"{self.timeout:g} s (views {names})")
            time.sleep(0.1)

    @staticmethod
    def _stored_view_names(path):
        """Sorted names of the views in the file's stored blueprint (None if it has none)."""
        import warnings

        from rerun.chunk import RrdReader
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = RrdReader(path)
            bps = r.blueprints()
            if not bps:
                return None
            names = []
            for ch in r.store(store=bps[-1]).stream():
                rb = ch.to_record_batch()
                if "ViewBlueprint:display_name" in rb.schema.names:
                    names += [v[0] for v in rb.column("ViewBlueprint:display_name").to_pylist()
                              if v]
        return sorted(names) or None

    def views(self, view_class: str = None):
        """The views on screen (``view_class`` e.g. ``"3D"``, ``"TimeSeries"``)."""
        vs = self._call(self.client.get_state).views
        return [v for v in vs if view_class is None or v.view_class == view_class]

    def show_view(self, view_id) -> bool:
        """Put view ``view_id`` on screen: make it the active tab of every ``Tabs``
        container it is in (directly or through nested containers).

        The viewer paints only the active tab of a ``Tabs`` container; a view in
        another tab has no picture and ``take_screenshot`` of it fails with "View ...
        not found".  multifric files of four or more runs written before the layout
        put every 3-D view on screen (``reproduce --out``'s ``sphere.rrd``, ``compare
        --rrd`` of four laws that all ran) hold their 3-D views in tabs.  The change is
        made to the viewer's copy of the layout (``set_blueprint``), not to the file.

        Returns
        -------
        bool
            Whether the layout had to be changed.
        """
        bp = self._call(self.client.get_blueprint, of="recording").blueprint
        target = f"/view/{view_id}"
        boxes = {k: e["ContainerBlueprint"] for k, e in bp.items()
                 if isinstance(e, dict) and isinstance(e.get("ContainerBlueprint"), dict)}

        def holds(path, seen=()):
            if path == target:
                return True
            box = boxes.get(path)
            if box is None or path in seen:
                return False
            return any(holds(c, seen + (path,)) for c in box.get("contents") or ())
        changed = False
        for box in boxes.values():
            if box.get("container_kind") != "Tabs":
                continue
            for child in box.get("contents") or ():
                if holds(child) and box.get("active_tab") != child:
                    box["active_tab"] = child
                    changed = True
        if changed:
            self._call(self.client.set_blueprint, bp, of="recording")
        return changed

    def set_time(self, t: float, timeline: str = None):
        """Move the time cursor to ``t`` s on ``timeline`` (default ``sim_time``), paused."""
        from .recording import TIMELINE
        self._call(self.client.set_time, timeline or TIMELINE, duration=float(t),
                   play_state="paused")

    def shot(self, view_id=None, max_size: int = None, settle: int = 4) -> bytes:
        """A PNG of one view (``view_id``) or of the whole viewer.

        Shots are repeated until two in a row are byte-identical (at most
        ``settle`` extra), so a picture is not taken while data is still
        arriving or a notification is fading.
        """
        png = self._call(self.client.take_screenshot, view_id, max_size=max_size)
        for _ in range(settle):
            again = self._call(self.client.take_screenshot, view_id, max_size=max_size)
            if again == png:
                break
            png = again
        return png


def _fmt_t(t: float) -> str:
    s = f"{t:g}"
    return s.replace("-", "m")


def _slug(name: str) -> str:
    keep = [ch if ch.isalnum() else "-" for ch in name.lower()]
    return "-".join(p for p in "".join(keep).split("-") if p)


def snapshot(path, times, out, max_size: int = None, size=WINDOW_SIZE,
             timeout: float = DEFAULT_TIMEOUT, url: str = None, progress=None):
    """Write PNGs of the 3-D view(s) and of the whole viewer at ``times``.

    Parameters
    ----------
    path : str or path
        A ``.rrd`` recording (checked and its time range read before any
        viewer starts).
    times : sequence of float
        Times on ``sim_time``, s, inside the recording.
    out : str or path
        Output directory (created with the first picture; checked before any viewer
        starts, :func:`multifric.io.check_output_dir`).  Files ``<stem>_3d_t<t>.png`` (one per
        3-D view; ``<stem>_3d-<view>_t<t>.png`` when there are several) and
        ``<stem>_viewer_t<t>.png``, each written atomically.
    max_size : int, optional
        Longest side of each picture, pixels (scaled down; default full size).
    size : (int, int)
        Viewer window size, logical points.
    timeout : float
        Seconds for the viewer to start and the file to load.
    url : str, optional
        Use this running viewer instead of starting one (its form checked first,
        :func:`check_viewer_url`).
    progress : callable(str), optional
        Called with one line per file written.

    Returns
    -------
    dict
        ``files`` (paths written), ``reports`` (visualizer warnings/errors,
        ``(view, severity, summary)``), ``start_s``, ``open_s``, ``shot_s``
        (per picture), ``wall_s``.
    """
    from .io import atomic_path
    t_start = time.perf_counter()
    t_range = recording_time_range(path)
    times = [float(t) for t in times]
    parse_times(",".join(repr(t) for t in times), t_range)
    if max_size is not None and not (isinstance(max_size, int) and max_size > 0):
        raise ParameterError("max_size", max_size, "must be a whole number of pixels > 0")
    # named as the CLI's options (as parse_times names --at): multifric snapshot's checks
    from .io import check_output_dir
    check_output_dir(out, "--out")
    if url is not None:
        url = check_viewer_url(url, "--viewer")
    stem = os.path.splitext(os.path.basename(os.fspath(path)))[0]
    files, shot_s, reports = [], [], []

    def write(name, png):
        p = os.path.join(out, name)
        with atomic_path(p) as tmp:
            with open(tmp, "wb") as f:
                f.write(png)
        files.append(p)
        if progress:
            progress(f"wrote {p}")

    with HeadlessViewer(size=size, timeout=timeout, url=url) as v:
        t1 = time.perf_counter()
        v.open(path)
        open_s = time.perf_counter() - t1
        views3d = v.views("3D")
        for t in times:
            v.set_time(t)
            for view in views3d:
                v.show_view(view.view_id)  # a 3-D view in a tab: made the active one
                t2 = time.perf_counter()
                png = v.shot(view.view_id, max_size=max_size)
                shot_s.append(time.perf_counter() - t2)
                tag = "3d" if len(views3d) == 1 else f"3d-{_slug(view.name)}"
                write(f"{stem}_{tag}_t{_fmt_t(t)}.png", png)
            t2 = time.perf_counter()
            png = v.shot(None, max_size=max_size)
            shot_s.append(time.perf_counter() - t2)
            write(f"{stem}_viewer_t{_fmt_t(t)}.png", png)
        for view in v.views():
            for r in view.reports:
                reports.append((view.name, r.severity, r.summary))
        start_s = v.start_s
    return {"files": files, "reports": reports, "start_s": start_s, "open_s": open_s,
            "shot_s": shot_s, "wall_s": time.perf_counter() - t_start}
