"""The ``multifric`` command line.

Sub-commands are registered in :data:`COMMANDS` (name -> (add_arguments,
handler)); each handler takes the parsed arguments and returns an exit code.
Every :class:`~multifric.errors.ParameterError` becomes a one-line message
on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
import time

from .errors import MultifricError, ParameterError

__all__ = ["main", "COMMANDS"]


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
        try:
            out[k] = float(v)
        except ValueError:
            raise ParameterError(k, v, "must be a number") from None
    return out


def add_scene_args(p, laws=True, eps_v_many=False, tol=1e-10, project=True):
    """Options shared by commands that build a scene (run, compare)."""
    from .laws import REGISTRY
    p.add_argument("scene", help="rattleback | sleeping-top | sphere")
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


def scene_overrides(args) -> dict:
    ov = parse_sets(args.set)
    for opt, sym in (("eps_v", "eps_v"), ("mu_s", "mu_s"), ("mu_k", "mu_k"), ("eps1", "eps1"),
                     ("eps2", "eps2")):
        v = getattr(args, opt, None)
        if v is not None:
            ov[sym] = v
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
    p.add_argument("--json", metavar="FILE", help="write the run's summary as JSON")
    p.add_argument("--rrd", metavar="FILE", help="write a rerun recording (.rrd)")
    p.add_argument("--progress", action="store_true", help="progress lines on stderr")
    p.add_argument("--impact", default=None, metavar="SPEC",   # issue 10: contact scenes
                   help="contact scenes: impact law, e.g. newton:0.5, superball:1,1, inelastic")


def _run(args) -> int:
    from .integrator import simulate
    from .scenes import SCENES, build
    from .contact.scenes import SCENES as CONTACT_SCENES
    if args.scene in CONTACT_SCENES:   # issue 9: the general contact engine
        return _run_contact(args)
    if getattr(args, "impact", None) is not None:
        raise ParameterError("--impact", args.impact, f"is for contact scenes only (the paper's "
                             f"scene {args.scene!r} has no impacts)")
    if args.scene not in SCENES:
        raise ParameterError("scene", args.scene,
                             f"must be one of {', '.join(list(SCENES) + list(CONTACT_SCENES))}")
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


def _run_contact(args) -> int:
    """``run`` for a scene of the contact engine (multifric.contact, issue 9)."""
    import json as _json
    from .contact import simulate as csimulate
    from .contact.scenes import build as cbuild
    for opt, bad in (("law", args.law), ("rrd", args.rrd), ("switch_step", args.switch_step),
                     ("eps_v", args.eps_v), ("eps1", args.eps1), ("eps2", args.eps2)):
        if bad is not None:
            raise ParameterError(f"--{opt.replace('_', '-')}", bad,
                                 f"is not supported by contact scene {args.scene!r} "
                                 f"(exact Coulomb per contact; use --set)")
    if args.method not in ("auto", "DOP853"):
        raise ParameterError("--method", args.method,
                             f"contact scene {args.scene!r} integrates with DOP853 only")
    ov = parse_sets(args.set)
    for opt in ("mu_s", "mu_k"):
        if getattr(args, opt) is not None:
            ov[opt] = getattr(args, opt)
    sc = cbuild(args.scene, **ov)
    if getattr(args, "impact", None) is not None and getattr(sc, "impact_law", None) is not None:
        raise ParameterError("--impact", args.impact, f"scene {args.scene!r} sets its impact law "
                             f"from its parameters (its closed form uses them): use --set e_n=...")
    t_end = args.t_end if args.t_end is not None else sc.t_end
    res = csimulate(sc, t_end, rtol=args.rtol, atol=args.atol,
                    impact_law=getattr(args, "impact", None))   # issue 10: --impact SPEC
    print(res.report())
    out = sc.outputs(res)
    for k, v in out.items():
        print(f"  {k}: {v:.12g}" if isinstance(v, float) else f"  {k}: {v}")
    if args.json:
        summ = res.summary()
        summ["outputs"] = {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in out.items()}
        with open(args.json, "w") as f:
            _json.dump(summ, f, indent=1, default=float)
        print(f"wrote {args.json}")
    return 0 if res.status == "completed" else 1


# ---- reproduce ----------------------------------------------------------
def _reproduce_args(p):
    p.add_argument("which", nargs="?", default="all", choices=["table1", "table2", "table3", "all"])
    p.add_argument("--out", metavar="DIR", default=None, help="write tables (and figures) here")
    p.add_argument("--no-figures", action="store_true", help="tables only")


def _reproduce(args) -> int:
    from .reproduce import TABLES, markdown, reproduce
    tables = list(TABLES) if args.which == "all" else [args.which]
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
            for path in write_figures(args.out):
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
    if not os.path.isfile(args.file):
        raise ParameterError("file", args.file, "does not exist or is not a file")
    cmd = ["rerun", args.file] + (["--web-viewer"] if args.web else [])
    shown = " ".join(cmd)
    exe = shutil.which("rerun")
    headless = (sys.platform.startswith("linux") and not args.web
                and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")))
    if exe is None or headless or args.dry_run:
        why = ("dry run" if args.dry_run else
               "rerun's viewer (the `rerun` command of rerun-sdk) is not on PATH" if exe is None else
               "no display here (DISPLAY / WAYLAND_DISPLAY unset)")
        print(f"multifric view: {why}. To look at the recording, run:\n\n    {shown}\n\n"
              f"on a machine with a display and rerun-sdk==0.41.0 installed "
              f"(pip install rerun-sdk==0.41.0), or `rerun {args.file} --web-viewer` for a browser.")
        return 0 if args.dry_run else 1
    print(f"opening {args.file} with: {shown}")
    return subprocess.call([exe] + cmd[1:])


# ---- bench --------------------------------------------------------------
def _bench_args(p):
    p.add_argument("scenes", nargs="*", default=["rattleback", "sphere"], metavar="SCENE",
                   help="rattleback and/or sphere (default both)")
    p.add_argument("--quick", action="store_true", help="a short ladder (under a minute)")
    p.add_argument("--out", metavar="DIR", default=None, help="write bench.md/.json/.png here")
    p.add_argument("--repeats", type=int, default=3, help="timed runs per point (median)")


def _bench(args) -> int:
    from .bench import CONFIGS, main_bench
    for s in args.scenes:
        if s not in CONFIGS:
            raise ParameterError("scene", s, f"must be one of {', '.join(CONFIGS)}")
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
                   help="two-phase:1e-9 | closed-form (sphere) | any law spec | none "
                        "(default: closed-form for the sphere, two-phase:1e-9 otherwise)")
    p.add_argument("--json", metavar="FILE", help="write the records as JSON")
    p.add_argument("--md", metavar="FILE", help="write the table as markdown")
    p.add_argument("--rrd", metavar="FILE", help="write one rerun recording of every run")


def _compare(args) -> int:
    from .compare import DEFAULT_LAWS, compare, markdown, write
    ov = parse_sets(args.set)
    for opt in ("mu_s", "mu_k", "eps1", "eps2"):
        if getattr(args, opt) is not None:
            ov[opt] = getattr(args, opt)
    laws = args.laws.split(",") if args.laws else list(DEFAULT_LAWS)

    def prog(rec):
        cost = "" if rec["nfev"] is None else f"  nfev {rec['nfev']:,}  wall {rec['wall_s']:.3f} s"
        print(f"  {rec['label']:<40} {rec['status']}{cost}", file=sys.stderr, flush=True)

    results = {} if args.rrd else None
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


#: name -> (add_arguments(parser), handler(args) -> int, help)
COMMANDS = {
    "list": (_list_args, _list, "the built-in scenes with their parameters, values and units"),
    "run": (_run_args, _run, "simulate one scene and print a summary"),
    "reproduce": (_reproduce_args, _reproduce, "the paper's Tables 1-3, ours beside theirs"),
    "view": (_view_args, _view, "open a .rrd recording in rerun's viewer (or say what to run)"),
    "bench": (_bench_args, _bench, "speed against error: solvers x tolerances vs a tight reference"),
    "compare": (_compare_args, _compare, "friction laws side by side on one scene: outputs, error vs a reference, cost"),
}


def build_parser():
    ap = argparse.ArgumentParser(
        prog="multifric",
        description="Rigid bodies on rough planes under Coulomb friction (Mitiguy & Banerjee 1999).")
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name, (add, _, hlp) in COMMANDS.items():
        p = sub.add_parser(name, help=hlp, description=hlp)
        add(p)
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    handler = COMMANDS[args.cmd][1]
    try:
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
