"""The ``multifric`` command line.

Sub-commands are registered in :data:`COMMANDS` (name -> (add_arguments,
handler)); each handler takes the parsed arguments and returns an exit code.
Every :class:`~multifric.errors.ParameterError` becomes a one-line message
on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import re
import sys
import time

from .errors import MultifricError, ParameterError

__all__ = ["main", "COMMANDS"]


class ArgumentParser(argparse.ArgumentParser):
    """argparse with the project's error rules: every usage error is one line on
    stderr and exit status 2 (never the usage block), and negative numbers in
    any notation (``-1e-3``, ``-.5``, ``-2``) are values, not option names, so
    ``--eps-v -1e-3`` reaches the parameter checks and their one-line rule."""

    # a number, optionally signed exponent; or -inf / -nan (then rejected by the checks)
    _NEG = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.I)

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = self._NEG

    def error(self, message):
        msg = " ".join(str(message).split())
        self.exit(2, f"{self.prog}: error: {msg} (see {self.prog} --help)\n")


def _float(s):
    try:
        return float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {s!r}") from None


def parse_sets(items) -> dict:
    """``["NAME=VALUE", ...]`` -> dict; raises ParameterError on a malformed item."""
    out = {}
    for it in items or ():
        if "=" not in it:
            raise ParameterError("--set", it, "must be NAME=VALUE")
        k, v = it.split("=", 1)
        k = k.strip()
        if k in out:
            raise ParameterError("--set", it, f"sets {k} a second time (first {k}={out[k]:g})")
        try:
            out[k] = float(v)
        except ValueError:
            raise ParameterError(k, v, "must be a number") from None
    return out


def add_scene_args(p, laws=True, eps_v_many=False, tol=1e-10, project=True):
    """Options shared by commands that build a scene (run, compare)."""
    from .laws import REGISTRY
    p.add_argument("scene", help="a scene of `multifric list`: the paper's (rattleback, "
                   "sleeping-top, sphere, ...) or the contact engine's (stool, ladder, ...)")
    if laws:
        # no argparse ``choices``: an unknown name becomes the one-line
        # ParameterError of scenes.make_law, which lists the valid names
        p.add_argument("--law", default=None,
                       help=f"friction law: {' | '.join(sorted(REGISTRY))} (default: two-phase)")
    if eps_v_many:
        p.add_argument("--eps-v", type=_float, nargs="+", default=None, metavar="X",
                       help="eps_v values, m/s, for two-phase/continuous laws given without one "
                            "(one run each; default: the scene's for two-phase, 1e-3 for "
                            "continuous)")
    else:
        p.add_argument("--eps-v", type=_float, default=None, help="eps_v, m/s (eq. 5)")
    p.add_argument("--mu-s", type=_float, default=None, help="static coefficient mu_s")
    p.add_argument("--mu-k", type=_float, default=None, help="kinetic coefficient mu_k")
    p.add_argument("--eps1", type=_float, default=None, help="classical law eps1, m/s")
    p.add_argument("--eps2", type=_float, default=None, help="classical law eps2, m/s")
    p.add_argument("--t-end", type=_float, default=None, help="final time, s (default: the paper's)")
    p.add_argument("--rtol", type=_float, default=tol,
                   help=f"solver relative tolerance (default {tol:g})")
    p.add_argument("--atol", type=_float, default=tol,
                   help=f"solver absolute tolerance, in each state's units (default {tol:g})")
    p.add_argument("--method", default="auto",
                   help="DOP853c Radau5c LSODAc DOP853 RK45 RK23 LSODA Radau BDF ... auto")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override a scene parameter by the paper's symbol (repeatable)")
    if project:
        p.add_argument("--project", action="store_true",
                       help="project an initial state that violates the contact constraints "
                            "onto them instead of stopping with an error (simulate(project=True))")


def _option_into(ov, args, opt):
    """``--opt`` into the overrides ``ov`` (from ``--set``), refusing the same symbol twice."""
    v = getattr(args, opt, None)
    if v is not None:
        if opt in ov:
            raise ParameterError(f"--{opt.replace('_', '-')}", v, f"conflicts with --set "
                                 f"{opt}={ov[opt]:g} (give it once)")
        ov[opt] = v


def scene_overrides(args) -> dict:
    ov = parse_sets(args.set)
    for opt in ("eps_v", "mu_s", "mu_k", "eps1", "eps2"):
        _option_into(ov, args, opt)
    return ov


# ---- list ---------------------------------------------------------------
def _list_args(p):
    pass


def _list(args) -> int:
    from .laws import REGISTRY
    from .scenes import SCENES, describe
    for name in SCENES:
        print(describe(name))
        print()
    from .contact.scenes import SCENES as CONTACT_SCENES, describe as contact_describe
    for name in CONTACT_SCENES:   # issue 9: scenes of the general contact engine
        print(contact_describe(name))
        print()
    print("laws: " + ", ".join(f"{k} ({v.__name__})" for k, v in REGISTRY.items()))
    return 0


# ---- run ----------------------------------------------------------------
def _run_args(p):
    add_scene_args(p)
    p.add_argument("--switch-step", type=_float, default=None, metavar="H",
                   help="classical law: test phase switches only every H s (Ref. 6's policy, "
                        "switch_at='steps') instead of at located events")
    p.add_argument("--json", metavar="FILE", help="write the run's summary as JSON (missing "
                   "folders on the path are created)")
    p.add_argument("--rrd", metavar="FILE", help="write a rerun recording (.rrd, 240 Hz, at "
                   "most 1,000,000 samples; missing folders are created)")
    p.add_argument("--progress", action="store_true", help="progress lines on stderr")
    p.add_argument("--impact", default=None, metavar="SPEC",   # issue 10: contact scenes
                   help="contact scenes: impact law, e.g. newton:0.5, superball:1,1, inelastic")


def _run(args) -> int:
    from .integrator import simulate
    from .scenes import SCENES, build
    if args.scene not in SCENES:   # the contact engine is imported only for its scenes
        from .contact.scenes import SCENES as CONTACT_SCENES
        if args.scene in CONTACT_SCENES:   # issue 9: the general contact engine
            return _run_contact(args)
    if getattr(args, "impact", None) is not None:
        raise ParameterError("--impact", args.impact, f"is for contact scenes only (the paper's "
                             f"scene {args.scene!r} has no impacts)")
    if args.scene not in SCENES:
        raise ParameterError("scene", args.scene,
                             f"must be one of {', '.join(list(SCENES) + list(CONTACT_SCENES))}")
    _check_law_options(args, args.law or SCENES[args.scene].default_law)
    opts = None
    if args.switch_step is not None:
        opts = {"switch_at": "steps", "switch_step": args.switch_step}
    sc = build(args.scene, law=args.law, law_options=opts, **scene_overrides(args))
    t_end = args.t_end if args.t_end is not None else SCENES[args.scene].t_end
    res = simulate(sc, t_end, rtol=args.rtol, atol=args.atol, method=args.method,
                   progress=args.progress or sys.stderr.isatty(), record=args.rrd,
                   project=getattr(args, "project", False))
    print(res.report())
    if args.json:
        res.to_json(args.json)
        print(f"wrote {args.json}")
    if args.rrd:
        print(f"wrote {args.rrd}")
    return 0 if res.status == "completed" else 1


def _law_list(spec, default):
    """``--laws A,B,...`` as a list (``default`` when the option is not given); an empty
    list or an empty item is refused (``--laws ""`` ran the default laws)."""
    if spec is None:
        return list(default)
    laws = [x.strip() for x in spec.split(",")]
    if not all(laws):
        raise ParameterError("--laws", spec, "must name one or more laws, comma-separated "
                             f"(e.g. {','.join(default)})")
    return laws


def _check_law_options(args, law_name):
    """A law option (``--eps-v``, ``--eps1``, ``--eps2``, ``--switch-step``) the chosen law
    does not take is refused, naming the option: it would change nothing (``--law rolling
    --eps-v 1e-3`` ran the rolling law as if it were not given).  ``--set`` still sets a
    scene parameter whatever the law."""
    import inspect
    from .scenes import LAWS
    if law_name not in LAWS:
        return                          # build names the unknown law
    takes = inspect.signature(LAWS[law_name].__init__).parameters
    for opt in ("eps_v", "eps1", "eps2", "switch_step"):
        v = getattr(args, opt, None)
        if v is not None and opt not in takes:
            users = [n for n, c in LAWS.items() if opt in inspect.signature(c.__init__).parameters]
            raise ParameterError(f"--{opt.replace('_', '-')}", v,
                                 f"is not a parameter of the {law_name} law (used by "
                                 f"--law {' or '.join(users)})")


def _contact_overrides(args) -> dict:
    """A contact scene's parameter overrides from ``--set``, ``--mu-s``, ``--mu-k``,
    after checking ``--method`` (the command line runs contact scenes with DOP853, their
    default and the method every quoted figure uses; ``multifric.contact.simulate(...,
    method=...)`` takes scipy's others)."""
    if args.method not in ("auto", "DOP853"):
        raise ParameterError("--method", args.method,
                             f"contact scene {args.scene!r} runs with DOP853 on the command "
                             "line (multifric.contact.simulate takes method=)")
    ov = parse_sets(args.set)
    for opt in ("mu_s", "mu_k"):
        _option_into(ov, args, opt)
    return ov


def _run_contact(args) -> int:
    """``run`` for a scene of the contact engine (multifric.contact, issue 9)."""
    import json as _json
    from .contact import simulate as csimulate
    from .contact.scenes import build as cbuild
    for opt, bad in (("law", args.law), ("switch_step", args.switch_step),
                     ("eps_v", args.eps_v), ("eps1", args.eps1), ("eps2", args.eps2)):
        if bad is not None:
            raise ParameterError(f"--{opt.replace('_', '-')}", bad,
                                 f"is not supported by contact scene {args.scene!r} "
                                 f"(exact Coulomb per contact; use --set)")
    ov = _contact_overrides(args)
    sc = cbuild(args.scene, **ov)
    if getattr(args, "impact", None) is not None and getattr(sc, "impact_law", None) is not None:
        raise ParameterError("--impact", args.impact, f"scene {args.scene!r} sets its impact law "
                             f"from its parameters (its closed form uses them): use --set e_n=...")
    t_end = args.t_end if args.t_end is not None else sc.t_end
    if args.rrd:    # before the run: the recording's size is known now
        from .io import check_record_rate
        check_record_rate(240.0, t_end, t_name="--t-end")
    res = csimulate(sc, t_end, rtol=args.rtol, atol=args.atol,
                    impact_law=getattr(args, "impact", None),   # issue 10: --impact SPEC
                    progress=bool(getattr(args, "progress", False)))
    print(res.report())
    out = sc.outputs(res)
    for k, v in out.items():
        print(f"  {k}: {v:.12g}" if isinstance(v, float) else f"  {k}: {v}")
    if args.json:
        summ = res.summary()
        summ["outputs"] = {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in out.items()}
        from .io import atomic_write_text
        atomic_write_text(args.json, _json.dumps(summ, indent=1, default=float) + "\n")
        print(f"wrote {args.json}")
    if args.rrd:   # issue 9: planes, contact points and forces, impulses (contact/recording.py)
        from .contact.recording import record_contact
        record_contact(res, args.rrd)
        print(f"wrote {args.rrd}")
    return 0 if res.status == "completed" else 1


# ---- reproduce ----------------------------------------------------------
def _reproduce_args(p):
    p.add_argument("which", nargs="?", default="all", choices=["table1", "table2", "table3", "all"])
    p.add_argument("--out", metavar="DIR", default=None, help="write tables (and figures) here")
    p.add_argument("--no-figures", action="store_true", help="tables only")


def _reproduce(args) -> int:
    from .reproduce import TABLES, markdown, reproduce
    tables = list(TABLES) if args.which == "all" else [args.which]
    if args.out and not args.no_figures:
        import importlib.util
        if importlib.util.find_spec("matplotlib") is None:   # before any table is written
            raise ParameterError("--out", args.out, "writes the paper's figures too, which "
                                 "need matplotlib: pip install 'multifric[figures]', or add "
                                 "--no-figures for the tables alone")
    t0 = time.perf_counter()

    def prog(rec):
        print(f"  {rec['table']} {rec['row']:<12} ours {rec['ours']:.6g}  paper {rec['paper']:g}  "
              f"nfev {rec['nfev']:,}  wall {rec['wall_s']:.3f} s", file=sys.stderr, flush=True)

    results = reproduce(tables, out=args.out, progress=prog)
    for tb in tables:
        print(markdown(tb, results[tb]))
    print(f"total wall time {time.perf_counter() - t0:.1f} s")
    if args.out and not args.no_figures:
        try:
            from .figures import write_figures
        except ImportError:
            write_figures = None
        if write_figures is not None:
            from .figures import TABLE_SCENES
            for path in write_figures(args.out, scenes=[TABLE_SCENES[tb] for tb in tables]):
                print(f"wrote {path}")
    if args.out:
        print(f"wrote tables under {args.out}/")
    return 0


# ---- view ---------------------------------------------------------------
def _view_args(p):
    p.add_argument("file",
                   help="a .rrd recording (from run --rrd, compare --rrd or reproduce --out)")
    p.add_argument("--web", action="store_true",
                   help="open rerun's web viewer instead of the native one")
    p.add_argument("--dry-run", action="store_true",
                   help="print the viewer command, do not start it")


def _view(args) -> int:
    import os
    import shutil
    import subprocess

    from .snapshot import recording_time_range
    t0, t1 = recording_time_range(args.file)  # missing or corrupt file: one line, exit 2
    cmd = ["rerun", args.file] + (["--web-viewer"] if args.web else [])
    shown = " ".join(cmd)
    exe = shutil.which("rerun")
    headless = (sys.platform.startswith("linux") and not args.web
                and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")))
    if exe is None or headless or args.dry_run:
        why = ("dry run" if args.dry_run else
               "rerun's viewer (the `rerun` command of rerun-sdk) is not on PATH" if exe is None else
               "no display here (DISPLAY / WAYLAND_DISPLAY unset)")
        mid = f"{0.5 * (t0 + t1):g}"
        print(f"multifric view: {why}. To look at the recording, run:\n\n    {shown}\n\n"
              f"on a machine with a display and rerun-sdk==0.41.0 installed "
              f"(pip install rerun-sdk==0.41.0), or `rerun {args.file} --web-viewer` for a "
              f"browser.  For pictures here (rendered headless, no display needed):\n\n"
              f"    multifric snapshot {args.file} --at {t0:g},{mid},{t1:g} --out snapshots\n")
        return 0 if args.dry_run else 1
    print(f"opening {args.file} with: {shown}")
    return subprocess.call([exe] + cmd[1:])


# ---- snapshot -----------------------------------------------------------
def _snapshot_args(p):
    from .snapshot import DEFAULT_TIMEOUT, WINDOW_SIZE
    p.add_argument("file", help="a .rrd recording (from run --rrd, compare --rrd or reproduce --out)")
    p.add_argument("--at", default=None, metavar="T[,T...]",
                   help="times on sim_time, s, inside the recording (default: start, middle, end)")
    p.add_argument("--out", metavar="DIR", default="snapshots",
                   help="output directory (default ./snapshots)")
    p.add_argument("--max-size", type=int, default=None, metavar="PX",
                   help="longest side of each picture, pixels (default: full size)")
    p.add_argument("--size", default=f"{WINDOW_SIZE[0]}x{WINDOW_SIZE[1]}", metavar="WxH",
                   help="viewer window size, logical points (default %(default)s)")
    p.add_argument("--timeout", type=_float, default=DEFAULT_TIMEOUT, metavar="S",
                   help="seconds for the viewer to start and the file to load "
                        "(default %(default)g; each later viewer call: rerun's 15 s, tried twice)")
    p.add_argument("--viewer", metavar="URL", default=None,
                   help="use this running viewer (rerun+http://HOST:PORT/proxy) instead of "
                        "starting one headless")


def _snapshot(args) -> int:
    from .snapshot import parse_times, recording_time_range, snapshot
    # every input is checked before a viewer starts
    t_range = recording_time_range(args.file)
    if args.at is None:
        t0, t1 = t_range
        times = [t0, 0.5 * (t0 + t1), t1]
    else:
        times = parse_times(args.at, t_range)
    try:
        w, h = (int(x) for x in args.size.lower().split("x"))
        if w < 64 or h < 64:
            raise ValueError
    except ValueError:
        raise ParameterError("--size", args.size, "must be WxH, whole points >= 64, "
                             "e.g. 1280x800") from None
    if args.max_size is not None and args.max_size < 1:
        raise ParameterError("--max-size", args.max_size, "must be >= 1 pixel")
    if not (args.timeout > 0 and args.timeout < float("inf")):
        raise ParameterError("--timeout", args.timeout, "must be a finite number of seconds > 0")
    rep = snapshot(args.file, times, args.out, max_size=args.max_size, size=(w, h),
                   timeout=args.timeout, url=args.viewer, progress=print)
    for view, sev, summary in rep["reports"]:
        print(f"viewer {sev} in view {view!r}: {summary}", file=sys.stderr)
    shots = rep["shot_s"]
    print(f"{len(rep['files'])} pictures in {rep['wall_s']:.1f} s (viewer start "
          f"{rep['start_s']:.1f} s, open {rep['open_s']:.1f} s, per picture "
          f"{min(shots):.2f}-{max(shots):.2f} s)")
    return 1 if any(sev == "error" for _, sev, _ in rep["reports"]) else 0


# ---- bench --------------------------------------------------------------
def _bench_args(p):
    p.add_argument("scenes", nargs="*", default=["rattleback", "sphere", "contacts"],
                   metavar="SCENE", help="rattleback, sphere and/or contacts (the contact "
                   "engine's cost tables; default all three)")
    p.add_argument("--quick", action="store_true", help="a short ladder (under a minute)")
    p.add_argument("--out", metavar="DIR", default=None, help="write bench.md/.json/.png here")
    p.add_argument("--repeats", type=int, default=3, help="timed runs per point (median)")


def _bench(args) -> int:
    from .bench import CONFIGS, CONTACTS, main_bench
    for s in args.scenes:
        if s not in CONFIGS and s != CONTACTS:
            raise ParameterError("scene", s, f"must be one of {', '.join(CONFIGS)}, {CONTACTS}")
    if args.repeats < 1:
        raise ParameterError("--repeats", args.repeats, "must be >= 1")
    main_bench(args.scenes, quick=args.quick, out=args.out, repeats=args.repeats)
    return 0


# ---- compare ------------------------------------------------------------
def _compare_args(p):
    add_scene_args(p, laws=False, eps_v_many=True, tol=1e-8, project=False)
    p.add_argument("--laws", default=None, metavar="SPEC[,SPEC...]",
                   help="comma-separated law specs NAME[:VALUE[:VALUE]][:KEY=VALUE], e.g. "
                        "classical,classical:1e-4,two-phase:1e-7,continuous:1e-3,rolling,"
                        "classical:switch_step=0.01 (default: classical,two-phase,continuous,"
                        "rolling)")
    p.add_argument("--reference", default=None,
                   help="two-phase:1e-9 | coulomb (exact, no eps) | closed-form (sphere) | "
                        "any law spec | none "
                        "(default: closed-form for the sphere, two-phase:1e-9 otherwise)")
    p.add_argument("--json", metavar="FILE", help="write the records as JSON")
    p.add_argument("--md", metavar="FILE", help="write the table as markdown")
    p.add_argument("--rrd", metavar="FILE", help="write one rerun recording of every run")


def _check_run_options(args):
    """The options every run of a command shares, checked before the first run (a bad
    value would otherwise be a "not run" row per law under an exit status 0)."""
    from .errors import check_positive, check_rtol
    if getattr(args, "t_end", None) is not None:
        check_positive("--t-end", args.t_end)
    check_rtol("--rtol", args.rtol)
    check_positive("--atol", args.atol)


def _compare(args) -> int:
    from .compare import DEFAULT_LAWS, compare, markdown, write
    from .contact.scenes import SCENES as CONTACT_SCENES
    _check_run_options(args)
    if args.scene in CONTACT_SCENES:   # issue 9: the contact engine's scenes
        return _compare_contact(args)
    from .compare import SCENES
    if args.scene not in SCENES:
        raise ParameterError("scene", args.scene, f"must be one of "
                             f"{', '.join(list(SCENES) + list(CONTACT_SCENES))}")
    ov = parse_sets(args.set)
    for opt in ("mu_s", "mu_k", "eps1", "eps2"):
        _option_into(ov, args, opt)
    laws = _law_list(args.laws, DEFAULT_LAWS)

    def prog(rec):
        cost = "" if rec["nfev"] is None else f"  nfev {rec['nfev']:,}  wall {rec['wall_s']:.3f} s"
        print(f"  {rec['label']:<40} {rec['status']}{cost}", file=sys.stderr, flush=True)

    results = {} if args.rrd else None
    if args.rrd and args.t_end is not None:     # before the runs (the scenes' own t_end: short)
        from .io import check_record_rate
        check_record_rate(240.0, args.t_end, t_name="--t-end")
    recs = compare(args.scene, laws=laws, eps_v=args.eps_v, reference=args.reference,
                   t_end=args.t_end, rtol=args.rtol, atol=args.atol, method=args.method,
                   progress=prog, results=results, **ov)
    print(markdown(recs))
    for path in write(recs, json_path=args.json, md_path=args.md):
        print(f"wrote {path}")
    if args.rrd:
        from .recording import record_results
        record_results(results, args.rrd)
        print(f"wrote {args.rrd}")
    failed = [r for r in recs if r["status"] not in ("completed", "exact", "not run")]
    return 1 if failed else 0


def _compare_contact(args) -> int:
    """``compare`` for a contact scene: one law for every pair per run (contact/compare.py)."""
    from .contact.compare import DEFAULT_LAWS, compare_contact, markdown, write
    for opt in ("eps1", "eps2"):
        if getattr(args, opt) is not None:
            raise ParameterError(f"--{opt}", getattr(args, opt),
                                 f"is not a parameter of contact scene {args.scene!r}")
    if args.reference not in (None, "none"):
        raise ParameterError("--reference", args.reference,
                             f"contact scene {args.scene!r} compares with its own closed form "
                             f"(its outputs); use --reference none or leave it out")
    ov = _contact_overrides(args)
    laws = _law_list(args.laws, DEFAULT_LAWS)

    def prog(rec):
        print(f"  {rec['law']:<24} {rec['status']}  nfev {rec['nfev']:,}  wall "
              f"{rec['wall_s']:.3f} s", file=sys.stderr, flush=True)

    results = {} if args.rrd else None
    if args.rrd and args.t_end is not None:
        from .io import check_record_rate
        check_record_rate(240.0, args.t_end, t_name="--t-end")
    recs = compare_contact(args.scene, laws=laws, eps_v=args.eps_v, t_end=args.t_end,
                           rtol=args.rtol, atol=args.atol, overrides=ov, progress=prog,
                           results=results)
    print(markdown(recs))
    for path in write(recs, json_path=args.json, md_path=args.md):
        print(f"wrote {path}")
    if args.rrd:
        from .contact.recording import record_contact_results
        record_contact_results(results, args.rrd)
        print(f"wrote {args.rrd}")
    return 0 if all(r["status"] == "completed" for r in recs) else 1


# ---- sweep --------------------------------------------------------------
def _sweep_args(p):
    p.add_argument("scene", help="rattleback | sleeping-top | sphere")
    p.add_argument("--grid", action="append", default=[], metavar="NAME=LO:HI:N",
                   help="a swept parameter by the paper's symbol (or t_end, rtol, atol): "
                        "N evenly spaced values LO..HI, or NAME=V1,V2,...; repeat for a product")
    p.add_argument("--samples", metavar="FILE", default=None,
                   help="a table of runs instead of --grid: a CSV file with a header row of "
                        "parameter names (or .parquet), one row per run")
    p.add_argument("--lhs", metavar="NAME=LO:HI", action="append", default=[],
                   help="a seeded Latin hypercube instead of --grid (repeat per parameter; "
                        "with --n and --seed)")
    p.add_argument("--n", type=int, default=None, help="Latin hypercube: number of runs")
    p.add_argument("--seed", type=int, default=0, help="Latin hypercube: seed (default 0)")
    p.add_argument("--law", default=None,
                   help="law spec as for compare: two-phase | continuous:1e-3 | classical:1e-4 "
                        "| rolling ... (default: the scene's, two-phase)")
    p.add_argument("--t-end", type=_float, default=None, help="final time, s (default: the paper's)")
    p.add_argument("--rtol", type=_float, default=1e-9, help="solver relative tolerance (default 1e-9)")
    p.add_argument("--atol", type=_float, default=1e-9, help="solver absolute tolerance (default 1e-9)")
    p.add_argument("--method", default="auto", help="solver (as for run; default auto)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a scene parameter held fixed for every run (repeatable)")
    p.add_argument("--outputs", default=None, metavar="NAME[,NAME...]",
                   help="output columns (default: all of the scene's and the standard ones)")
    p.add_argument("--out", default="sweep.parquet", metavar="FILE.parquet",
                   help="Parquet dataset directory, written as runs finish (default sweep.parquet)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the embedded local cluster (default: one per core)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="use a running Dask scheduler, tcp://HOST:PORT, instead of a local cluster")
    p.add_argument("--timeout", type=_float, default=10.0,
                   help="seconds to wait for --scheduler to answer (default 10)")
    p.add_argument("--batch-size", type=int, default=None, metavar="K",
                   help="runs per Dask task and part file (default: about 8 tasks per worker, "
                        "at most 64 runs, at most ~2000 tasks)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--resume", action="store_true",
                   help="--out holds a different sweep: keep its matching rows, run the rest")
    g.add_argument("--overwrite", action="store_true",
                   help="--out holds a different sweep: replace it")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="draw a heat map (two swept parameters) or a line (one) of --plot-output")
    p.add_argument("--plot-output", default=None, metavar="NAME",
                   help="column to plot (default: rattleback spin_sign_final, sphere "
                        "slip_duration, sleeping-top delta_final_deg)")
    p.add_argument("--plot-x", default=None, metavar="NAME",
                   help="swept parameter on the plot's x axis (default: the first that varies; "
                        "needed when more than two vary, the others are averaged over)")
    p.add_argument("--plot-y", default=None, metavar="NAME",
                   help="swept parameter on the plot's y axis (default: the second that varies)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _sweep_cmd(args) -> int:
    from .sweep import latin_hypercube, parse_range, read_samples, sweep
    kinds = sum(bool(x) for x in (args.grid, args.samples, args.lhs))
    if kinds != 1:
        raise ParameterError("--grid", " ".join(args.grid) or None,
                             "give exactly one of --grid, --samples and --lhs")
    grid = samples = None
    if args.grid:
        grid = {}
        for it in args.grid:
            if "=" not in it:
                raise ParameterError("--grid", it, "must be NAME=LO:HI:N or NAME=V1,V2,...")
            k, v = (s.strip() for s in it.split("=", 1))
            if k in grid:
                raise ParameterError("--grid", it, f"{k} is given twice")
            grid[k] = parse_range(k, v)
    elif args.samples:
        samples = read_samples(args.samples)
    else:
        if args.n is None:
            raise ParameterError("--n", None, "--lhs needs the number of runs --n")
        ranges = {}
        for it in args.lhs:
            if "=" not in it:
                raise ParameterError("--lhs", it, "must be NAME=LO:HI")
            k, v = (s.strip() for s in it.split("=", 1))
            ranges[k] = v
        samples = latin_hypercube(ranges, args.n, seed=args.seed)
    fixed = parse_sets(args.set)
    outputs = [s.strip() for s in args.outputs.split(",") if s.strip()] if args.outputs else None
    df = sweep(args.scene, grid=grid, samples=samples, law=args.law, t_end=args.t_end,
               outputs=outputs, out=args.out, scheduler=args.scheduler, workers=args.workers,
               rtol=args.rtol, atol=args.atol, method=args.method, fixed=fixed,
               batch_size=args.batch_size, resume=args.resume, overwrite=args.overwrite,
               progress=False if args.quiet else None, timeout=args.timeout,
               plot=args.plot, plot_output=args.plot_output, plot_x=args.plot_x,
               plot_y=args.plot_y)
    a = df.attrs
    n_bad = int((df["status"] != "completed").sum()) if len(df) else 0
    print(f"{len(df)} runs: {a['computed']} computed, {a['reused']} reused from {args.out}, "
          f"{n_bad} not completed, {a['lost']} lost; {a['elapsed_s']:.1f} s"
          + (f" on {a['n_workers']} worker(s), {a['batch_size']} run(s) per task"
             if a["computed"] else ""))
    if n_bad:
        for st, n in df.loc[df["status"] != "completed", "status"].value_counts().items():
            print(f"  {st}: {n}")
    print(f"wrote {args.out}")
    if a.get("plot"):
        print(f"wrote {a['plot']}")
    return 0 if a["complete"] else 1


#: name -> (add_arguments(parser), handler(args) -> int, help)
COMMANDS = {
    "list": (_list_args, _list, "the built-in scenes with their parameters, values and units"),
    "run": (_run_args, _run, "simulate one scene and print a summary"),
    "reproduce": (_reproduce_args, _reproduce, "the paper's Tables 1-3, ours beside theirs"),
    "view": (_view_args, _view, "open a .rrd recording in rerun's viewer (or say what to run)"),
    "snapshot": (_snapshot_args, _snapshot, "PNGs of a .rrd recording at given times, rendered headless by rerun's viewer"),
    "bench": (_bench_args, _bench, "speed against error: solvers x tolerances vs a tight reference"),
    "compare": (_compare_args, _compare, "friction laws side by side on one scene: outputs, error vs a reference, cost"),
    "sweep": (_sweep_args, _sweep_cmd, "a parameter sweep on Dask (local cores or a cluster) into a Parquet dataset"),
}


#: each command's output options: files, and directories (checked by main before the
#: command starts, so that no run ends in a traceback about a path after its work;
#: snapshot and sweep check theirs in their own modules)
OUTPUT_FILES = {"run": ("json", "rrd"), "compare": ("json", "md", "rrd")}
OUTPUT_DIRS = {"reproduce": ("out",), "bench": ("out",)}


def _check_outputs(args):
    """Raise ParameterError (one line) for an output path that cannot be written."""
    from .io import check_output_dir, check_output_file
    for opt in OUTPUT_FILES.get(args.cmd, ()):
        v = getattr(args, opt, None)
        if v is not None:
            check_output_file(v, f"--{opt}", suffix=".rrd" if opt == "rrd" else None)
    for opt in OUTPUT_DIRS.get(args.cmd, ()):
        v = getattr(args, opt, None)
        if v is not None:
            check_output_dir(v, f"--{opt}")


def build_parser():
    ap = ArgumentParser(
        prog="multifric",
        description="Rigid bodies on rough planes under Coulomb friction (Mitiguy & Banerjee 1999).")
    sub = ap.add_subparsers(dest="cmd", required=True)
    ap.commands = {}
    for name, (add, _, hlp) in COMMANDS.items():
        p = sub.add_parser(name, help=hlp, description=hlp)
        add(p)
        ap.commands[name] = p
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args, extra = ap.parse_known_args(argv)
    if extra:   # named by the command they were given to, with its --help
        ap.commands[args.cmd].error(f"unrecognized arguments: {' '.join(extra)}")
    handler = COMMANDS[args.cmd][1]
    try:
        _check_outputs(args)
        return handler(args)
    except ParameterError as e:
        print(f"multifric: error: {e}", file=sys.stderr)
        return 2
    except MultifricError as e:
        print(f"multifric: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("multifric: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
