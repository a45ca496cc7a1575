"""The numbers the README quotes for the held slip direction (system.slip_axis) and the
stiff switch of bodies with torque elements (2026-12-17).

Run:  PYTHONPATH=src python benchmarks/slip_direction_checks.py        (~1 minute)

1. tippe-top with Contensou friction (r_c = 0.5 mm), 2.5 s: theta = 90 deg and the peg's
   touch-down at rtol 1e-8 and 1e-10 (atol = rtol / 100), RHS, drift; and at rtol 1e-10
   with Tolerances(v_dir=1e-10), the v_dir -> 0 limit the default must match; the exact
   Coulomb top (no r_c) at rtol 1e-8.
2. The spinning dumbbell of tests/test_closed_forms_multi.py against its closed form
   (multifric.benchmarks.closed_forms_multi.dumbbell_spin): stop time, spin, forces.
3. A stool on RollingSpin feet (mu_r = 0.1 mm) 1e-4 deg past its friction angle, 2 s:
   RHS and the distance against the closed form (tests/test_contacts.py).
"""

import dataclasses
import math

import numpy as np

import multifric as mf
import multifric.benchmarks.closed_forms_multi as cf
from multifric.contact import (CompositeBody, ContactScene, Coulomb, RollingSpin,
                               SpherePart)
from multifric.contact import scenes as cs
from multifric.contact.system import Tolerances


def tippe():
    print("1. tippe-top, 2.5 s")
    runs = [("exact Coulomb", {}, 1e-8, None), ("Contensou", {"r_c": 5e-4}, 1e-8, None),
            ("Contensou", {"r_c": 5e-4}, 1e-10, None),
            ("Contensou, v_dir 1e-10", {"r_c": 5e-4}, 1e-10, Tolerances(v_dir=1e-10))]
    out = []
    for label, kw, rtol, tol in runs:
        sc = cs.build("tippe-top", **kw)
        res = mf.contact.simulate(sc, 2.5, rtol=rtol, atol=rtol * 1e-2, tol=tol)
        o = sc.outputs(res)
        out.append(o)
        f = (lambda v: "never" if v is None else f"{float(v):.10f}")
        print(f"  {label:24s} rtol {rtol:g}: {res.status}, stick {f(o['t_stick'])}, "
              f"theta 90 {f(o['t_theta_90'])}, peg {f(o['t_peg_touch'])}, theta max "
              f"{o['theta_max_deg']:.1f} deg, {res.nfev:,} RHS, drift {res.energy_drift:.2g}")
    for key in ("t_theta_90", "t_peg_touch"):
        a8, a10, lim = (float(out[i][key]) for i in (1, 2, 3))
        print(f"  {key}: rtol 1e-8 vs 1e-10 {abs(a8 - a10):.2g} s; default v_dir vs its "
              f"limit {abs(a10 - lim):.2g} s")


def dumbbell():
    print("2. spinning dumbbell (closed form)")
    R, m, d, w0, mu, g = 0.05, 1.0, 0.2, 15.0, 0.3, 9.81
    sc = ContactScene(g=g)
    sc.add_plane("floor")
    db = CompositeBody([SpherePart(R, (0, 0, -d), mass=m, name="a"),
                        SpherePart(R, (0, 0, d), mass=m, name="b")], name="dumbbell")
    sc.add(db, position=(R, 0, 0), omega=(w0, 0, 0), law=Coulomb(mu, mu))
    c = cf.dumbbell_spin(2 * m, db.inertia[0, 0], d, mu, g, w0)
    res = mf.contact.simulate(sc, 1.2 * c["t_stop"])
    ts = res.events_of("stick")[0].t
    sl = res.t < min(ts, c["t_stop"])
    w = res.body_state(0)[3]
    k = res.k("dumbbell/a@floor")
    print(f"  stop {ts - c['t_stop']:+.2g} s off, spin {np.max(np.abs(w[sl, 0] - (w0 - c['spin_dec'] * res.t[sl]))):.2g} "
          f"rad/s, normal force {np.max(np.abs(res.tau[sl, k, 0] / c['N_each'] - 1)):.2g} "
          f"relative, {res.nfev:,} RHS")


def stool():
    print("3. stool on RollingSpin feet, 1e-4 deg past its friction angle, 2 s")
    mu = 0.5
    for nfeet in (3, 4):
        sc = cs.build("stool", alpha=math.degrees(math.atan(mu)) + 1e-4, nfeet=nfeet,
                      mu_s=mu, mu_k=mu)
        for i, p in enumerate(sc.pairs):
            sc.pairs[i] = dataclasses.replace(p, law=RollingSpin(mu, mu, mu_r=1e-4))
        res = mf.contact.simulate(sc, 2.0, max_nfev=20_000)
        o = sc.outputs(res)
        print(f"  {nfeet} feet: {res.status}, {res.nfev:,} RHS, distance "
              f"{o['distance_rel_err']:.2g} of the closed form, max omega "
              f"{o['max_omega']:.2g} rad/s")


if __name__ == "__main__":
    tippe()
    dumbbell()
    stool()
