"""Figures of the chapter "Can a real INS weigh the Earth?" (drawing only; the data come from
:mod:`gravalign.realins` and :mod:`gravalign.realins`).  Style: :func:`gravalign.figures.style`.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from gravalign.figures._style import PALETTE, style
from gravalign.units import ARCSEC, MGAL


def null_space_map(table, variant: str = "derived-gradient"):
    """Which states take part in the unobservable directions, per aid configuration (one variant).

    Cell value: the number of null-space directions the state takes part in; the rank on the right.

    Parameters
    ----------
    table : AidTable
        From :func:`gravalign.realins.aid_table` (with ranks).
    variant : str
        Model variant shown.

    Returns
    -------
    matplotlib.figure.Figure
        States x configurations.
    """
    rows = [r for r in table.rows if r.variant == variant]
    states = [f"{g}{i}" for g in ("dq", "dp", "beta", "g", "v", "f") for i in (1, 2, 3)]
    M = np.array([[sum(1 for d in r.null_space if s in d) for s in states] for r in rows])
    with style():
        fig, ax = plt.subplots(figsize=(8.5, 0.42 * len(rows) + 1.4))
        ax.imshow(M, cmap="Blues", vmin=0, vmax=max(2, M.max()), aspect="auto")
        ax.set_xticks(range(len(states)), states, rotation=90)
        ax.set_yticks(range(len(rows)), [r.config for r in rows])
        ax.grid(False)
        for i, r in enumerate(rows):
            ax.text(len(states) - 0.3, i, f" rank {r.rank}/{r.n}", va="center", ha="left", fontsize=9)
            for j in range(len(states)):
                if M[i, j]:
                    ax.text(
                        j,
                        i,
                        str(M[i, j]),
                        ha="center",
                        va="center",
                        fontsize=8,
                        color="white" if M[i, j] > 1 else "black",
                    )
        ax.set_xlim(-0.5, len(states) + 2.2)
        ax.set_title(f"states in the unobservable directions (count of directions), model {variant!r}")
    return fig


def table_bars(table, variant: str = "derived-gradient", hours: float = 24.0, target: float = 1e-6):
    """sigma(g1), sigma(g2), sigma(g3) at ``hours`` per aid configuration (mGal, log), with sigma^f
    and the target.

    Parameters
    ----------
    table : AidTable
        From :func:`gravalign.realins.aid_table`.
    variant : str
        Model variant shown.
    hours : float
        T, h (one of ``table.hours``).
    target : float
        sigma(g) target, m/s^2.

    Returns
    -------
    matplotlib.figure.Figure
        Grouped bars, mGal, log.
    """
    rows = [r for r in table.rows if r.variant == variant]
    x = np.arange(len(rows))
    with style():
        fig, ax = plt.subplots(figsize=(8.5, 3.8))
        for i in range(3):
            ax.bar(
                x + (i - 1) * 0.27,
                [r.sigma_g[hours][i] / MGAL for r in rows],
                0.27,
                color=PALETTE[i],
                label=f"σ(g{i + 1})",
            )
        ax.axhline(table.sigma_f / MGAL, color="k", ls="--", lw=1, label="σ$^f$ (accelerometer)")
        ax.axhline(target / MGAL, color=PALETTE[3], ls=":", lw=1.5, label=f"target {target / MGAL:g} mGal")
        ax.set_yscale("log")
        ax.set_xticks(x, [r.config for r in rows], rotation=25, ha="right")
        ax.set_ylabel(f"σ at {hours:g} h, mGal")
        ax.set_title(f"what each aid buys, model {variant!r}")
        ax.legend(ncol=2)
    return fig


def pair_plot(study, title: str = ""):
    """sigma of two states (the second scaled) and their correlation coefficient over time.

    Parameters
    ----------
    study : PairStudy
        From :func:`gravalign.realins.pair_study`.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        sigma (SI) and correlation against time.
    """
    th = study.t / 3600
    with style():
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.4))
        for k, lab in enumerate(study.sigma_first):
            ax.loglog(th[1:], study.sigma_first[lab][1:] / MGAL, color=PALETTE[k], label=f"σ({study.first}): {lab}")
            sc = "|G0| " if study.scale != 1 else ""
            ax.loglog(
                th[1:],
                study.sigma_second[lab][1:] / MGAL,
                color=PALETTE[k],
                ls="--",
                label=f"{sc}σ({study.second}): {lab}",
            )
            bx.semilogx(th[1:], study.corr[lab][1:], color=PALETTE[k], label=lab)
        ax.set_xlabel("t, h")
        ax.set_ylabel("mGal")
        ax.legend(fontsize=7)
        bx.set_xlabel("t, h")
        bx.set_ylabel(f"correlation of {study.first} and {study.second}")
        bx.set_ylim(-1.05, 1.05)
        bx.legend(fontsize=8)
        fig.suptitle(title or f"{study.first} and {study.second}, model {study.variant!r}")
    return fig


def design_plot(attitude, dwell, target: float = 1e-6, sigma_f: float = 1e-6):
    """sigma(g_horizontal), sigma(g_vertical) at T against attitude-reference sigma and dwell.

    Parameters
    ----------
    attitude : DesignSweep
        From :func:`gravalign.realins.design_sweep`.
    dwell : DesignSweep
        From :func:`gravalign.realins.dwell_sweep`.
    target : float
        sigma(g) target, m/s^2.
    sigma_f : float
        Accelerometer sigma, m/s^2.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, log-log.
    """
    with style():
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.5, 3.8))
        for k, lab in enumerate(attitude.horizontal):
            ax.loglog(
                attitude.x, attitude.horizontal[lab] / MGAL, "o-", ms=3, color=PALETTE[k], label=f"horizontal, {lab}"
            )
            ax.loglog(
                attitude.x, attitude.vertical[lab] / MGAL, "s--", ms=3, color=PALETTE[k], label=f"vertical, {lab}"
            )
        for lab in dwell.horizontal:
            bx.semilogy(dwell.x, dwell.horizontal[lab] / MGAL, "o-", ms=3, color=PALETTE[2], label=f"horizontal, {lab}")
            bx.semilogy(dwell.x, dwell.vertical[lab] / MGAL, "s--", ms=3, color=PALETTE[2], label=f"vertical, {lab}")
        for a in (ax, bx):
            a.axhline(target / MGAL, color=PALETTE[3], ls=":", lw=1.5, label=f"target {target / MGAL:g} mGal")
            a.axhline(sigma_f / MGAL, color="k", ls="--", lw=0.8, label="σ$^f$")
            a.set_ylabel(f"σ(g) at {attitude.hours:g} h, mGal")
        ax.set_xlabel(attitude.parameter)
        bx.set_xlabel(dwell.parameter)
        ax.legend(fontsize=7)
        bx.legend(fontsize=7)
        fig.suptitle(f"experiment design, model {attitude.variant!r}")
    return fig


def peer_plot(peer):
    """Position errors of the peer mechanisation (inu) against the linear predictions, per case.

    Parameters
    ----------
    peer : PeerComparison
        From :func:`gravalign.realins.inu_comparison`.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per case, position errors (m) against time.
    """
    cases = list(peer.cases)
    with style():
        fig, axes = plt.subplots(1, len(cases), figsize=(3.4 * len(cases), 3.2), squeeze=False)
        for ax, c in zip(axes[0], cases):
            th = peer.t / 3600
            j = peer.component[c]
            ax.plot(th, peer.peer_dq[c][:, j], "k", lw=2.5, alpha=0.5, label="inu (peer)")
            for k, (v, y) in enumerate(peer.linear_dq[c].items()):
                ax.plot(th, y[:, j], color=PALETTE[k], lw=1, ls="-" if k == 0 else "--", label=f"linear: {v}")
            ax.set_title(f"{c}: position error {('east', 'north', 'up')[j]}")
            ax.set_xlabel("t, h")
            ax.set_ylabel("m")
            ax.legend(fontsize=7)
    return fig


def sensitivity_plot(result):
    """Which assumption decides the real-INS answer: one horizontal bar per change (log x, mGal).

    Two panels, sigma(g_h) = max(sigma(g1), sigma(g2)) and sigma(g3) at the horizon; the
    baseline (the solved design) and the target as vertical lines; a prior-limited sigma
    hatched and labelled "(prior)"; the tide bar (an estimate bias, not a sigma) in its own colour.

    Parameters
    ----------
    result : Sensitivity
        From :func:`gravalign.realins.sensitivity`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    bars = list(result.bars)
    base = result.bar("baseline")
    with style():
        fig, axes = plt.subplots(1, 2, figsize=(10.5, 0.36 * len(bars) + 1.6), sharey=True)
        y = np.arange(len(bars))[::-1]
        for ax, comp, title in ((axes[0], "h", "σ(g_h) = max σ(g1), σ(g2)"), (axes[1], "v", "σ(g3)")):
            vals = [getattr(b, f"bias_{comp}") if b.is_bias else getattr(b, f"sigma_{comp}") for b in bars]
            vals = np.array(vals) / MGAL
            for yi, b, v in zip(y, bars, vals):
                lim = (not b.is_bias) and getattr(b, f"prior_limited_{comp}")
                col = PALETTE[3] if b.is_bias else (PALETTE[1] if lim else PALETTE[0])
                ax.barh(yi, v, color=col, hatch="//" if lim else None, edgecolor="black", linewidth=0.4)
                ax.text(
                    v,
                    yi,
                    f" {v:.3g}" + (" (prior)" if lim else "") + (" bias" if b.is_bias else ""),
                    va="center",
                    fontsize=8,
                )
            ax.axvline(result.target / MGAL, color="black", ls="--", lw=1, label="target")
            ax.axvline(getattr(base, f"sigma_{comp}") / MGAL, color=PALETTE[2], ls=":", lw=1.2, label="baseline")
            ax.set_xscale("log")
            lo, hi = np.nanmin(vals[vals > 0]), np.nanmax(vals)
            ax.set_xlim(lo / 3, hi * 30)
            ax.set_xlabel("mGal at the horizon")
            ax.set_title(title)
        axes[0].set_yticks(y, [b.label for b in bars])
        axes[0].legend(loc="lower right", fontsize=8)
        fig.suptitle(
            f"one assumption at a time: {result.setup.get('rotation')}, reference "
            f"{result.attitude_sigma / ARCSEC:.3g}″, {result.setup.get('hours'):g} h"
        )
    return fig


def tradeoff_plot(trade):
    """The largest white sigma of the reference against one other source (a design trade-off).

    Parameters
    ----------
    trade : TradeOff or dict of label -> TradeOff
        From :func:`gravalign.realins.tradeoff` (or ``robust_design(...).tradeoff``); several, of
        one source, for one curve each (e.g. one per schedule).

    Returns
    -------
    matplotlib.figure.Figure
        White sigma (arcsec) against the source's sigma (arcsec for angles, ppm for scale
        factors, mGal for accelerations), the largest value of each curve marked.
    """
    from gravalign.case import ERROR_SOURCES
    from gravalign.units import PPM

    trades = trade if isinstance(trade, dict) else {"": trade}
    for t in trades.values():
        if not hasattr(t, "attitude_sigma") or not hasattr(t, "largest"):
            raise ValueError(f"trade must be a TradeOff (gravalign.realins.tradeoff), got {type(t).__name__}")
    sources = {t.source for t in trades.values()}
    if len(sources) != 1:
        raise ValueError(f"trade: the curves must vary one source, got {sorted(sources)}")
    first = next(iter(trades.values()))
    unit = ERROR_SOURCES.get(first.source, ("", ""))[1]
    k, xu = {"rad": (1 / ARCSEC, "″"), "1": (1 / PPM, "ppm"), "m/s^2": (1 / MGAL, "mGal")}.get(unit, (1.0, unit))
    with style():
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        for n, (label, t) in enumerate(trades.items()):
            x = np.array(t.values) * k
            y = np.array(t.attitude_sigma) / ARCSEC
            c = PALETTE[n % len(PALETTE)]
            ax.plot(x, y, "o-", color=c, label=label or "largest white σ meeting the target")
            if np.isfinite(t.largest):
                ax.axvline(
                    t.largest * k,
                    color=c if label else PALETTE[3],
                    ls=":",
                    lw=1.5,
                    label=f"largest {t.source}{' ' + label if label else ''} (perfect reference): {t.largest * k:.3g}"
                    + ("″" if xu == "″" else f" {xu}"),
                )
        ax.set_xlabel(f"{first.source} σ ({xu})")
        ax.set_ylabel("reference white σ (″)")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=7, loc="upper right")
        where = "" if len(trades) > 1 else f", {first.setup.get('rotation', '')}"
        ax.set_title(f"trade-off at {first.target / MGAL:g} mGal{where}", fontsize=9)
    return fig
