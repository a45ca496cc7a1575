"""Closed body pairs' books: the capsule seam, the frozen draws, and random free-flight draws.

The numbers behind README's paragraphs on the held branch, ``bbseam`` and
``island._zero_slip`` (and the docstrings of tests/test_bodycontact_capsule_seam.py and
tests/test_bodycontact_stick_start.py), printed for the code on ``PYTHONPATH`` (run it
with another checkout's ``src`` to compare):

1. A ball (sphere, round ellipsoid, crossed capsule) sliding over a capsule's end cap
   (the seam test's scene): nfev, the largest |gap| while closed (m), the largest fall of
   E_diss (J; its range while closed: 0 exactly) and the lift-off ``cos(theta)`` against
   the particle-on-sphere closed form.
2. The three frozen draws of test_bodycontact_stick_start.py: status, nfev, the largest
   fall of E_diss relative to the energy scale, and the pair's slip / normal speed at the end.
3. ``N`` random draws of the free-flight property's strategy (Hypothesis ``seed``,
   generate phase only; tests/properties/test_ellipsoid_pair_properties.py, uniform-solid
   inertias): how many break an invariant (E_diss falling by more than 1e-10 of T, the
   drift, the status), and the wall time.
5. The three incline draws of tests/test_contacts_stick_at_rest.py: the slip at the stick
   and its largest value while rolling (m/s), E_diss's range while rolling (J), the centre
   against the rolling parabola (m).
6. Draw 36 of tests/test_bodycontact_rest_collapse.py (a heavy ball on a light ellipsoid):
   status, nfev, the ``rest`` events (v_sep, impulse), the least normal forces after them;
   then with ``island.REST_COLLAPSE`` off (300 events at most): the last approach speeds.
4. A short capsule sliding along a parallel longer one lying on the ground (a line
   contact: two contacts of a split capsule pair, README "Capsule pairs as features"):
   nfev and wall time for 2 ms, or "not done in 30 s" (14,768 RHS and 15.5 s as one
   contact, 9367452).

Run:  python benchmarks/closed_pair_books.py [N=400] [--seed 0] [--only 1,2,3,4,5,6]
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "tests" / "properties")]

import multifric as mf  # noqa: E402
from multifric.contact.bodycontact import group_of, pair_gap  # noqa: E402
from multifric.contact.world import BODY_STATES  # noqa: E402

import test_bodycontact_capsule_seam as seam  # noqa: E402
import test_bodycontact_stick_start as frozen  # noqa: E402
import test_ellipsoid_pair_properties as prop  # noqa: E402
import test_bodycontact_rest_collapse as heavy  # noqa: E402
import test_contacts_stick_at_rest as incline  # noqa: E402


def _fall(res, relative=False):
    d = float(np.min(np.diff(res.E_diss))) if len(res.E_diss) > 1 else 0.0
    return d / float(np.max(np.abs(res.E) + res.E_diss)) if relative else d


def end_cap():
    print("1. ball over a capsule's end cap (frictionless, B sticking on the ground)")
    exact = (2.0 + seam.V0**2 / (seam.G * (seam.R_A + seam.R_B))) / 3.0
    for kind in ("sphere", "ellipsoid", "capsule"):
        sc = seam._scene(kind)
        t0 = time.perf_counter()
        res = mf.contact.simulate(sc, 0.25)
        wall = time.perf_counter() - t0
        pair = sc.body_pairs[0]
        names = {p.name for p in group_of(sc, pair)}    # a split capsule pair: any sub-pair
        lift = [e.t for e in res.events if e.kind == "lift-off" and e.contact in names]
        t_l = lift[0] if lift else res.t[-1]
        y = res.sol(t_l)
        d = y[BODY_STATES:BODY_STATES + 3] - (y[:3] + np.array([seam.HALF, 0.0, 0.0]))
        closed = res.t < t_l
        gaps = [abs(pair_gap(sc, pair, yy)) for yy in res.y[closed]]
        print(f"   {kind:9s} {res.status}, nfev {res.nfev:,}, max |gap| closed {max(gaps):.2e} m, "
              f"E_diss closed {res.E_diss[closed].min():.2e} .. {res.E_diss[closed].max():.2e} J, "
              f"largest fall {_fall(res):.2e} J, cos(theta) - closed form "
              f"{d[2] / np.linalg.norm(d) - exact:+.2e}, {wall:.2f} s")


def frozen_draws():
    print("2. the frozen draws (test_bodycontact_stick_start.py)")
    for name, make, t_end in (("creep after a stick", frozen.creep_scene, 3 * frozen.GAP + 0.01),
                              ("capsule seam", frozen.seam_scene, 3 * frozen.GAP + 0.01),
                              ("ground slip-stop loop", frozen.ground_loop_scene, 0.05)):
        sc = make()
        t0 = time.perf_counter()
        res = mf.contact.simulate(sc, t_end)
        wall = time.perf_counter() - t0
        row = frozen._pair_row(sc, res.y[-1])
        print(f"   {name:22s} {res.status}, nfev {res.nfev:,}, E_diss fall {_fall(res, True):.2e} "
              f"of T, drift {res.energy_drift:.1e}, at the end |v_t| {np.linalg.norm(row.vt):.2e} "
              f"v_n {float(row.n @ row.vc):+.2e} m/s, {wall:.2f} s")


def property_draws(n, seed):
    from hypothesis import Phase, given, settings
    from hypothesis import seed as hseed
    cases = []

    @hseed(seed)
    @settings(max_examples=n, phases=[Phase.generate], database=None, deadline=None)
    @given(prop.pair_case())
    def collect(c):
        cases.append(c)
    collect()
    bad, t0 = [], time.perf_counter()
    for i, c in enumerate(cases):
        res = mf.contact.simulate(prop._start(c), 3 * prop.GAP / c["U"] + 0.01)
        ok = (res.status in ("completed", "painleve") and res.energy_drift <= 1e-9
              and _fall(res) >= -1e-10 * float(np.max(res.E + res.E_diss)))
        if not ok:
            bad.append((i, c["A"][0], c["B"][0], res.status, _fall(res, True)))
    print(f"3. {len(cases)} free-flight property draws (seed {seed}): {len(bad)} break an "
          f"invariant, {time.perf_counter() - t0:.1f} s")
    for b in bad[:10]:
        print(f"   draw {b[0]}: {b[1]} on {b[2]}, {b[3]}, E_diss fall {b[4]:.2e} of T")


class _Limit(Exception):
    pass


def parallel_capsules(limit=30):
    import signal
    from multifric.contact import CompositeBody, ContactScene, Coulomb
    from multifric.contact.bodycontact import add_body_contact
    from multifric.contact.geometry import CapsulePart
    sc = ContactScene(gravity=(0, 0, -9.81))
    sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
    r = 0.05
    sc.add(CompositeBody([CapsulePart((-0.2, 0, 0), (0.2, 0, 0), r, mass=5.0, name="lo")],
                         name="L"), position=(0, 0, r), law=Coulomb(0.8))
    sc.add(CompositeBody([CapsulePart((-0.1, 0, 0), (0.1, 0, 0), r, mass=1.0, name="up")],
                         name="U"), position=(0.0, 0, 3 * r), velocity=(0.5, 0, 0),
           law=Coulomb(0.8))
    add_body_contact(sc, "U", "L", law=Coulomb(0.2), impact="newton:0.0")

    def stop(*a):
        raise _Limit()
    old = signal.signal(signal.SIGALRM, stop)
    signal.alarm(limit)
    t0 = time.perf_counter()
    try:
        res = mf.contact.simulate(sc, 0.002)
        print(f"4. parallel capsules, 2 ms: {res.status}, nfev {res.nfev:,}, steps {res.steps:,}, "
              f"{time.perf_counter() - t0:.1f} s")
    except _Limit:
        print(f"4. parallel capsules, 2 ms: not done in {limit} s")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def incline_sticks():
    print("5. balls thrown across an incline that start rolling (test_contacts_stick_at_rest.py)")
    a = 5.0 / 7.0 * incline.G * np.sin(incline.ALPHA)
    for v0, w0 in incline.DRAWS:
        res = mf.contact.simulate(incline._scene(v0, w0), 1.0)
        t_s = res.events_of("stick")[0].t
        st = res.t > t_s
        slip = np.asarray(res.slip_speed)[:, 0]
        y_s = res.sol(t_s)
        tau = res.t[st] - t_s
        x_cf = y_s[:3] + np.outer(tau, y_s[7:10]) + 0.5 * a * np.outer(tau * tau, incline.DOWN)
        err = np.abs(res.body_state(0)[0][st] - x_cf).max()
        print(f"   v0 {v0}: stick at {t_s:.4f} s, slip there {slip[np.argmax(st)]:.2e}, max "
              f"while rolling {slip[st].max():.2e} m/s, E_diss range {np.ptp(res.E_diss[st]):.2e}"
              f" J, centre - parabola {err:.1e} m, nfev {res.nfev:,}")


def heavy_balls():
    from multifric.contact import island
    print("6. heavy balls on light ellipsoids (test_bodycontact_rest_collapse.py)")
    res = mf.contact.simulate(heavy._scene(), 0.05)
    rest = res.events_of("rest")
    after = res.t > (rest[0].t if rest else 0.0)
    k = res.k("B/pb@ground")
    ev = "; ".join("%s v_sep %.2e m/s impulse %.2e N s" % (e.contact, e.info["v_sep"],
                                                            e.info["impulse"]) for e in rest)
    print(f"   draw 36: {res.status}, nfev {res.nfev:,}, rest events: {ev}; least normal "
          f"forces after: ground {res.tau[after, k, 0].min():.3f} N, pair "
          f"{res.bb_tau[after, 0, 0].min():.3f} N")
    island.REST_COLLAPSE = False
    try:
        res = mf.contact.simulate(heavy._scene(), 0.05, max_events=300)
    finally:
        island.REST_COLLAPSE = True
    sp = [e.info["approach_speed"] for e in res.events if "approach_speed" in e.info]
    print(f"   draw 36 without the guard: {res.status} at t = {res.t_final:.6f} s, last approach "
          f"speeds {', '.join(f'{v:.2e}' for v in sp[-4:])} m/s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=int, default=400)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", default="1,2,3,4,5,6")
    a = ap.parse_args()
    parts = {int(x) for x in a.only.split(",")}
    print("multifric from", Path(mf.__file__).parent)
    for i, run in ((1, end_cap), (2, frozen_draws), (3, lambda: property_draws(a.n, a.seed)),
                   (4, parallel_capsules), (5, incline_sticks), (6, heavy_balls)):
        if i in parts:
            run()


if __name__ == "__main__":
    main()
