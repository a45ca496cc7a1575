"""The forces reported for a ball resting in a self-locking V-groove (README, "Not done").

A uniform ball (r = 0.1 m, 1 kg) in a V-groove of half-angle beta = 50 deg inclined at
alpha = 20 deg, both planes with Coulomb mu.  It rolls down (mu <= cot(beta) = 0.839) or
wedges (mu > cot(beta)): then any squeeze N_s added to both normal forces stays inside the
cones, the family of admissible forces is unbounded, and the largest-margin distribution
(``contact.conic.max_margin``) stops at its cap ``s_cap``: the reported tau is one
arbitrary member.  The motion is exact either way.  Printed per mu: each contact's
reported tau1 (N) at the start and the unsqueezed value M g cos(alpha) / (2 cos(beta)).

Run:  python benchmarks/groove_forces.py
"""
import math

import numpy as np

import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart

R, M, G, BETA, ALPHA = 0.1, 1.0, 9.81, math.radians(50.0), math.radians(20.0)


def run(mu, T=0.05):
    u = np.array([math.cos(ALPHA), math.sin(ALPHA), 0.0])       # the groove's mid-plane normal
    w = np.array([0.0, 0.0, 1.0])
    sc = ContactScene(g=G)
    sc.add_plane("left", (0, 0, 0), math.cos(BETA) * u + math.sin(BETA) * w)
    sc.add_plane("right", (0, 0, 0), math.cos(BETA) * u - math.sin(BETA) * w)
    I = 0.4 * M * R * R
    sc.add(CompositeBody([SpherePart(R, name="ball")], mass=M, inertia=(I, I, I), name="ball"),
           position=(R / math.cos(BETA)) * u, law=Coulomb(mu, mu))
    return mf.contact.simulate(sc, T)


def main():
    flat = M * G * math.cos(ALPHA) / (2.0 * math.cos(BETA))
    print(f"cot(beta) = {1 / math.tan(BETA):.3f}; unsqueezed tau1 = {flat:.3f} N per contact")
    print("| mu | status | events | tau1 left, right (N) | / unsqueezed |")
    print("|---:|---|---|---:|---:|")
    for mu in (0.5, 0.8, 0.9, 1.0, 2.0):
        res = run(mu)
        t1 = res.tau[0, :, 0]
        print(f"| {mu:g} | {res.status} | {', '.join(e.kind for e in res.events)} | "
              f"{t1[0]:.3f}, {t1[1]:.3f} | {t1[0] / flat:.3g} |")


if __name__ == "__main__":
    main()
