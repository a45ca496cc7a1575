"""Compose a custom scene: a rattleback and a slipping ball on one rough plane.

Run:  python examples/custom_scene.py [t_end]
"""

import sys

import multifric as mf


def main(t_end=5.0):
    rb = mf.bodies.Ellipsoid(a=0.02, b=0.2, c=0.03, h=0.01, mass=1.0,
                             inertia=[[1.7e-3, 0, 0], [0, 2e-4, 2e-5], [0, 2e-5, 1.6e-3]])
    ball = mf.bodies.Sphere(radius=0.05, mass=0.2)  # uniform: I = 2/5 M r^2

    scene = mf.Scene(g=9.81, name="rattleback-and-ball")
    scene.add(rb, law=mf.laws.TwoPhase(mu_s=0.8, mu_k=0.8, eps_v=1e-5),
              q123_deg=(0, 0.5, -0.5), omega=(5, 0, 0))  # u4..u6 from the rolling constraint
    scene.add(ball, law=mf.laws.TwoPhase(mu_s=0.3, mu_k=0.25, eps_v=1e-6),
              omega=(0, -20, 0), velocity=(None, 0.5, 0), position=(1.0, 0.0))  # slipping
    print(scene)

    res = mf.simulate(scene, t_end=t_end, rtol=1e-9, atol=1e-9)
    print(res)
    for e in res.events:
        print("  ", e)
    print(f"rattleback q1({res.t_final:g} s) = {res.q123_deg[-1, 0, 0]:.4f} deg")
    print(f"ball rolls from t = {res.events[0].t:.6f} s" if res.events else "ball never rolls")
    print(f"energy + dissipated: {res.energy[0]:.9f} -> {res.energy[-1] + res.E_diss[-1]:.9f} J")
    return res


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 5.0)
