"""Baseline: the rolling rattleback with scipy's DOP853 over a plain-numpy eq. (28).

Run:  python benchmarks/numpy_baseline.py [repeats]

An independent right-hand side, written from the paper and not from
multifric's kernel: for the ellipsoid (semi-axes a, b, c, mass centre at
(-h, 0, 0) from its centre) rolling without slip on the plane, the unknowns
``[omega_dot (3, body frame), v_dot (3, ground frame), F (3, ground frame)]``
solve the 9 x 9 system of eq. (28)::

    I omega_dot - p x (C^T F)      = -omega x I omega        (Euler, eq. 32)
    M v_dot - F                    = -M g n1                 (Newton)
    v_dot + C (omega_dot x p)      = -C (omega x (omega x p + s_dot)) - beta v_c
                                                             (sticking rows, eqs 38-47)

with the contact point ``s = -D n / sqrt(n.D.n)`` (D = diag(a^2, b^2, c^2),
n the upward normal in the body frame, eqs 12-15), ``p = s - r_cm``,
``n_dot = n x omega`` and the same drift damping ``beta = 10 /s`` of the
velocity constraint that multifric uses (zero on the constraint).  The
orientation is a quaternion with ``q_dot = q (x) (0, omega) / 2 + 10 (1 - |q|^2) q``.
It is solved with ``np.linalg.solve`` at every evaluation and integrated by
``scipy.integrate.solve_ivp(method="DOP853")`` at the same tolerance as
multifric's run, output at the same 200 Hz.

The script prints both runs' q1(5 s) error against the rtol = atol = 1e-12
reference and the ratio of wall times (medians, measured in the same run):
issue 13 asks for multifric's whole ``simulate()`` call to be >= 30x faster at
equal or better error.
"""

import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

Q1_ROLLING_REF = 157.5726362439   # DOP853c rtol = atol = 1e-12 (multifric bench reference)


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _C(q):
    w, x, y, z = q / np.sqrt(q @ q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def make_rhs(a, b, c, h, M, I, g, beta=10.0, quat_gain=10.0):
    """The plain-numpy right-hand side ``f(t, y)``, y = [q (4), omega (3), v (3), x2, x3]."""
    D = np.array([a * a, b * b, c * c])
    r_cm = np.array([-h, 0.0, 0.0])
    I = np.asarray(I, dtype=float)
    e1 = np.array([1.0, 0.0, 0.0])

    def f(t, y):
        q, w, v = y[0:4], y[4:7], y[7:10]
        C = _C(q)
        n = C[0]                       # n1 in the body frame
        nd = _cross(n, w)              # its rate
        Dn = D * n
        k = np.sqrt(n @ Dn)
        s = -Dn / k                    # contact point, eqs 12-15
        sd = (-D * nd + Dn * ((n @ (D * nd)) / k) / k) / k
        p = s - r_cm
        wp = _cross(w, p)
        vc = v + C @ wp                # velocity of the body point in contact
        A = np.zeros((9, 9))
        rhs = np.empty(9)
        A[0:3, 0:3] = I
        # - p x (C^T F) = - skew(p) C^T F
        P = np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
        A[0:3, 6:9] = -P @ C.T
        rhs[0:3] = -_cross(w, I @ w)
        A[3:6, 3:6] = M * np.eye(3)
        A[3:6, 6:9] = -np.eye(3)
        rhs[3:6] = -M * g * e1
        # v_dot + C (omega_dot x p) = v_dot - C skew(p) omega_dot
        A[6:9, 0:3] = -C @ P
        A[6:9, 3:6] = np.eye(3)
        rhs[6:9] = -C @ _cross(w, wp + sd) - beta * vc
        x = np.linalg.solve(A, rhs)
        qw, qx, qy, qz = q
        kq = quat_gain * (1.0 - q @ q)
        qd = 0.5 * np.array([-qx * w[0] - qy * w[1] - qz * w[2],
                             qw * w[0] + qy * w[2] - qz * w[1],
                             qw * w[1] - qx * w[2] + qz * w[0],
                             qw * w[2] + qx * w[1] - qy * w[0]]) + kq * q
        return np.concatenate((qd, x[0:3], x[3:6], v[1:3]))
    return f


def q1_deg(Y):
    """q1 of eq. (8), degrees, unwrapped, from quaternion rows Y[:, 0:4] (n, 4)."""
    out = np.empty(Y.shape[0])
    for j, q in enumerate(Y[:, 0:4]):
        C = _C(q)
        out[j] = np.arctan2(-C[1, 2], C[2, 2])
    return np.degrees(np.unwrap(out))


def baseline_run(scene, t_end=5.0, tol=1e-5, rate=200.0):
    """(q1(t_end) deg, nfev, wall s) of scipy DOP853 on the plain-numpy eq. (28)."""
    pl = scene.placements[0]
    body = pl.body
    f = make_rhs(body.a, body.b, body.c, body.h, body.mass, body.inertia, scene.g)
    y0 = scene.initial_state()[:12]
    t0 = time.perf_counter()
    ts = np.linspace(0.0, t_end, int(round(t_end * rate)) + 1)
    sol = solve_ivp(f, (0.0, t_end), y0, method="DOP853", rtol=tol, atol=tol, t_eval=ts)
    q1 = q1_deg(sol.y.T)
    wall = time.perf_counter() - t0
    return float(q1[-1]), sol.nfev, wall


def compare(repeats=3, tol=1e-5):
    """Both runs, medians of ``repeats``: returns a dict of the measured numbers."""
    import multifric as mf
    make = lambda: mf.scenes.build("rattleback", law="rolling")  # noqa: E731
    mf.simulate(make(), 5.0, rtol=tol, atol=tol)   # warm-up (compilation)
    ours, base = [], []
    for _ in range(repeats):
        res = mf.simulate(make(), 5.0, rtol=tol, atol=tol)
        ours.append(res.wall_s)
        q1b, nfev_b, wb = baseline_run(make(), 5.0, tol)
        base.append(wb)
    return {"tol": tol, "ours_s": statistics.median(ours), "baseline_s": statistics.median(base),
            "ours_err_deg": abs(float(res.q1_deg[-1]) - Q1_ROLLING_REF),
            "baseline_err_deg": abs(q1b - Q1_ROLLING_REF), "ours_nfev": res.nfev,
            "baseline_nfev": nfev_b,
            "ratio": statistics.median(base) / statistics.median(ours)}


def main(repeats=3, tols=(1e-5, 1e-6, 1e-7)):
    rows = [compare(repeats, tol) for tol in tols]
    print(f"| rolling rattleback 5 s | tol | q1 error | nfev | wall (median of {repeats}) |")
    print("|---|---:|---:|---:|---:|")
    for r in rows:
        print(f"| multifric simulate() (DOP853c, whole call) | {r['tol']:g} | "
              f"{r['ours_err_deg']:.2e} deg | {r['ours_nfev']:,} | {1e3 * r['ours_s']:.1f} ms |")
        print(f"| scipy solve_ivp DOP853, plain-numpy eq. 28 | {r['tol']:g} | "
              f"{r['baseline_err_deg']:.2e} deg | {r['baseline_nfev']:,} | "
              f"{1e3 * r['baseline_s']:.1f} ms |")
    print()
    for r in rows:
        print(f"same tolerance {r['tol']:g}: multifric {r['ratio']:.1f}x faster")
    # equal or better error: each baseline run against the cheapest multifric run
    # whose error is no larger
    for b in rows:
        ok = [r for r in rows if r["ours_err_deg"] <= b["baseline_err_deg"]]
        if ok:
            r = min(ok, key=lambda r: r["ours_s"])
            print(f"baseline at tol {b['tol']:g} (error {b['baseline_err_deg']:.2e} deg) vs "
                  f"multifric at tol {r['tol']:g} (error {r['ours_err_deg']:.2e} deg): "
                  f"{b['baseline_s'] / r['ours_s']:.1f}x faster at equal or better error")
    return rows


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
