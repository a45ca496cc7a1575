"""Random body-pair drops onto a part resting on the ground: status, E_diss, cost.

Body B, a random sphere, capsule or ellipsoid part (uniform solid, ``central_inertia``)
rests on the ground (gravity -z, Coulomb mu_g); body A, another, is dropped 4 mm above it
(slightly off-centre, at U along -z, spinning), the pair with a random Newton e_n (0 half
the time) and Coulomb mu (0 three draws in ten).  Each draw runs 50 ms with
``multifric.contact.simulate``; printed per draw: status, nfev, events, impacts, the
largest fall of E_diss relative to the energy scale (``dip``; < -1e-10 is flagged
``DIP``), the E + E_diss drift and the wall time; a status other than ``completed`` is
flagged ``STATUS``.  Draws are reproducible by seed (numpy ``default_rng(seed)``).

This is the search behind README's "Not done" on ground islands (the property in
tests/properties/test_ellipsoid_pair_properties.py covers free flight only).

``--kinds heavy-ball``: A a heavy ball (2-6 kg) dropped with e_n = 0 on a light ellipsoid
(0.05-0.3 kg), seeds offset by 1000 (the search that found the chatter and the slip-stop
loop frozen in tests/test_bodycontact_rest_collapse.py: draws 36 and 64).  ``--limit S``
stops a draw after S s of wall time (flagged ``TIMEOUT``).

Run:  python benchmarks/ground_pair_search.py [FIRST_SEED=0] [N=50]
          [--kinds all|ellipsoid|heavy-ball] [--limit 60]
      ~0.5 s per draw typical, a few draws 3-15 s (an island's stiff slip in LSODA).
"""
import argparse
import math
import time

import numpy as np

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact, pair_kin
from multifric.contact.geometry import CapsulePart, EllipsoidPart

GAP = 0.004         # m, A's start above B
KINDS = ["sphere", "capsule", "ellipsoid"]


def part(rng, name, kind):
    """(kind, part, size m, mass kg, principal inertias kg m^2), a uniform solid."""
    m = rng.uniform(0.1, 5.0)
    if kind == "ellipsoid":
        ax = rng.uniform(0.02, 0.1, 3)
        p, size = EllipsoidPart(ax, name=name, mass=m), float(ax.max())
    elif kind == "sphere":
        size = rng.uniform(0.02, 0.08)
        p = SpherePart(size, name=name, mass=m)
    else:
        r, half = rng.uniform(0.02, 0.08), rng.uniform(0.01, 0.1)
        p, size = CapsulePart((-half, 0, 0), (half, 0, 0), r, name=name, mass=m), half + r
    return kind, p, size, m, np.diag(p.central_inertia()).copy()


def case(rng, ellipsoid_only=False):
    while True:
        ka, kb = KINDS[rng.integers(3)], KINDS[rng.integers(3)]
        if not ellipsoid_only or "ellipsoid" in (ka, kb):
            break
    A, B = part(rng, "pa", ka), part(rng, "pb", kb)

    def quat():
        q = rng.normal(size=4)
        return q / np.linalg.norm(q)
    U = rng.uniform(0.3, 3.0)
    e_n = 0.0 if rng.uniform() < 0.5 else rng.uniform()
    return dict(A=A, B=B, qa=quat(), qb=quat(), U=U, e_n=e_n,
                wa=rng.uniform(-1, 1, 3) * 0.25 * U / (math.sqrt(3) * A[2]),
                mu=0.0 if rng.uniform() < 0.3 else rng.uniform(0, 1.5),
                mu_g=rng.uniform(0, 1.0), off=rng.uniform(-0.5, 0.5, 2))


def heavy_ball_case(s):
    """Draw ``s`` of the heavy-ball search: a heavy ball on a light ellipsoid, e_n = 0 (the
    other draws of ``case`` as they were: the ellipsoid part drawn once unused, so that the
    numbering of the search that found draws 36 and 64 holds)."""
    rng = np.random.default_rng(1000 + s)
    c = case(rng)
    ax = rng.uniform(0.02, 0.1, 3)
    rng.uniform(0.05, 0.3)
    mb = float(rng.uniform(0.05, 0.3))
    pb = EllipsoidPart(ax, name="pb", mass=mb)
    ra, ma = rng.uniform(0.02, 0.08), rng.uniform(2, 6)
    pa = SpherePart(ra, name="pa", mass=ma)
    c.update(A=("sphere", pa, ra, ma, np.diag(pa.central_inertia()).copy()),
             B=("ellipsoid", pb, float(ax.max()), mb, np.diag(pb.central_inertia()).copy()),
             e_n=0.0)
    return c


class _Limit(Exception):
    pass


def scene(c, za):
    sc = ContactScene(gravity=(0.0, 0.0, -9.81))
    sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
    (_, pb, rb, mb, ib), (_, pa, _, ma, ia) = c["B"], c["A"]
    sc.add(CompositeBody([pb], mass=mb, inertia=ib, name="B"), position=(0, 0, 1.0),
           orientation=c["qb"], resting_on="ground", law=Coulomb(c["mu_g"]))
    sc.add(CompositeBody([pa], mass=ma, inertia=ia, name="A"),
           position=(c["off"][0] * rb, c["off"][1] * rb, za), orientation=c["qa"],
           velocity=(0, 0, -c["U"]), omega=c["wa"], law=Coulomb(c["mu_g"]))
    add_body_contact(sc, "A", "B", law=Coulomb(c["mu"]), impact=f"newton:{c['e_n']!r}")
    return sc


def start(c):
    """The scene with A's height set (secant steps) so that the pair's gap is GAP."""
    za = 2.0 * (c["A"][2] + c["B"][2]) + 0.05
    for _ in range(30):
        sc = scene(c, za)
        gap = pair_kin(sc, sc.body_pairs[0], sc.initial_state())[0]
        if abs(gap - GAP) < 1e-9:
            break
        za -= gap - GAP
    return sc


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("first", nargs="?", type=int, default=0)
    ap.add_argument("n", nargs="?", type=int, default=50)
    ap.add_argument("--kinds", choices=["all", "ellipsoid", "heavy-ball"], default="all")
    ap.add_argument("--limit", type=float, default=60.0)
    a = ap.parse_args()
    import signal

    def stop(*_):
        raise _Limit()
    signal.signal(signal.SIGALRM, stop)
    flagged, nfev, t_all = 0, [], time.perf_counter()
    for s in range(a.first, a.first + a.n):
        c = (heavy_ball_case(s) if a.kinds == "heavy-ball"
             else case(np.random.default_rng(s), a.kinds == "ellipsoid"))
        sc = start(c)
        t0 = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, a.limit)
        try:
            res = mf.contact.simulate(sc, 0.05)
        except _Limit:
            flagged += 1
            print(f"{s} {c['A'][0]}({c['A'][3]:.2f} kg) on {c['B'][0]}({c['B'][3]:.2f} kg): "
                  f"TIMEOUT after {a.limit:g} s", flush=True)
            continue
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        wall = time.perf_counter() - t0
        scale = float(np.max(np.abs(res.E) + res.E_diss)) or 1.0
        dip = float(np.min(np.diff(res.E_diss))) / scale if len(res.E_diss) > 1 else 0.0
        flag = ("DIP " if dip < -1e-10 else "") + ("STATUS" if res.status != "completed" else "")
        flagged += bool(flag)
        nfev.append(res.nfev)
        print(f"{s} {c['A'][0]}({c['A'][3]:.2f} kg) on {c['B'][0]}({c['B'][3]:.2f} kg) "
              f"e_n={c['e_n']:.2f} mu={c['mu']:.2f}: {res.status}, nfev {res.nfev:,}, "
              f"events {len(res.events)}, impacts {len(res.events_of('impact'))}, "
              f"dip {dip:.1e}, drift {res.energy_drift:.1e}, {wall:.2f} s {flag}", flush=True)
    q = np.percentile(nfev, [50, 95, 100])
    print(f"{a.n} draws: {flagged} flagged; nfev median {q[0]:,.0f} / 95 % {q[1]:,.0f} / max "
          f"{q[2]:,.0f}; {time.perf_counter() - t_all:.1f} s wall")


if __name__ == "__main__":
    main()
