"""The paper's figures (Fig. 1, Figs. 2-7) and the model picture, made by the library so that
book, tests and CLI draw the same.

One shared style (:func:`gravalign.plotstyle.style`): a colour-blind-safe palette (Okabe-Ito),
units on every axis, components numbered 1, 2, 3 as in the paper.  The figures of the book's own
studies are in :mod:`gravalign.figures_study` and available here too.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from gravalign.figures_study import (conditioning_over_plot, convergence_plot, error_budget_plot,  # noqa: F401
                            latitude_sweep_plot, nees_nis_plot, schuler_comparison, second_order_plot,
                            singular_value_vs_latitude)
from gravalign.params import Experiment
from gravalign.plotstyle import PALETTE, style
from gravalign.precision import to_float

__all__ = ["PALETTE", "style", "model_structure", "caption", "fig1", "fig_errors", "fig_sigmas", "FIGURE_NUMBERS",
           "singular_value_vs_latitude", "convergence_plot", "schuler_comparison", "latitude_sweep_plot",
           "nees_nis_plot", "second_order_plot", "error_budget_plot", "conditioning_over_plot"]

def caption(exp: Experiment, **extra) -> str:
    """The parameters of a figure, for its caption.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, GNSS, step, variant, dims.
    **extra
        Further ``name = value`` items.

    Returns
    -------
    str
        Comma-separated ``name = value`` items, SI units.
    """
    s, g = exp.sensors, exp.gnss
    parts = [f"phi = {exp.site.latitude:g} deg", f"h = {exp.h:g} s", f"sigma_q = {g.sigma_q[0]:g} m",
             f"lam_v = {s.lam_v[0]:g} 1/s", f"sig_v = {s.sig_v[0]:g} rad/s",
             f"lam_f = {s.lam_f[0]:g} 1/s", f"sig_f = {s.sig_f[0]:g} m/s^2",
             f"variant = {exp.variant}", f"{exp.dims}D"]
    parts += [f"{k} = {v}" for k, v in extra.items()]
    return ", ".join(parts)


def _wrapped(exp: Experiment) -> str:
    import textwrap
    return "\n" + "\n".join(textwrap.wrap(caption(exp), 95))


def model_structure(exp: Experiment):
    """Log-magnitude picture of F and H of eqs. (3)-(6): which state drives which.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, variant, dims.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, lg ``|F|`` and lg ``|H|``.
    """
    from gravalign.model import continuous_model
    m = continuous_model(exp)
    with style():
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), gridspec_kw={"width_ratios": [18, 7]})
        for ax, A, title, rows in ((axes[0], m.F, "F (state derivative <- state)", m.state_names),
                                   (axes[1], m.H.T, "H^T (state -> residual)", m.state_names)):
            A = np.abs(to_float(A))
            with np.errstate(divide="ignore"):
                L = np.where(A > 0, np.log10(A), np.nan)
            im = ax.imshow(L, cmap="viridis", vmin=-7, vmax=7)
            ax.set_title(title)
            ax.set_yticks(range(len(rows)), rows, fontsize=7)
            cols = m.state_names if A.shape[1] == m.n else m.meas_names
            ax.set_xticks(range(len(cols)), cols, rotation=90, fontsize=7)
            ax.grid(False)
        fig.colorbar(im, ax=axes, shrink=0.8, label="log10 |entry| (SI units)")
        fig.suptitle(f"Structure of the error model, {exp.variant}, {exp.dims}D, phi = {exp.site.latitude:g} deg")
    return fig


# ----------------------------------------------------------------------------- Fig. 1
def fig1(res, f64=None, title: str | None = None):
    """Fig. 1: lg mu(N) of the operator of eq. (7); curve 1 original, curve 2 column-normalised.

    ``res`` is a :class:`~gravalign.conditioning.ConditioningResult`; ``f64`` optionally the
    output of :func:`~gravalign.conditioning.float64_condition` (markers).

    Parameters
    ----------
    res : ConditioningResult
        ``N`` (k,), ``original`` and ``normalised`` (k,) lg mu.
    f64 : dict or result of float64_condition, optional
        float64 SVD values, drawn as markers.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
        lg mu against N (log).
    """
    with style():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        N = np.array(res.N)
        ax.plot(N, res.original, color=PALETTE[0], label="1: original operator")
        ax.plot(N, res.normalised, color=PALETTE[1], label="2: column-normalised")
        if f64 is not None:
            for key, mk, c in (("svd", "o", PALETTE[2]), ("qr", "x", PALETTE[3]), ("normal", "s", PALETTE[4])):
                vals = np.array(getattr(f64, key), dtype=float)
                vals = np.where(np.isfinite(vals), vals, np.nan)
                ax.plot(f64.N, vals, mk, color=c, mfc="none", label=f"float64 {key} (curve 1)")
        ax.set_xscale("log")
        ax.set_xlabel("number of cycles N (T = N h)")
        ax.set_ylabel("lg mu(N)")
        ax.set_title(title or f"Fig. 1: condition number of model (7), h = {res.h:g} s, "
                              f"phi = {res.latitude:g} deg, {res.dps} digits, {res.variant}")
        ax.axhline(16, color="0.4", ls=":", lw=1)
        ax.text(N[-1], 16.2, "1/eps(float64)", ha="right", fontsize=8, color="0.3")
        ax.legend(loc="lower left", fontsize=8)
    return fig


# ------------------------------------------------------------------------- Figs. 2-7
_GROUPS = {"g": ("g", "m/s^2", "Delta g_i"), "dq": ("dq", "m", "Delta q_i"), "beta": ("beta", "rad", "Delta beta_i")}
FIGURE_NUMBERS = {"g": (2, 5), "dq": (3, 6), "beta": (4, 7)}


def fig_errors(t, err, sigma, names, group: str, exp: Experiment | None = None):
    """Figs. 2-4: estimation errors of one realisation with +-sigma envelopes (components 1..3).

    Parameters
    ----------
    t : (K+1,) array
        Times, s.
    err : (K+1, n) array
        Estimation errors, SI.
    sigma : (K+1, n) array
        Filter standard deviations, SI.
    names : sequence of str
        The n state names.
    group : str
        ``"g"``, ``"dq"`` or ``"beta"``.
    exp : Experiment, optional
        For the caption.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels, components 1..3.
    """
    prefix, unit, sym = _GROUPS[group]
    with style():
        fig, axes = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True)
        for ax, i in zip(axes, (1, 2, 3)):
            nm = f"{prefix}{i}"
            if nm not in names:
                ax.text(0.5, 0.5, f"{nm}: not a state of the 2D model", ha="center", transform=ax.transAxes)
                continue
            j = names.index(nm)
            th = np.asarray(t) / 3600
            ax.plot(th, err[:, j], color=PALETTE[i - 1], lw=0.8, label=f"{i}: error")
            ax.fill_between(th, -sigma[:, j], sigma[:, j], color=PALETTE[i - 1], alpha=0.15, label="+-sigma")
            ax.set_ylabel(f"{sym[:-2]}_{i} [{unit}]")
            ax.set_ylim(*(np.array([-4, 4]) * np.nanmedian(sigma[len(sigma) // 10:, j])))
            ax.legend(loc="upper right", ncol=2)
        axes[-1].set_xlabel("time [h]")
        fig.suptitle(f"Fig. {FIGURE_NUMBERS[group][0]}: errors {sym}" + (_wrapped(exp) if exp else ""), fontsize=9)
    return fig


def fig_sigmas(t, sigma, names, group: str, exp: Experiment | None = None, extra: dict | None = None):
    """Figs. 5-7: sigma of the estimates over time, log axes, curves numbered by component.

    ``extra`` maps a label to another sigma array of the same shape (drawn dashed).

    Parameters
    ----------
    t : (K+1,) array
        Times, s.
    sigma : (K+1, n) array
        Filter standard deviations, SI.
    names : sequence of str
        The n state names.
    group : str
        ``"g"``, ``"dq"`` or ``"beta"``.
    exp : Experiment, optional
        For the caption.
    extra : dict, optional
        Label -> (K+1, n) sigma array.

    Returns
    -------
    matplotlib.figure.Figure
        sigma against time (log-log).
    """
    prefix, unit, sym = _GROUPS[group]
    with style():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        th = np.asarray(t)[1:] / 3600
        for i in (1, 2, 3):
            nm = f"{prefix}{i}"
            if nm in names:
                j = names.index(nm)
                ax.loglog(th, sigma[1:, j], color=PALETTE[i - 1], label=f"{i}")
                for lab, s2 in (extra or {}).items():
                    ax.loglog(th, s2[1:, j], color=PALETTE[i - 1], ls="--", lw=1, label=f"{i} ({lab})")
        ax.set_xlabel("time [h]")
        ax.set_ylabel(f"sigma of {prefix}_i [{unit}]")
        ax.legend(title="component", ncol=2)
        ax.set_title(f"Fig. {FIGURE_NUMBERS[group][1]}: RMS error of the {prefix}_i estimates" + (_wrapped(exp) if exp else ""), fontsize=9)
    return fig
