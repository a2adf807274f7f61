"""Figures of the book's own studies (beyond Figs. 1-7): observability near the pole, the
linearisation check, the Schuler loop, latitude sweeps, Monte Carlo consistency, the second-order
vertical term, the error budget, conditioning over latitude and step.  Drawing only: the data
come from :mod:`gravalign.experiments`, :mod:`gravalign.lessons` and the library.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from gravalign.experiments import SweepPoint
from gravalign.figures._style import PALETTE, style
from gravalign.units import MGAL, UNIT_FACTORS
from gravalign.validation import RANGES, check_choice, check_instance, check_real_array, check_reals


def singular_value_vs_latitude(lats, svals, variant: str, dims: int):
    """Smallest column-normalised singular values of the observability operator vs latitude.

    Parameters
    ----------
    lats : (k,) array_like
        Latitudes, deg.
    svals : (k, m) array
        Smallest singular values at each latitude.
    variant : str
        Model variant (title).
    dims : int
        3 or 2 (title).

    Returns
    -------
    matplotlib.figure.Figure
        Singular values against latitude (log).
    """
    lats = np.array(check_reals("lats", lats, *RANGES["latitude"]))
    svals = check_real_array(
        "svals", svals, shape=(len(lats), None), labels=f"(k, m) = ({len(lats)}, m) (k = len(lats))", allow_nan=True
    )
    if not 1 <= svals.shape[1] <= len(PALETTE):
        raise ValueError(f"svals must have 1 to {len(PALETTE)} columns, got {svals.shape[1]}")
    if not isinstance(variant, str):
        raise ValueError(f"variant must be a variant name (str), got {variant!r:.40}")
    if isinstance(dims, bool) or dims not in (2, 3):
        raise ValueError(f"dims must be 2 or 3, got {dims!r}")
    with style():
        fig, ax = plt.subplots(figsize=(7, 4))
        for k in range(svals.shape[1]):
            v = np.where(svals[:, k] > 1e-45, svals[:, k], np.nan)
            ax.semilogy(lats, v, "o-", ms=3, color=PALETTE[k], label=f"sigma_(n-{k})" if k else "sigma_min")
        ax.set_xlabel("latitude phi [deg]")
        ax.set_ylabel("normalised singular value")
        ax.set_title(f"Observability operator, {variant}, {dims}D (values < 1e-45 are exact zeros, not drawn)")
        ax.legend()
    return fig


# --------------------------------------------------------------------- derivation chapter
def convergence_plot(studies):
    """Log-log plot of nonlinear-minus-linear residual error vs the scale eps of the errors.

    Parameters
    ----------
    studies : sequence of ConvergenceStudy
        From :func:`gravalign.simulation.convergence_study`.

    Returns
    -------
    matplotlib.figure.Figure
        Error (m) against eps, log-log, with fitted slopes.
    """
    with style():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for k, s in enumerate(studies):
            ax.loglog(
                s.eps,
                s.error,
                "o-",
                color=PALETTE[k],
                label=f"{s.variant} vs simulator ({s.gravity}): slope {s.slope:.2f}",
            )
        e = np.array(studies[0].eps)
        ref = studies[0].error[0]
        ax.loglog(e, ref * (e / e[0]) ** 2, ":", color="0.4", label="slope 2")
        ax.loglog(e, ref * (e / e[0]), "--", color="0.6", label="slope 1")
        ax.set_xlabel("scale eps of all initial errors")
        ax.set_ylabel("max |J nonlinear - J linear| [m, m/s]")
        ax.set_title("Linearisation check over 30 min, h = 100 s")
        ax.legend(fontsize=8)
    return fig


def schuler_comparison(study):
    """Draw a :class:`~gravalign.experiments.SchulerStudy`.  Left: east position error caused by
    an east gravity-model error g1, with G = const (3D; nonlinear simulator as markers) and with
    the gravity gradient in the horizontal channels (2D: the classical Schuler loop).  Right: the
    vertical channel of the 3D gradient model, which diverges at sqrt(2) w_s.

    Parameters
    ----------
    study : SchulerStudy
        From :func:`gravalign.experiments.schuler_study`.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: dq1 (m) and ``|dq3|`` (m) against time.
    """
    s = study
    with style():
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
        for k, (lab, y) in enumerate(s.horizontal.items()):
            ax.plot(s.t / 3600, y, color=PALETTE[k], label=f"linear: {lab}")
        ax.plot(s.sim_t / 3600, s.sim_dq1, "o", color=PALETTE[0], mfc="none", label="nonlinear simulator (3D)")
        ax.set_xlabel("time [h]")
        ax.set_ylabel("east position error dq1 [m]")
        ax.set_title(f"Response to g1 = {s.g_east:g} m/s^2, phi = {s.latitude:g} deg")
        ax.legend(fontsize=8)
        bx.semilogy(s.vertical_t / 3600, s.vertical_linear, color=PALETTE[1], label="linear, 3D gradient model")
        bx.semilogy(s.vsim_t / 3600, s.vsim_dq3, "o", color=PALETTE[1], mfc="none", label="nonlinear simulator")
        bx.semilogy(
            s.vertical_t / 3600,
            1e-2 * np.exp(np.sqrt(2) * s.schuler_rate * s.vertical_t),
            ":",
            color="0.4",
            label="~ exp(sqrt(2) w_s t)",
        )
        bx.set_xlabel("time [h]")
        bx.set_ylabel("|vertical error dq3| [m]")
        bx.set_title("The unstable vertical channel (gravity at computed position)")
        bx.legend(fontsize=8)
    return fig


def latitude_sweep_plot(points_by_label: dict, names=("g1", "g2", "g3"), unit: str = "mGal"):
    """sigma at T of the named states vs latitude, one line style per label (e.g. variant).

    Parameters
    ----------
    points_by_label : dict
        Label -> list of :class:`~gravalign.experiments.SweepPoint` over latitude (sigmas in SI).
    names : sequence of str
        State names drawn.
    unit : str
        Unit of the axis, a key of :data:`gravalign.units.UNIT_FACTORS` (``"mGal"``, the book's unit for g;
        ``"m/s^2"``, ``"m"``, ``"rad"``, ``"arcsec"``); the SI sigmas are divided by its factor.

    Returns
    -------
    matplotlib.figure.Figure
        sigma at T against latitude (deg).
    """
    styles = ("-", "--", ":", "-.")
    scale = UNIT_FACTORS[check_choice("unit", unit, tuple(UNIT_FACTORS))]
    check_instance("points_by_label", points_by_label, dict, "a dict: label -> list of SweepPoint")
    if not 1 <= len(points_by_label) <= len(styles):
        raise ValueError(
            f"points_by_label must hold 1 to {len(styles)} labels (one line style each), got {len(points_by_label)}"
        )
    for label, pts in points_by_label.items():
        if not isinstance(pts, (list, tuple)) or not pts or not all(isinstance(q, SweepPoint) for q in pts):
            raise ValueError(
                f"points_by_label[{label!r}] must be a non-empty list of SweepPoint"
                " (gravalign.experiments.latitude_sweep)"
            )
        missing = [nm for nm in names if nm not in pts[0].sigma]
        if missing:
            raise ValueError(f"names must be states of the sweep ({', '.join(pts[0].sigma)}), got {', '.join(missing)}")
    with style():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for s, (label, pts) in zip(styles, points_by_label.items()):
            lats = [p.exp.site.latitude for p in pts]
            for i, nm in enumerate(names):
                ax.semilogy(
                    lats, [p[nm] / scale for p in pts], s, marker="o", ms=3, color=PALETTE[i], label=f"{nm} ({label})"
                )
        hours = next(iter(points_by_label.values()))[0].hours
        ax.set_xlabel("latitude phi [deg]")
        ax.set_ylabel(f"sigma at T = {hours:g} h [{unit}]")
        ax.set_title("Filter sigma at the horizon vs latitude")
        ax.legend(fontsize=8, ncol=2)
    return fig


def nees_nis_plot(mc, cons):
    """Mean NEES and NIS of a Monte Carlo run over time with their 95 % chi-square bands
    (``cons`` from :func:`gravalign.lessons.kalman.consistency`).

    Parameters
    ----------
    mc : MonteCarloResult
        From :func:`gravalign.kalman.monte_carlo`.
    cons : dict
        Bands and means from :func:`gravalign.lessons.kalman.consistency`.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, NEES and NIS against time.
    """
    with style():
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
        for ax, key in zip(axes, ("nees", "nis")):
            lo, hi = cons.bands[key]
            ax.plot(
                mc.t[1:] / 60, getattr(mc, key).mean(axis=0), lw=0.8, label=f"mean {key.upper()} over {cons.runs} runs"
            )
            ax.axhline(lo, color="0.3", ls="--")
            ax.axhline(hi, color="0.3", ls="--", label="95 % bounds")
            ax.set_xlabel("time [min]")
            ax.set_ylabel(key.upper())
            ax.legend(fontsize=8)
    return fig


def second_order_plot(so):
    """The dq3 filter error against R (beta1^2 + beta2^2)/2 (a :class:`~gravalign.lessons.kalman.SecondOrder`).

    Parameters
    ----------
    so : SecondOrder
        From :func:`gravalign.lessons.kalman.second_order_vertical`.

    Returns
    -------
    matplotlib.figure.Figure
        dq3 error (m) against time.
    """
    with style():
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(so.t / 3600, so.err, label="filter error of dq3 (derived model)")
        ax.plot(so.t / 3600, so.term, "--", label="R (beta1^2 + beta2^2) / 2 from the true beta")
        ax.set_xlabel("time [h]")
        ax.set_ylabel("[m]")
        ax.legend()
    return fig


def error_budget_plot(cases: dict):
    """Bars of sigma(g1..g3) at T per case of an error budget ({case: (3,) array}).

    Parameters
    ----------
    cases : dict
        Case label -> (3,) sigma of g1..g3 at T, m/s^2.

    Returns
    -------
    matplotlib.figure.Figure
        Grouped bars, mGal (the book's unit for g).
    """
    check_instance("cases", cases, dict, "a dict: case label -> (3,) sigma of g1..g3")
    if not cases:
        raise ValueError("cases must hold at least one case, got an empty dict")
    cases = {
        k: check_real_array(f"cases[{k!r}]", v, shape=(3,), labels="(3,) sigma of g1..g3, m/s^2")
        for k, v in cases.items()
    }
    with style():
        fig, ax = plt.subplots(figsize=(8, 3.6))
        xs = np.arange(len(cases))
        for i in range(3):
            ax.bar(xs + (i - 1) * 0.25, [v[i] / MGAL for v in cases.values()], 0.25, label=f"g{i + 1}")
        ax.set_xticks(xs, list(cases), rotation=15)
        ax.set_yscale("log")
        ax.set_ylabel("sigma(g_i) at 24 h [mGal]")
        ax.legend()
    return fig


def conditioning_over_plot(curves: dict):
    """lg mu(N), curves 1 (solid) and 2 (dashed), over latitude and over the step
    (``curves`` from :func:`gravalign.lessons.conditioning.curves_over`).

    Parameters
    ----------
    curves : dict
        From :func:`gravalign.lessons.conditioning.curves_over`.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: over latitude and over the step h.
    """
    with style():
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
        for ax, (what, fmt) in zip(axes, (("latitude", "phi = {:g}"), ("step", "h = {:g} s"))):
            for k, (val, r) in enumerate(curves[what].items()):
                ax.semilogx(r.N, r.original, "o-", color=PALETTE[k], label=fmt.format(val))
                ax.semilogx(r.N, r.normalised, "s--", mfc="none", color=PALETTE[k])
            ax.set_xlabel("N")
            ax.legend(fontsize=8)
        axes[0].set_title("lg mu(N) vs latitude (h = 100 s); solid 1, dashed 2")
        axes[1].set_title("lg mu(N) vs step (phi = 45 deg); solid 1, dashed 2")
        axes[0].set_ylabel("lg mu(N)")
    return fig


def study_map_plot(ds, variable: str = "stated_sigma", x: str = "latitude", unit: str = "arcsec"):
    """One curve per combination of the other grid parameters: a study variable against ``x``.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`gravalign.studies.run_study` (or :func:`gravalign.studies.open_study`).
    variable : str
        A data variable of ``ds``.
    x : str
        The grid parameter on the horizontal axis.
    unit : str
        Display unit: ``"arcsec"`` (for rad), ``"mGal"`` (for m/s^2) or ``""`` (as stored).

    Returns
    -------
    matplotlib.figure.Figure
        Failed or unreachable points are gaps (NaN), named in the legend's title.
    """
    import itertools

    if not hasattr(ds, "data_vars") or variable not in ds.data_vars:
        raise ValueError(
            f"variable must be a data variable of the study ({', '.join(getattr(ds, 'data_vars', []))}), "
            f"got {variable!r:.40}"
        )
    if x not in ds[variable].dims:
        raise ValueError(f"x must be a grid parameter of {variable} ({', '.join(ds[variable].dims)}), got {x!r:.40}")
    unit = check_choice("unit", unit, ("arcsec", "mGal", ""))
    k = {"arcsec": 1 / UNIT_FACTORS["arcsec"], "mGal": 1 / UNIT_FACTORS["mGal"], "": 1.0}[unit]
    others = [d for d in ds[variable].dims if d != x]
    combos = list(itertools.product(*(ds[d].values for d in others)))
    failed = int((ds["error"] != "").sum()) if "error" in ds else 0
    with style():
        fig, ax = plt.subplots(figsize=(7.0, 4.0))
        for i, combo in enumerate(combos):
            sel = dict(zip(others, combo))
            y = ds[variable].sel(**sel).values * k
            lab = ", ".join(f"{v}" for v in combo) or variable
            ax.plot(ds[x].values, y, "o-", ms=3.5, color=PALETTE[i % len(PALETTE)], label=lab)
        ax.set_xlabel(f"{x} ({ds[x].attrs.get('units', '')})")
        ax.set_ylabel(f"{variable} ({unit or ds[variable].attrs.get('units', '')})")
        ax.legend(
            fontsize=7, title=("; ".join(others) or None) if not failed else f"{failed} failed points", title_fontsize=7
        )
        ax.set_title(f"{ds.attrs.get('study', '')}: {variable} over {' × '.join(ds[variable].dims)}", fontsize=9)
    return fig
