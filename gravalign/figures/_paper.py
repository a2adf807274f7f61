"""The paper's figures (Fig. 1, Figs. 2-7) and the model picture, made by the library so that
book, tests and CLI draw the same.

One shared style (:func:`gravalign.figures.style`): a colour-blind-safe palette (Okabe-Ito),
units on every axis, components numbered 1, 2, 3 as in the paper.  The figures of the book's own
studies are in :mod:`gravalign.figures` and available here too.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from gravalign._frames import columns
from gravalign._model import continuous_model
from gravalign._params import Experiment, check_experiment
from gravalign._precision import to_float
from gravalign.figures._style import PALETTE, style
from gravalign.units import BOOK_UNITS, UNIT_FACTORS
from gravalign.validation import check_choice, check_names, check_real_array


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
    check_experiment(exp)
    s, g = exp.sensors, exp.gnss
    parts = [
        f"phi = {exp.site.latitude:g} deg",
        f"h = {exp.h:g} s",
        f"sigma_q = {g.sigma_q[0]:g} m",
        f"lam_v = {s.lam_v[0]:g} 1/s",
        f"sig_v = {s.sig_v[0]:g} rad/s",
        f"lam_f = {s.lam_f[0]:g} 1/s",
        f"sig_f = {s.sig_f[0]:g} m/s^2",
        f"variant = {exp.variant}",
        f"{exp.dims}D",
    ]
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
    m = continuous_model(exp)
    with style():
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), gridspec_kw={"width_ratios": [18, 7]})
        for ax, A, title, rows in (
            (axes[0], m.F, "F (state derivative <- state)", m.state_names),
            (axes[1], m.H.T, "H^T (state -> residual)", m.state_names),
        ):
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
        ax.set_title(
            title
            or f"Fig. 1: condition number of model (7), h = {res.h:g} s, "
            f"phi = {res.latitude:g} deg, {res.dps} digits, {res.variant}"
        )
        ax.axhline(16, color="0.4", ls=":", lw=1)
        ax.text(N[-1], 16.2, "1/eps(float64)", ha="right", fontsize=8, color="0.3")
        ax.legend(loc="lower left", fontsize=8)
    return fig


# ------------------------------------------------------------------------- Figs. 2-7
_GROUPS = {"g": ("g", "m/s^2", "Delta g_i"), "dq": ("dq", "m", "Delta q_i"), "beta": ("beta", "rad", "Delta beta_i")}
FIGURE_NUMBERS = {"g": (2, 5), "dq": (3, 6), "beta": (4, 7)}


def _book_axis(ax, group: str, label: str) -> None:
    """A right-hand axis in the book's unit (:data:`gravalign.units.BOOK_UNITS`: mGal for g,
    arcsec for beta) beside the paper's SI, where the two differ: the same curves read in the
    units of every table of the book.
    """
    unit = BOOK_UNITS[group]
    scale = UNIT_FACTORS[unit]
    if scale != 1.0:
        sec = ax.secondary_yaxis("right", functions=(lambda y: y / scale, lambda y: y * scale))
        sec.set_ylabel(f"{label} [{unit}]")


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
    t, names, group, arrays = _check_series(t, names, group, exp, err=err, sigma=sigma)
    err, sigma = arrays["err"], arrays["sigma"]
    prefix, unit, sym = _GROUPS[group]
    with style():
        fig, axes = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True)
        for ax, i in zip(axes, (1, 2, 3)):
            nm = f"{prefix}{i}"
            if nm not in names:
                ax.text(0.5, 0.5, f"{nm}: not a state of the 2D model", ha="center", transform=ax.transAxes)
                continue
            j = columns(names, (nm,))[0]
            th = np.asarray(t) / 3600
            ax.plot(th, err[:, j], color=PALETTE[i - 1], lw=0.8, label=f"{i}: error")
            ax.fill_between(th, -sigma[:, j], sigma[:, j], color=PALETTE[i - 1], alpha=0.15, label="+-sigma")
            ax.set_ylabel(f"{sym[:-2]}_{i} [{unit}]")
            _book_axis(ax, group, f"{sym[:-2]}_{i}")
            ax.set_ylim(*(np.array([-4, 4]) * np.nanmedian(sigma[len(sigma) // 10 :, j])))
            ax.legend(loc="upper right", ncol=2)
        axes[-1].set_xlabel("time [h]")
        fig.suptitle(f"Fig. {FIGURE_NUMBERS[group][0]}: errors {sym}" + (_wrapped(exp) if exp else ""), fontsize=9)
    return fig


def _check_series(t, names, group, exp, **arrays):
    """The arguments of a figure over time checked (USAGE.md's ranges): t (K+1,) real, names a
    sequence of state names, group a known one, each array (K+1, n) real (NaN allowed: the
    sigmas of a run stopped at a breakdown).
    """
    t = check_real_array("t", t)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 times (K+1,), got shape {t.shape}")
    names = check_names("names", names)
    group = check_choice("group", group, tuple(_GROUPS))
    if exp is not None:
        check_experiment(exp)
    out = {
        k: check_real_array(
            k,
            a,
            shape=(len(t), len(names)),
            labels=f"(K+1, n) = ({len(t)}, {len(names)}) (len(t), len(names))",
            allow_nan=True,
        )
        for k, a in arrays.items()
    }
    return t, names, group, out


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
    if extra is not None and not isinstance(extra, dict):
        raise ValueError(f"extra must be a dict: label -> (K+1, n) sigma array, or None, got {type(extra).__name__}")
    t, names, group, arrays = _check_series(
        t, names, group, exp, sigma=sigma, **{f"extra[{k!r}]": v for k, v in (extra or {}).items()}
    )
    sigma = arrays.pop("sigma")
    extra = {k: arrays[f"extra[{k!r}]"] for k in (extra or {})}
    prefix, unit, sym = _GROUPS[group]
    with style():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        th = np.asarray(t)[1:] / 3600
        for i in (1, 2, 3):
            nm = f"{prefix}{i}"
            if nm in names:
                j = columns(names, (nm,))[0]
                ax.loglog(th, sigma[1:, j], color=PALETTE[i - 1], label=f"{i}")
                for lab, s2 in (extra or {}).items():
                    ax.loglog(th, s2[1:, j], color=PALETTE[i - 1], ls="--", lw=1, label=f"{i} ({lab})")
        ax.set_xlabel("time [h]")
        ax.set_ylabel(f"sigma of {prefix}_i [{unit}]")
        _book_axis(ax, group, f"sigma of {prefix}_i")
        ax.legend(title="component", ncol=2)
        ax.set_title(
            f"Fig. {FIGURE_NUMBERS[group][1]}: RMS error of the {prefix}_i estimates" + (_wrapped(exp) if exp else ""),
            fontsize=9,
        )
    return fig
