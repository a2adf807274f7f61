"""The reproduction report: one row per claim of the paper, with the number this book computes
and a verdict chosen by a stated rule from those numbers (never typed beside them).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gravalign._discretisation import discrete_model
from gravalign._params import Experiment
from gravalign._prior import Prior
from gravalign.aids import aided_prior
from gravalign.conditioning import condition_curve, float64_condition
from gravalign.derivation import compare_with_variant
from gravalign.kalman import PRIOR_SCALE, covariance_run, marks_from_runs
from gravalign.observability import observability
from gravalign.realins import CONFIGS, run_config
from gravalign.simulation import convergence_study
from gravalign.table import Table
from gravalign.units import MGAL

__all__ = ["Claim", "claims", "confirmation_verdicts", "readme_table", "report_table"]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper: what the book computes and the verdict its rule gives.

    Attributes
    ----------
    claim : str
    evidence : str
        The numbers, as computed.
    verdict : str
    rule : str
        How the verdict follows from the numbers.
    chapter : str
        Where the evidence is developed.
    numbers : dict
        The key numbers behind the evidence, by name (SI unless the name says otherwise).
    """

    claim: str
    evidence: str
    verdict: str
    rule: str
    chapter: str
    numbers: dict = field(default_factory=dict)


def _join(xs, fmt):
    return ", ".join(format(x, fmt) for x in xs)


def claims(exp: Experiment | None = None) -> list:
    """Every claim of the paper with its evidence and verdict (about 30 s on 2 cores).

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.

    Returns
    -------
    list of Claim
        In the paper's order.
    """
    exp = exp or Experiment.paper()
    out = []
    dpaper = compare_with_variant(exp, "paper", gravity="true-position")
    dderived = compare_with_variant(exp, "derived")
    slope_d, slope_p = convergence_study(exp, "derived").slope, convergence_study(exp, "paper").slope
    nF = len(dpaper["F"])
    out.append(
        Claim(
            "Eq. (3), the linear error equations",
            f"sympy linearisation of the nonlinear INS: {nF} entries of F differ",
            "reproduced" if nF == 0 else "**contradicted**",
            "reproduced iff no entry of F differs from the sympy linearisation",
            "derivation.md",
        )
    )
    nd = len(dderived["H"]) + len(dderived["E"])
    sign_error = (
        bool(dpaper["H"]) and bool(dpaper["E"]) and nd == 0 and abs(slope_d - 2) < 0.1 and abs(slope_p - 1) < 0.1
    )
    out.append(
        Claim(
            "Eq. (4), the residuals",
            f"entries of H that differ: {', '.join(f'({r}, {c})' for r, c, *_ in dpaper['H'])}; "
            f"of the noise map: {len(dpaper['E'])}; derived variant: {nd} differences; "
            f"nonlinear-vs-linear remainder slope {slope_d:.2f} (derived) vs {slope_p:.2f} (printed)",
            "**contradicted** in the signs of Wβ and of ε^p = Ωε^q" if sign_error else "reproduced",
            "contradicted iff the printed H and noise map differ, the derived ones do not, and the "
            "remainder slopes are 2 (derived) and 1 (printed)",
            "derivation.md",
        )
    )
    o45, o90 = (
        observability(exp.replace(latitude=45.0), warn=False),
        observability(exp.replace(latitude=90.0), warn=False),
    )
    od = observability(exp.replace(latitude=45.0, variant="derived"), warn=False)
    o2d = observability(exp.replace(latitude=45.0, dims=2), warn=False)
    holds_printed = o45.full and not o90.full
    out.append(
        Claim(
            "Observability full except at the poles (3D)",
            f"printed model: rank {o45.rank}/18 at 45°, {o90.rank}/18 at 90°; "
            f"derived signs: rank {od.rank}/18 at 45°, g1 estimable: {od.g_estimable['g1']}",
            ("reproduced for the printed model" if holds_printed else "**contradicted** for the printed model")
            + (
                "; **contradicted** for the derived signs — it rests on the printed sign of Wβ, "
                "and so on eq. (4), not on eq. (5)"
                if not od.full
                else "; reproduced for the derived signs"
            ),
            "reproduced iff rank 18 at 45° and below 18 at the pole",
            "observability.md",
        )
    )
    lost2 = [k for k, v in o2d.g_estimable.items() if not v]
    out.append(
        Claim(
            "The same holds for the 2D variant",
            f"printed 2D model: rank {o2d.rank}/14 at 45°",
            "reproduced"
            if o2d.full
            else f"**contradicted**: {o2d.n - o2d.rank} direction(s) unobservable; "
            + (f"{', '.join(lost2)} not estimable" if lost2 else "g1, g2 still estimable"),
            "reproduced iff rank 14 at 45°",
            "observability.md",
        )
    )
    c = condition_curve(exp, N=[10, 100, 2000])
    below = all(b < a for a, b in zip(c.original, c.normalised))
    out.append(
        Claim(
            "Fig. 1: μ(N) large, curve 2 below curve 1",
            f"lg μ(10, 100, 2000) = {_join(c.original, '.2f')} (1); {_join(c.normalised, '.2f')} (2)",
            "reproduced (shape); the printed values are not legible" if below else "**contradicted**",
            "reproduced iff curve 2 lies below curve 1 at every N",
            "conditioning.md",
        )
    )
    f = float64_condition(exp, [10, 100, 2000])
    ok = {k: [abs(x - y) < 0.05 for x, y in zip(getattr(f, k), c.original)] for k in ("svd", "qr", "normal")}
    out.append(
        Claim(
            "Double precision is insufficient (model (7))",
            f"float64 SVD: lg μ = {_join(f.svd, '.2f')}; normal equations: {_join(f.normal, '.2f')}",
            "reproduced with caveat: true for normal equations, false for QR and SVD"
            if all(ok["svd"]) and all(ok["qr"]) and not all(ok["normal"])
            else "see the conditioning chapter",
            "float64 agrees when within 0.05 of the 50-digit lg μ",
            "conditioning.md",
        )
    )
    dm = discrete_model(exp)
    P0 = Prior().covariance(exp, dm.state_names)
    ref = covariance_run(dm, P0, 1440, form="mp50")
    sq = covariance_run(dm, P0, 1440, form="sqrt")
    cv = covariance_run(dm, P0, 1440, form="conventional", on_failure="stop")
    rel_sq = float(np.max(np.abs(sq.sigma - ref.sigma) / ref.sigma))
    out.append(
        Claim(
            "The Kalman filter needs 50 digits",
            f"square root vs 50 digits over 8 h: max rel. diff {rel_sq:.1e}; "
            f"conventional form breaks at cycle {cv.failed_at}",
            "reproduced with caveat: true for the conventional form only"
            if rel_sq < 1e-6 and cv.failed_at
            else "see the Kalman chapter",
            "a form needs more digits iff it breaks down or departs from 50 digits by > 1e-6",
            "kalman.md",
        )
    )
    full = covariance_run(dm, P0, 4320)
    sg = full.sigma_of("g1", "g2", "g3")
    at_sf = np.allclose(sg, exp.sensors.sig_f, rtol=0.5)
    out.append(
        Claim(
            "Figs. 2–7: the anomaly is estimated",
            f"σ(g_i) at 24 h = {_join(sg, '.2e')} m/s²",
            "reproduced with caveat: σ(g) is limited by σ^f of the accelerometers; it rests on eq. (5) "
            "(gravity at the true position), see the real-INS chapter"
            if at_sf
            else "reproduced",
            "caveat iff σ(g) is within 50 % of σ^f",
            "kalman.md",
        )
    )
    dm2 = discrete_model(exp.replace(dims=2))
    full2 = covariance_run(dm2, Prior().covariance(exp, dm2.state_names), 4320)
    s2 = full2.sigma_of("g1", "g2")
    out.append(
        Claim(
            "2D variant estimates g1, g2",
            f"σ(g1), σ(g2) at 24 h = {_join(s2, '.2e')} m/s²",
            "reproduced" if np.all(s2 < 0.01 * Prior().g) else "**contradicted**",
            "reproduced iff σ falls below 1 % of its prior",
            "kalman.md",
        )
    )
    out.append(_real_ins_claim(exp))
    return out


def _real_ins_claim(exp: Experiment) -> Claim:
    """The open question: what an INS that can be built gets with GNSS alone (gravity at its
    computed position, ``derived-gradient``), against the accelerometers' sigma^f.
    """
    m, P0, run = run_config(exp, "derived-gradient", CONFIGS["gnss"], hours=24.0)
    sg = run.sigma_of("g1", "g2", "g3")
    # the data or the prior? the same run with the initial-condition prior widened (kalman.prior_limits)
    P0s = aided_prior(exp, m.state_names, Prior().scaled(np.sqrt(PRIOR_SCALE)), (), variant="derived-gradient")
    lim = marks_from_runs(
        ["g1", "g2", "g3"], sg, covariance_run(m, P0s, len(run.t) - 1).sigma_of("g1", "g2", "g3")
    ).limited
    marked = [f"{x / MGAL:.3g}" + (" (prior)" if lim[f"g{i + 1}"] else "") for i, x in enumerate(sg)]
    o = observability(exp.replace(variant="derived-gradient"), warn=False)
    lost = [k for k, v in o.g_estimable.items() if not v]
    sf = max(exp.sensors.sig_f)
    ok = bool(np.all(sg <= 2 * sf)) and not lost and not any(lim.values())
    return Claim(
        "3D gravimetry during alignment (what a real INS gets: gravity at its computed position, GNSS only, 24 h)",
        f"σ(g_i) = {', '.join(marked)} mGal ('(prior)': the prior's echo, not a result); "
        f"rank {o.rank}/{o.n}; not estimable: {', '.join(lost) or 'none'}",
        "reproduced"
        if ok
        else "**contradicted** without eq. (5): the horizontal anomaly is "
        "tied to the tilt, its σ is the position prior's echo and the east component is lost; it "
        "takes an attitude reference tied to the geodetic frame (see the real-INS chapter)",
        "reproduced iff every σ(g_i) is within 2 σ^f, decided by the data, and every g_i is estimable",
        "real_ins.md",
        {
            "sigma_g": sg.tolist(),
            "rank": o.rank,
            "lost": lost,
            "prior_limited": [bool(lim[f"g{i}"]) for i in (1, 2, 3)],
        },
    )


def report_table(rows) -> Table:
    """The claims as a table with links to the chapters.

    Parameters
    ----------
    rows : sequence of Claim
        From :func:`claims`.

    Returns
    -------
    Table
        Claim, evidence, verdict with a link to the chapter.
    """
    return Table(
        ("claim of the paper", "this book", "verdict"),
        [(r.claim, r.evidence, f"{r.verdict} ([{r.chapter[:-3]}]({r.chapter}))") for r in rows],
    )


def readme_table(claim_list: list) -> str:
    """The README's table of the paper's claims and this project's verdicts: each claim, its verdict
    and the chapter of its evidence, from :func:`claims` (a test keeps the README equal to it).

    Parameters
    ----------
    claim_list : list of Claim

    Returns
    -------
    str
        Markdown.
    """
    rows = [(c.claim, c.verdict, c.chapter.removesuffix(".md")) for c in claim_list]
    return Table(("the paper's claim", "verdict", "chapter"), rows).markdown()


def confirmation_verdicts() -> None:
    """Glue the verdicts of the real-INS chapter's stored Monte Carlo of its robust design for this
    page: ``rc_coarse_verdict`` and ``rc_default_verdict`` (Markdown; the chapter checks the store
    against its design, :func:`gravalign.lessons.real_ins.confirmation_numbers`).
    """
    from gravalign.lessons.real_ins import stored_confirmation
    from gravalign.lessons.show import values

    st = stored_confirmation()
    values({f"rc_{k.split('-')[0]}_verdict": v["monte_carlo"]["verdict"] for k, v in st.items()})
