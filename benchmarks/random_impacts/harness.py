"""Checks of one body's impacts in a ContactResult (for corner.py)."""
import math, numpy as np, warnings
import multifric as mf
from multifric.contact import CompositeBody, ContactScene, Coulomb, SpherePart
from multifric.rotation import quat_to_C

def check_body_impacts(sc, res, b=0, mu_of=None, verbose=False):
    """For every impact time: energy, cones, momentum balance, no approach after."""
    body = sc.bodies[b]; o = 13*b
    pl = {p.name: p for p in sc.planes}
    feats = {f.name: f for f in body.features}
    imps = [e for e in res.events if e.kind in ("impact", "touch-down") and e.body == body.name]
    times = sorted({e.t for e in imps})
    out = {"n_imp_times": len(times), "worst_cone": 0.0, "worst_mom": 0.0, "worst_ang": 0.0,
           "min_dE": math.inf, "max_sweeps": 0, "min_vn_after": math.inf, "scales": [], "modes": set(),
           "simult": 0}
    Ed = res.y[:, -1]
    out["E0"] = float(abs(res.E[0]) + abs(res.E).max()) if hasattr(res, "E") else 1.0
    out["Ediss_monotone"] = float(np.min(np.diff(Ed)))
    for t in times:
        ev = [e for e in imps if e.t == t]
        rows = np.where(res.t == t)[0]
        i0, i1 = rows[0], rows[-1]
        y0, y1 = res.y[i0], res.y[i1]
        R = quat_to_C(y0[o+3:o+7])
        Iw = R @ body.inertia @ R.T
        v0, v1 = y0[o+7:o+10], y1[o+7:o+10]
        w0, w1 = R @ y0[o+10:o+13], R @ y1[o+10:o+13]
        F = np.zeros(3); Tq = np.zeros(3)
        for e in ev:
            P = np.array(e.info["impulse"])
            fname = e.contact.split("/")[1].split("@")[0]
            f = feats[fname]; p = pl[e.surface]
            r = R @ f.centre - f.radius * p.normal
            Pw = p.B @ P
            F += Pw; Tq += np.cross(r, Pw)
            mu = mu_of(e) if mu_of else None
            if mu is not None:
                lim = mu*P[0] if P[0] > 0 else 0.0
                out["worst_cone"] = max(out["worst_cone"], (math.hypot(P[1],P[2]) - lim)/max(abs(P[0]),1e-300))
            out["min_dE"] = min(out["min_dE"], e.info.get("energy_lost", 0.0))
            out["max_sweeps"] = max(out["max_sweeps"], e.info.get("restitution_sweeps", 0))
            out["scales"].append(e.info.get("restitution_scale", 1.0))
            out["modes"].add(e.info.get("restitution"))
            out["simult"] = max(out["simult"], e.info.get("simultaneous", 1))
            vn = p.normal @ (v1 + np.cross(w1, r))
            out["min_vn_after"] = min(out["min_vn_after"], vn)
        sc_m = body.mass*max(np.linalg.norm(v0),np.linalg.norm(v1),1e-12)
        out["worst_mom"] = max(out["worst_mom"], np.linalg.norm(body.mass*(v1-v0) - F)/sc_m)
        L0 = np.linalg.norm(Iw@w0)+np.linalg.norm(Iw@w1)+sc_m*0.1+1e-300
        out["worst_ang"] = max(out["worst_ang"], np.linalg.norm(Iw@(w1-w0) - Tq)/L0)
    return out
