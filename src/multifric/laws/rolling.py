"""Rolling: no slip throughout, eqs (38)-(47), reporting cone exits (eq. 48)."""

from __future__ import annotations

from .base import STICK, EventSpec, FrictionLaw, Phase, cone_margin, stick_rows

__all__ = ["Rolling"]


class Rolling(FrictionLaw):
    """The contact point never slips, whatever force that takes.

    The law does not hide an instant where the required friction leaves the
    static cone ``sqrt(tau2^2 + tau3^2) <= mu_s tau1`` (eq. 48): each exit
    and re-entry is located and recorded as an event (``kind="cone_exit"``
    / ``"cone_enter"``, phase unchanged), and ``Result.max_cone_ratio``
    reports the largest ``|F_t| / (mu_s tau1)``.

    Parameters
    ----------
    mu_s : float, default inf
        Only used for the cone report; ``inf`` disables it.
    """

    name = "rolling"
    phases = (STICK,)

    def __init__(self, mu_s=float("inf"), mu_k=None):
        if mu_s == float("inf"):
            self.mu_s = self.mu_k = float("inf")
        else:
            super().__init__(mu_s, mu_k)

    def initial_phase(self, view) -> Phase:
        return Phase(STICK)

    def rows(self, phase, kin):
        return stick_rows(kin)

    def numeric_rows(self, phase):
        return ("stick",)

    def events(self, phase):
        if self.mu_s == float("inf"):
            return ()
        mu = self.mu_s
        f = lambda view: cone_margin(mu, view.tau)  # noqa: E731
        return (EventSpec("cone_exit", f, -1, ("cone", mu)),
                EventSpec("cone_enter", f, +1, ("cone", mu)))

    def on_event(self, phase, name, view):
        return phase  # a report, never a switch

    def cone_mu(self, phase):
        return float("inf")  # the required force may leave the cone: reported, not bounded
