"""Random zero-gravity impacts of a ball into 2-3 planes at once (the 2026-12-17 review of
the restitution friction, README "Not done" of issue 10).  Each run is checked for cones,
momentum, energy, sweeps and approach after (harness.check_body_impacts); flagged runs are
printed.  Run:  PYTHONPATH=src python benchmarks/random_impacts/corner.py SEED N [KIND]
(the README quotes seed 0, N = 200: 3 flags, ~20 s)."""
import os, sys, math, numpy as np, warnings, time
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import *
warnings.filterwarnings("error", module=r"multifric\.contact\.impacts.*")
rng = np.random.default_rng(int(sys.argv[1])); N = int(sys.argv[2])
mode = sys.argv[3] if len(sys.argv) > 3 else "rand"
t0 = time.time(); nflag = 0
for trial in range(N):
    nplanes = int(rng.integers(2, 4))
    # normals: random, or nearly parallel, or nearly opposite (groove)
    kind = rng.choice(["rand", "ortho", "par", "groove"]) if mode == "rand" else mode
    if kind == "ortho":
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3))); ns = [Q[:, i] for i in range(nplanes)]
    elif kind == "par":
        n0 = rng.normal(size=3); n0 /= np.linalg.norm(n0)
        ns = [n0 + 10**rng.uniform(-4, -0.5)*rng.normal(size=3) for _ in range(nplanes)]
    elif kind == "groove":
        n0 = rng.normal(size=3); n0 /= np.linalg.norm(n0)
        ns = [n0, -n0 + 10**rng.uniform(-3, -0.3)*rng.normal(size=3)][:nplanes]
        nplanes = len(ns)
    else:
        ns = [rng.normal(size=3) for _ in range(nplanes)]
    ns = [n/np.linalg.norm(n) for n in ns]
    # need a velocity approaching all planes: v with n_i . v < 0
    v = None
    for _ in range(200):
        cand = rng.normal(size=3)
        if all(n @ cand < -0.05*np.linalg.norm(cand) for n in ns): v = cand; break
    if v is None: continue
    v *= 10**rng.uniform(-1, 1)/np.linalg.norm(v)
    r = 10**rng.uniform(-2, 0); m = 10**rng.uniform(-3, 3)
    c = np.zeros(3); T0 = 0.05
    sc = ContactScene(gravity=(0, 0, 0))
    for i, n in enumerate(ns): sc.add_plane(f"p{i}", c - r*n, n)
    muk = float(rng.choice([0.0, 0.1, 0.3, 0.7, 1.5, 5.0])); mus = muk*float(rng.choice([1.0, 1.0, 2.0]))
    E = float(rng.choice([0.1, 0.5, 0.9, 1.0]))
    w = rng.normal(size=3)*10**rng.uniform(-1, 1)*np.linalg.norm(v)/r
    try:
        sc.add(CompositeBody([SpherePart(r, mass=m, name="b")], name="ball"), position=c - v*T0, velocity=v, omega=w,
               law=Coulomb(mus, muk))
        res = mf.contact.simulate(sc, 2*T0, impact_law=f"newton:{E}")
    except Exception as ex:
        print(trial, kind, "EXC", type(ex).__name__, str(ex)[:300]); nflag += 1; continue
    out = check_body_impacts(sc, res, mu_of=lambda e: mus)
    E0 = 0.5*m*v@v + 0.5*0.4*m*r*r*w@w
    flag = (out["worst_cone"] > 1e-12 or out["worst_mom"] > 1e-9 or out["worst_ang"] > 1e-9 or out["min_dE"] < -1e-12*E0
            or out["max_sweeps"] > 1000 or out["min_vn_after"] < -1e-6 or out["Ediss_monotone"] < -1e-12*E0 or res.status != "completed")
    if flag:
        nflag += 1
        print(trial, kind, "FLAG", res.status, repr(res.message[:200]), "ns", [list(np.round(n,4)) for n in ns], "v", list(np.round(v,4)), "w", list(np.round(w,4)), dict(np_=nplanes, mus=mus, muk=muk, E=E, r=round(r,4), m=round(m,4)),
              {kk: (v_ if not isinstance(v_, float) else float(f"{v_:.3g}")) for kk, v_ in out.items() if kk != "scales"}, "min s", min(out["scales"] or [1]))
print("done", N, "flags", nflag, "%.1fs" % (time.time()-t0))
