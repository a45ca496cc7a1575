"""Random zero-gravity island impacts: ball A struck onto the floor and onto a free ball B
resting on it, random radii, masses, mu (inf included), e_n (the 2026-12-17 review of the
restitution friction, README "Not done" of issue 10); flagged runs are printed.
Run:  PYTHONPATH=src python benchmarks/random_impacts/island.py SEED N
(the README quotes seed 0, N = 200: 4 flags, ~30 s)."""
import sys, math, numpy as np, warnings, time
import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.contact.bodycontact import add_body_contact
from multifric.rotation import quat_to_C
warnings.filterwarnings("error", module=r"multifric\.contact\.impacts.*")
rng = np.random.default_rng(int(sys.argv[1])); N = int(sys.argv[2]); verbose = len(sys.argv) > 3
t0 = time.time(); nflag = 0
for trial in range(N):
    ra, rb = 10**rng.uniform(-1.5, 0, 2)
    ma, mb = 10**rng.uniform(-3, 3, 2)
    # A's centre at impact: on the floor x = ra, touching B at angle th from vertical
    th = rng.uniform(0.05, np.pi/2 - 0.05) if ra <= rb * 3 else rng.uniform(0.3, 1.2)
    cB = np.array([rb, 0.0, 0.0])
    # |cA - cB| = ra + rb with cA_x = ra: (ra - rb)^2 + d^2 = (ra + rb)^2 -> d = 2 sqrt(ra rb)
    d = 2*math.sqrt(ra*rb); phi = rng.uniform(0, 2*np.pi)
    cA = np.array([ra, d*math.cos(phi), d*math.sin(phi)])
    nAB = (cA - cB)/np.linalg.norm(cA - cB)   # normal on A from B
    v = None
    for _ in range(200):
        c = rng.normal(size=3)
        if c[0] < -0.1*np.linalg.norm(c) and c @ nAB < -0.1*np.linalg.norm(c): v = c; break
    if v is None: continue
    v *= 10**rng.uniform(-1, 1)/np.linalg.norm(v)
    w = rng.normal(size=3)*10**rng.uniform(-1, 1)*np.linalg.norm(v)/ra
    wb = rng.normal(size=3)*0.0
    mus = [float(rng.choice([0.0, 0.2, 0.5, 1.0, 2.0, math.inf])) for _ in range(3)]
    muk = [m if (math.isinf(m) or rng.uniform() < 0.6) else m*0.5 for m in mus]
    E = float(rng.choice([0.1, 0.5, 0.9, 1.0]))
    T0 = 0.05
    sc = ContactScene(gravity=(0, 0, 0))
    sc.add_plane("floor", (0, 0, 0), (1, 0, 0))
    try:
        sc.add(CompositeBody([SpherePart(ra, mass=ma, name="a")], name="A"), position=cA - v*T0, velocity=v, omega=w, law=Coulomb(mus[0], muk[0]))
        sc.add(CompositeBody([SpherePart(rb, mass=mb, name="b")], name="B"), position=cB, law=Coulomb(mus[1], muk[1]))
        add_body_contact(sc, "A", "B", law=Coulomb(mus[2], muk[2]), impact=f"newton:{E}")
        res = mf.contact.simulate(sc, 2*T0, impact_law=f"newton:{E}")
    except Exception as ex:
        import traceback
        tb = traceback.extract_tb(ex.__traceback__)
        print(trial, "EXC", type(ex).__name__, str(ex)[:300], dict(ra=ra, rb=rb, ma=ma, mb=mb, mus=mus, muk=muk, E=E), "v", v.tolist(), "w", w.tolist(), "phi", phi, "at", [(f.filename.split("/")[-1], f.lineno, f.name) for f in tb[-4:]]); nflag += 1; continue
    ev = [e for e in res.events if e.kind in ("impact", "touch-down") and "impulses" in e.info]
    bad = []
    if res.status != "completed": bad.append(f"status {res.status}: {res.message[:150]}")
    Ed = res.y[:, -1]
    E0 = 0.5*ma*v@v + 0.2*ma*ra*ra*w@w
    if np.min(np.diff(Ed)) < -1e-12*E0: bad.append(f"E_diss decreases {np.min(np.diff(Ed)):.3g}")
    lawmu = {"A/a@floor": mus[0], "B/b@floor": mus[1], "A/a~B/b": mus[2]}
    sweeps = 0; modes = set(); scales = []
    for t in sorted({e.t for e in ev}):
        e = [x for x in ev if x.t == t][0]
        info = e.info
        if info.get("energy_lost", 0) < -1e-12*E0: bad.append(f"energy_lost {info['energy_lost']:.3g}")
        sweeps = max(sweeps, info.get("restitution_sweeps", 0)); scales.append(info.get("restitution_scale", 1))
        modes |= set((info.get("restitution") or {}).items())
        for name, P in info["impulses"].items():
            mu = lawmu.get(name)
            if mu is None: bad.append(f"unknown name {name}"); continue
            if P[0] < -1e-12*abs(max(p[0] for p in info["impulses"].values())): bad.append(f"negative Pn {name} {P[0]:.3g}")
            if math.isfinite(mu) and math.hypot(P[1], P[2]) > mu*max(P[0], 0)*(1+1e-9) + 1e-15: bad.append(f"cone {name} {math.hypot(P[1],P[2])/max(P[0],1e-300):.4g} > {mu}")
        rows = np.where(res.t == t)[0]; y0, y1 = res.y[rows[0]], res.y[rows[-1]]
        # linear momentum of A+B vs the floor impulses (world: floor B = identity-ish)
        pl = sc.planes[0]
        F = sum(pl.B @ np.array(P) for name, P in info["impulses"].items() if name.endswith("@floor"))
        dp = ma*(y1[7:10]-y0[7:10]) + mb*(y1[13+7:13+10]-y0[13+7:13+10])
        if np.linalg.norm(dp - F) > 1e-9*(ma+mb)*np.linalg.norm(v): bad.append(f"momentum {np.linalg.norm(dp-F)/((ma+mb)*np.linalg.norm(v)):.3g}")
        # normal speeds after
        RA = quat_to_C(y1[3:7]); RB = quat_to_C(y1[16:20])
        vA, wA = y1[7:10], RA @ y1[10:13]; vB, wB = y1[20:23], RB @ y1[23:26]
        vnAf = vA[0] + np.cross(wA, -ra*np.array([1.0,0,0]))[0]
        vnBf = vB[0] + np.cross(wB, -rb*np.array([1.0,0,0]))[0]
        n = (y1[0:3]-y1[13:16]); n /= np.linalg.norm(n)
        vrel = (vA + np.cross(wA, -ra*n)) - (vB + np.cross(wB, rb*n))
        vn_min = min(vnAf, vnBf, n @ vrel)
        if vn_min < -1e-6*np.linalg.norm(v): bad.append(f"approach after {vn_min:.3g}")
    if sweeps > 1000: bad.append(f"sweeps {sweeps}")
    if not ev: bad.append("no island impact event")
    if min(scales or [1]) < 1: bad.append(f"s={min(scales):.4g}")
    if bad or verbose:
        nflag += bool(bad)
        print(trial, "FLAG" if bad else "ok", bad[:4], dict(ra=round(ra,4), rb=round(rb,4), ma=round(ma,5), mb=round(mb,5), mus=mus, muk=muk, E=E), "v", np.round(v,4).tolist(), "w", np.round(w,4).tolist(), "phi", round(phi,4), "scales", np.round(scales,4).tolist(), sorted(modes)[:6])
print("done", N, "flags", nflag, "%.1fs" % (time.time()-t0))
