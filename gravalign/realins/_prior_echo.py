"""The prior's echo: sigma(g_h) of the realisable model with GNSS alone at 24 h is decided by the
prior, and closed forms say by how much (the real-INS chapter's table, checked by the tests).
"""

from __future__ import annotations

from dataclasses import dataclass

from gravalign._params import Experiment
from gravalign._prior import Prior
from gravalign.realins._configs import CONFIGS, run_config
from gravalign.table import Table
from gravalign.units import MGAL

__all__ = ["PriorEcho", "prior_echo"]


@dataclass(frozen=True)
class PriorEcho:
    """sigma(g_h) of the realisable model with GNSS alone, 24 h, against the prior that decides it.

    Attributes
    ----------
    dq0 : tuple of float
        Position priors sigma0(dq) of the independent prior, m.
    independent : tuple of float
        max(sigma(g1), sigma(g2)) at 24 h for each, m/s^2.
    independent_echo : tuple of float
        G sigma0(dq) / R for each (G = GM/R^2), m/s^2.
    beta0 : tuple of float
        Attitude priors sigma0(beta) of the consistent prior, rad.
    consistent : tuple of float
        max(sigma(g1), sigma(g2)) at 24 h for each, m/s^2.
    consistent_echo : tuple of float
        The two priors combined, (1/(G sigma0(beta))^2 + 1/sigma0(g)^2)^(-1/2), for each, m/s^2:
        the attitude prior's echo G sigma0(beta) where it is the smaller, the gravity prior
        sigma0(g) itself where that is (the default sigma0(beta) = 1e-3 rad).
    """

    dq0: tuple
    independent: tuple
    independent_echo: tuple
    beta0: tuple
    consistent: tuple
    consistent_echo: tuple

    def table(self) -> Table:
        """The two priors' rows: one number per cell, mGal."""
        rows = [
            ("independent, σ0(δq)", f"{d:g} m", f"{s / MGAL:.3g}", f"{e / MGAL:.3g}")
            for d, s, e in zip(self.dq0, self.independent, self.independent_echo)
        ]
        rows += [
            ("consistent, σ0(β)", f"{b:g} rad", f"{s / MGAL:.3g}", f"{e / MGAL:.3g}")
            for b, s, e in zip(self.beta0, self.consistent, self.consistent_echo)
        ]
        return Table(
            (
                "prior",
                "σ0",
                "σ(g_h) 24 h (mGal)",
                "echo of the prior (mGal): Gσ0(δq)/R, or Gσ0(β) and σ0(g) combined",
            ),
            rows,
        )

    def markdown(self) -> str:
        """:meth:`table` as Markdown."""
        return self.table().markdown()


def _gh(exp, prior):
    run = run_config(exp, "derived-gradient", CONFIGS["gnss"], 24.0, prior)[2]
    return float(max(run.sigma_of("g1", "g2")))


def prior_echo(exp: Experiment | None = None, dq0=(1.0, 10.0, 100.0), beta0=(1e-3, 1e-5)) -> PriorEcho:
    """GNSS-only sigma(g_h) at 24 h under the independent prior (several sigma0(dq)) and the
    consistent prior (several sigma0(beta)), next to the closed-form echoes G sigma0(dq)/R and
    (1/(G sigma0(beta))^2 + 1/sigma0(g)^2)^(-1/2) (the default sigma0(g) = 1e-3 m/s^2).

    Parameters
    ----------
    exp : Experiment, optional
        Default ``Experiment.paper()``.
    dq0 : sequence of float
        sigma0(dq), m.
    beta0 : sequence of float
        sigma0(beta), rad.

    Returns
    -------
    PriorEcho
    """
    exp = exp or Experiment.paper()
    R = exp.site.radius
    G = exp.site.gm / R**2
    ind = tuple(_gh(exp, Prior(dq=d)) for d in dq0)
    con = tuple(_gh(exp, Prior(beta=b, init="consistent")) for b in beta0)
    return PriorEcho(
        dq0=tuple(dq0),
        independent=ind,
        independent_echo=tuple(G * d / R for d in dq0),
        beta0=tuple(beta0),
        consistent=con,
        consistent_echo=tuple((1 / (G * b) ** 2 + 1 / Prior().g ** 2) ** -0.5 for b in beta0),
    )
