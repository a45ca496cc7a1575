"""Sleeping top at large eps_v: how delta(2 s) depends on when v0 is dropped.

Table 2's eps_v = 1e-1 row (paper: 127.33 deg) hinges on details the paper's
text leaves open.  This script runs the two-phase law as implemented (Fig. 4:
v0 dropped where |v| rises through eps_v, located as an event) beside three
variants of that one choice, each a three-line subclass of TwoPhase:

* ``grid``: v0 dropped only at the next 0.01 s boundary (the paper's step);
* ``never``: the transition term is kept for the whole slip;
* ``immediate``: no transition term at all (v0 = 0 from breakaway on).

Run:  python examples/sleeping_top_variants.py
"""

import multifric as mf
from multifric.laws import EventSpec, Phase, TwoPhase


class GridDrop(TwoPhase):
    def events(self, phase):
        ev = [e for e in super().events(phase) if e.name != "drop_v0"]
        if phase.v0 is not None:
            eps = self.eps_v
            # falls through 0 at each 0.01 s boundary while |v| > eps_v
            ev.append(EventSpec("drop_v0",
                                lambda v: ((v.t / 0.01) % 1.0) - 0.5 if v.speed > eps else -1.0,
                                -1, condition=False))  # a clock, not a condition
        return tuple(ev)


class NeverDrop(TwoPhase):
    def events(self, phase):
        return tuple(e for e in super().events(phase) if e.name != "drop_v0")


class ImmediateDrop(TwoPhase):
    def on_event(self, phase, name, view):
        new = super().on_event(phase, name, view)
        return Phase("slip") if new.name == "transition" else new


def main():
    variants = {"fig4 (default)": TwoPhase, "grid": GridDrop, "never": NeverDrop,
                "immediate": ImmediateDrop}
    paper = {1e-1: 127.33, 1e-3: 118.89, 1e-5: 114.67}
    print(f"{'eps_v':>7} {'variant':<15} {'delta(2 s) deg':>15} {'paper':>8}  events")
    for eps in paper:
        for label, cls in variants.items():
            sc = mf.scenes.build("sleeping-top", eps_v=eps)
            sc.placements[0].law = cls(mu_s=0.01, mu_k=0.009, eps_v=eps)
            res = mf.simulate(sc, 2.0, rtol=1e-10, atol=1e-10)
            kinds = ", ".join(f"{e.kind}@{e.t:.4f}" for e in res.events)
            print(f"{eps:7.0e} {label:<15} {res.delta_deg[-1, 0]:15.3f} {paper[eps]:8.2f}  {kinds}")


if __name__ == "__main__":
    main()
