"""Figures of the book, made by the library so that book, tests and CLI draw the same.

One shared style (:func:`style`): a colour-blind-safe palette (Okabe-Ito), units on every
axis, components numbered 1, 2, 3 as in the paper.
"""
from __future__ import annotations

import contextlib

import matplotlib

matplotlib.use("Agg") if matplotlib.get_backend().lower() in ("", "agg") else None
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .params import Experiment  # noqa: E402
from .precision import to_float  # noqa: E402

__all__ = ["PALETTE", "style", "model_structure", "caption"]

#: Okabe & Ito colour-blind-safe palette; components 1, 2, 3 use the first three.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")

_RC = {
    "axes.prop_cycle": matplotlib.cycler(color=PALETTE),
    "axes.grid": True, "grid.alpha": 0.3, "figure.dpi": 100, "savefig.dpi": 150,
    "font.size": 10, "axes.titlesize": 10, "legend.fontsize": 9, "figure.constrained_layout.use": True,
}


@contextlib.contextmanager
def style():
    """The book's matplotlib style, as a context manager."""
    with matplotlib.rc_context(_RC):
        yield


def caption(exp: Experiment, **extra) -> str:
    """The parameters of a figure, for its caption."""
    s, g = exp.sensors, exp.gnss
    parts = [f"phi = {exp.site.latitude:g} deg", f"h = {exp.h:g} s", f"sigma_q = {g.sigma_q[0]:g} m",
             f"lam_v = {s.lam_v[0]:g} 1/s", f"sig_v = {s.sig_v[0]:g} rad/s",
             f"lam_f = {s.lam_f[0]:g} 1/s", f"sig_f = {s.sig_f[0]:g} m/s^2",
             f"variant = {exp.variant}", f"{exp.dims}D"]
    parts += [f"{k} = {v}" for k, v in extra.items()]
    return ", ".join(parts)


def model_structure(exp: Experiment):
    """Log-magnitude picture of F and H of eqs. (3)-(6): which state drives which.

    Returns the matplotlib Figure.
    """
    from .model import continuous_model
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
