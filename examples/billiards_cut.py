"""The oblique billiards shot (cut angle phi): the 90-degree rule and the final rolling velocities.

A striker rolling at V along n2 hits an equal ball at rest whose centre is
offset sideways (along n3) by b = 2 R sin(phi); the ball-ball contact is
frictionless with e_n = 1, the cloth has Coulomb friction mu_k (= mu_s).

Closed form (uniform balls, k = 2/5; n the line of centres at the hit,
t its perpendicular in the table plane, both unit):

* just after the hit the struck ball slides along n at V cos(phi) without
  spin, the striker along t at V sin(phi) keeping its spin V/R: the two
  paths are at 90 degrees;
* each contact slip starts at |c0| = V cos(phi) and shrinks in a straight
  line under mu_k M g, so both balls roll after t_r = 2 V cos(phi) / (7 mu_k g);
* the struck ball then rolls at (5/7) V cos(phi) along n, the striker at
  (5/7) V sin(phi) t + (2/7) V n2 (its path bends towards the original line).

Run:  python examples/billiards_cut.py [phi_deg]      (default 30)
"""

import math
import sys

import numpy as np

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact


def build(phi_deg=30.0, V=1.0, R=0.028575, M=0.17, mu_k=0.2, d=0.05, g=9.81):
    """The scene: striker at the origin rolling along n2, object ball ahead, offset along n3."""
    phi = math.radians(phi_deg)
    sc = ContactScene(g=g, name="billiards-cut")
    sc.add_plane("cloth", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    law = Coulomb(mu_k, mu_k)
    b = 2 * R * math.sin(phi)
    y_hit = 2 * R * math.cos(phi)          # striker-object n2 distance at the hit
    sc.add(CompositeBody([SpherePart(R, mass=M, name="ball")], name="striker"),
           position=(R, 0.0, 0.0), velocity=(0.0, V, 0.0), omega=(0.0, 0.0, V / R), law=law)
    sc.add(CompositeBody([SpherePart(R, mass=M, name="ball")], name="object"),
           position=(R, y_hit + d, b), law=law)
    add_body_contact(sc, "striker", "object", e_n=1.0)
    return sc


def closed_form(phi_deg=30.0, V=1.0, mu_k=0.2, d=0.05, g=9.81):
    phi = math.radians(phi_deg)
    n = np.array([0.0, math.cos(phi), math.sin(phi)])       # object moves along n
    t = np.array([0.0, math.sin(phi), -math.cos(phi)])      # striker along t
    return {"t_hit": d / V, "t_roll": d / V + 2 * V * math.cos(phi) / (7 * mu_k * g),
            "v_object_after": V * math.cos(phi) * n, "v_striker_after": V * math.sin(phi) * t,
            "v_object_final": 5 / 7 * V * math.cos(phi) * n,
            "v_striker_final": 5 / 7 * V * math.sin(phi) * t + 2 / 7 * V * np.array([0, 1.0, 0])}


def main(phi_deg=30.0):
    sc = build(phi_deg)
    cf = closed_form(phi_deg)
    res = mf.contact.simulate(sc, cf["t_roll"] + 0.05)
    print(res.report().splitlines()[1])
    hit = res.events_of("impact")[0]
    i = int(np.searchsorted(res.t, hit.t, side="right")) - 1       # first post-impact sample
    va, vb = res.y[i, 7:10], res.y[i, 13 + 7:13 + 10]
    ang = math.degrees(math.acos(va @ vb / (np.linalg.norm(va) * np.linalg.norm(vb))))
    print(f"cut angle {phi_deg:g} deg: hit at t = {hit.t:.12f} s (closed form {cf['t_hit']:.12f})")
    print(f"angle between the paths after the hit = {ang:.12f} deg (90-degree rule)")
    err_after = max(np.abs(va - cf["v_striker_after"]).max(),
                    np.abs(vb - cf["v_object_after"]).max())
    print(f"post-impact velocity error = {err_after:.3e} m/s")
    rows = []
    for name, key in (("striker", "v_striker_final"), ("object", "v_object_final")):
        st = [e for e in res.events if e.kind == "stick" and e.body == name and e.t > hit.t]
        v = res.body_state(name)[2][-1]
        rows.append((name, st[0].t if st else float("nan"), v, cf[key]))
    for name, ts, v, vc in rows:
        print(f"{name}: rolls from t = {ts:.12f} s (closed form {cf['t_roll']:.12f} s); "
              f"final velocity ({v[1]:.12f}, {v[2]:.12f}) m/s, closed form "
              f"({vc[1]:.12f}, {vc[2]:.12f}); error {np.abs(v - vc).max():.3e} m/s")
    print(f"energy drift (E + E_diss) = {res.energy_drift:.3e}")
    return res


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 30.0)
