"""A short log sliding along a long one: a line contact as two contacts, against its closed form.

Two capsules ("logs", radius r) lie parallel along n1: L (long, heavy) on the ground,
sticking; U (half-length h, mass m) on top of it, launched along its axis at V.  The
pair's Coulomb friction mu acts at the line of contact, r below U's axis.  A capsule pair
is five feature sub-pairs (``add_body_contact``, ``split=True`` by default), so the line
contact is two contacts, at U's two ends, each with its own force.  Closed form:

* U decelerates at mu g and stops at ``t* = V / (mu g)`` after ``V^2 / (2 mu g)``;
* while it slides the friction's pitch moment about U's centre is balanced by the end
  forces: ``N_rear, N_front = m g / 2 -+ mu m g r / (2 h)``; once it sticks, ``m g / 2``.

Run:  python examples/capsule_line_contact.py [V=0.5] [mu=0.2]
"""

import sys

import numpy as np

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb
from multifric.contact.bodycontact import add_body_contact
from multifric.contact.geometry import CapsulePart

G, R, H, M = 9.81, 0.05, 0.1, 1.0       # m/s^2; U's radius, half-length (m), mass (kg)


def scene(V, mu):
    sc = ContactScene(gravity=(0.0, 0.0, -G))
    sc.add_plane("ground", point=(0, 0, 0), normal=(0, 0, 1))
    sc.add(CompositeBody([CapsulePart((-0.2, 0, 0), (0.2, 0, 0), R, mass=5.0, name="lo")],
                         name="L"), position=(0, 0, R), law=Coulomb(0.8))
    sc.add(CompositeBody([CapsulePart((-H, 0, 0), (H, 0, 0), R, mass=M, name="up")],
                         name="U"), position=(0, 0, 3 * R), velocity=(V, 0, 0),
           law=Coulomb(0.8))
    add_body_contact(sc, "U", "L", law=Coulomb(mu), impact="newton:0.0")
    return sc


def main(argv):
    try:
        V = float(argv[0]) if argv else 0.5
        mu = float(argv[1]) if len(argv) > 1 else 0.2
    except ValueError as e:
        print(f"capsule_line_contact.py: {e}: V and mu must be numbers", file=sys.stderr)
        sys.exit(2)
    for name, val in (("V", V), ("mu", mu)):
        if not (np.isfinite(val) and val > 0):
            print(f"capsule_line_contact.py: {name}={val}: must be a finite number > 0",
                  file=sys.stderr)
            sys.exit(2)
    t_stop = V / (mu * G)
    res = mf.contact.simulate(scene(V, mu), 2 * t_stop)
    print(f"status {res.status}: nfev {res.nfev}, steps {res.steps}, events "
          f"{len(res.events)}, wall {res.wall_s:.3f} s")
    pair = "U/up~L/lo"
    a0, a1 = res.bb_pairs.index(f"{pair}:a0"), res.bb_pairs.index(f"{pair}:a1")
    stops = [e.t for e in res.events_of("stick") if e.contact.startswith(pair)]
    x = res.body_state("U")[0][-1, 0]
    print(f"stop time     {stops[0]:.9f} s   closed form {t_stop:.9f} s")
    print(f"distance      {x:.9f} m   closed form {V * V / (2 * mu * G):.9f} m")
    sl = (res.t > 0) & (res.t < t_stop - 1e-6)
    fr = mu * M * G * R / (2 * H)
    print(f"rear force    {np.median(res.bb_tau[sl, a0, 0]):.6f} N   closed form "
          f"{M * G / 2 - fr:.6f} N (sliding)")
    print(f"front force   {np.median(res.bb_tau[sl, a1, 0]):.6f} N   closed form "
          f"{M * G / 2 + fr:.6f} N (sliding)")
    print(f"end forces at rest {res.bb_tau[-1, a0, 0]:.6f}, {res.bb_tau[-1, a1, 0]:.6f} N   "
          f"closed form {M * G / 2:.6f} N each")
    print(f"energy + dissipated: drift {res.energy_drift:.1e}")


if __name__ == "__main__":
    main(sys.argv[1:])
