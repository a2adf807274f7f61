"""Figures of the book, made by the library so that book, tests and CLI draw the same.

One shared style (:func:`style`): a colour-blind-safe palette (Okabe-Ito), units on every
axis, components numbered 1, 2, 3 as in the paper.
"""
from __future__ import annotations

import contextlib

import matplotlib

import matplotlib.pyplot as plt
import numpy as np

from .params import Experiment
from .precision import to_float

__all__ = ["PALETTE", "style", "model_structure", "caption", "fig1", "fig_errors", "fig_sigmas",
           "singular_value_vs_latitude", "save_all", "convergence_plot", "schuler_comparison",
           "kalman_experiment", "latitude_sweep_plot"]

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


def _wrapped(exp: Experiment) -> str:
    import textwrap
    return "\n" + "\n".join(textwrap.wrap(caption(exp), 95))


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


# ----------------------------------------------------------------------------- Fig. 1
def fig1(res, f64: dict | None = None, title: str | None = None):
    """Fig. 1: lg mu(N) of the operator of eq. (7); curve 1 original, curve 2 column-normalised.

    ``res`` is a :class:`~gravalign.conditioning.ConditioningResult`; ``f64`` optionally the
    output of :func:`~gravalign.conditioning.float64_condition` (markers).
    """
    with style():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        N = np.array(res.N)
        ax.plot(N, res.original, color=PALETTE[0], label="1: original operator")
        ax.plot(N, res.normalised, color=PALETTE[1], label="2: column-normalised")
        if f64:
            for key, mk, c in (("svd", "o", PALETTE[2]), ("qr", "x", PALETTE[3]), ("normal", "s", PALETTE[4])):
                vals = np.array(f64[key], dtype=float)
                vals = np.where(np.isfinite(vals), vals, np.nan)
                ax.plot(f64["N"], vals, mk, color=c, mfc="none", label=f"float64 {key} (curve 1)")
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
_FIGNO = {"g": (2, 5), "dq": (3, 6), "beta": (4, 7)}


def fig_errors(t, err, sigma, names, group: str, exp: Experiment | None = None):
    """Figs. 2-4: estimation errors of one realisation with +-sigma envelopes (components 1..3)."""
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
        fig.suptitle(f"Fig. {_FIGNO[group][0]}: errors {sym}" + (_wrapped(exp) if exp else ""), fontsize=9)
    return fig


def fig_sigmas(t, sigma, names, group: str, exp: Experiment | None = None, extra: dict | None = None):
    """Figs. 5-7: sigma of the estimates over time, log axes, curves numbered by component.

    ``extra`` maps a label to another sigma array of the same shape (drawn dashed).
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
        ax.set_title(f"Fig. {_FIGNO[group][1]}: RMS error of the {prefix}_i estimates" + (_wrapped(exp) if exp else ""), fontsize=9)
    return fig


def singular_value_vs_latitude(lats, svals, variant: str, dims: int):
    """Smallest column-normalised singular values of the observability operator vs latitude."""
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


def kalman_experiment(exp: Experiment | None = None, hours: float = 24.0, seed: int = 20,
                      prior=None, form: str = "sqrt", truth: str = "linear", gravity: str = "true-position"):
    """The experiment of Figs. 2-7: one seeded realisation and its filter.

    ``truth="linear"`` draws it from the linear model (8); ``truth="nonlinear"`` from the
    nonlinear simulator (:mod:`gravalign.simulation`, gravity mechanisation ``gravity``), with
    the initial errors drawn from the prior and seeded Markov sensor errors (eq. (6)), so the
    filter of ``exp.variant`` meets the physics rather than its own model.
    Returns a dict with ``t``, ``err`` (K+1, n), ``sigma`` (K+1, n), ``names``, ``exp``, ``run``.
    """
    from .filters import Prior, covariance_run, filter_data, setup, simulate_linear
    exp = exp or Experiment.paper()
    prior = prior or Prior()
    dm = setup(exp)
    steps = int(round(hours * 3600 / exp.h))
    P0 = prior.covariance(exp, dm.state_names)
    run = covariance_run(dm, P0, steps, form=form, keep=True)
    if truth == "linear":
        x, J = simulate_linear(dm, P0, steps, runs=1, seed=seed)
        x, J = x[0], J[0]
    elif truth == "nonlinear":
        from .model import STATE_NAMES_3D
        from .simulation import markov_sensor_errors, simulate
        e3 = exp.replace(dims=3)
        P3 = prior.covariance(e3, STATE_NAMES_3D)
        x0 = np.sqrt(np.diag(P3)) * np.random.default_rng(seed).standard_normal(18)
        sens = markov_sensor_errors(e3, steps * exp.h, min(exp.h, 5.0), seed=seed + 1, v0=x0[12:15], f0=x0[15:18])
        sim = simulate(e3, steps * exp.h, dq0=x0[:3], dp0=x0[3:6], beta0=x0[6:9], g=x0[9:12], sensors=sens,
                       gravity=gravity, seed=seed + 2)
        keep = [STATE_NAMES_3D.index(nm) for nm in dm.state_names]
        x, J = sim.x[:, keep], sim.residuals(exp.dims)
    else:
        raise ValueError(f"truth must be 'linear' or 'nonlinear', got {truth!r}")
    xh = filter_data(dm, run, J)
    return {"t": run.t, "err": xh - x, "sigma": run.sigma, "names": dm.state_names, "exp": exp,
            "run": run, "dm": dm, "prior": prior, "seed": seed, "truth": truth}


def save_all(out: str, hours: float = 24.0, N: int = 2000, variant: str = "paper", progress=print,
             extras: bool = True) -> list:
    """Write Figs. 1-7 and (``extras``) the book's extra figures, PNG and PDF, to directory
    ``out``; returns the file names."""
    import pathlib

    from .conditioning import condition_curve, float64_condition
    outdir = pathlib.Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    files = []

    def save(fig, name):
        for ext in ("png", "pdf"):
            p = outdir / f"{name}.{ext}"
            fig.savefig(p)
            files.append(str(p))
        plt.close(fig)
        progress(f"wrote {name}.png/.pdf")

    exp = Experiment.paper(variant=variant)
    progress(f"Fig. 1: lg mu(N), N = 2..{N}, 50 digits ...")
    res = condition_curve(exp, N=range(2, N + 1), h=100.0, dps=50,
                          progress=lambda i, n: progress(f"  {i}/{n}") if i % 500 == 0 else None)
    f64 = float64_condition(exp, [k for k in (3, 5, 10, 30, 100, 300, 1000, 2000) if k <= N], h=100.0)
    save(fig1(res, f64), "fig1_conditioning")
    progress(f"Figs. 2-7: Kalman filter, {hours:g} h ...")
    r = kalman_experiment(exp, hours=hours)
    for grp, (a, b) in _FIGNO.items():
        save(fig_errors(r["t"], r["err"], r["sigma"], r["names"], grp, exp), f"fig{a}_errors_{grp}")
        save(fig_sigmas(r["t"], r["sigma"], r["names"], grp, exp), f"fig{b}_sigma_{grp}")
    if extras:
        from .observability import smallest_singular_values
        from .simulation import VARIANT_OF_GRAVITY
        from .verification import convergence_study
        progress("extra figures: observability near the pole, linearisation check, Schuler loop ...")
        lats = np.array([0, 30, 60, 75, 85, 88, 89, 89.9, 89.99, 90])
        save(singular_value_vs_latitude(lats, smallest_singular_values(exp, lats, k=3), exp.variant, exp.dims),
             "extra_observability_vs_latitude")
        studies = [convergence_study(exp, v, g) for g, v in VARIANT_OF_GRAVITY.items()]
        studies.append(convergence_study(exp, "paper", "true-position"))
        save(convergence_plot(studies), "extra_linearisation_check")
        save(schuler_comparison(exp), "extra_schuler_loop")
    return files


def _register():
    from .cli import subcommand

    def cfg(p):
        p.add_argument("--out", required=True, help="output directory")
        p.add_argument("--hours", type=float, default=24.0, help="Kalman horizon, hours")
        p.add_argument("--N", type=int, default=2000, help="largest N of Fig. 1")
        p.add_argument("--no-extras", action="store_true", help="only Figs. 1-7")

    @subcommand("figures", cfg)
    def _figs(args):
        import sys
        files = save_all(args.out, hours=args.hours, N=args.N, variant=args.variant,
                         progress=lambda s: print(s, file=sys.stderr, flush=True), extras=not args.no_extras)
        return {"files": files}


_register()


# --------------------------------------------------------------------- derivation chapter
def convergence_plot(studies):
    """Log-log plot of nonlinear-minus-linear residual error vs the scale eps of the errors."""
    with style():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for k, s in enumerate(studies):
            ax.loglog(s.eps, s.error, "o-", color=PALETTE[k],
                      label=f"{s.variant} vs simulator ({s.gravity}): slope {s.slope:.2f}")
        e = np.array(studies[0].eps)
        ref = studies[0].error[0]
        ax.loglog(e, ref * (e / e[0]) ** 2, ":", color="0.4", label="slope 2")
        ax.loglog(e, ref * (e / e[0]), "--", color="0.6", label="slope 1")
        ax.set_xlabel("scale eps of all initial errors")
        ax.set_ylabel("max |J nonlinear - J linear| [m, m/s]")
        ax.set_title("Linearisation check over 30 min, h = 100 s")
        ax.legend(fontsize=8)
    return fig


def schuler_comparison(exp: Experiment, g_east: float = 1e-4, hours: float = 6.0):
    """What eq. (5) removes.  Left: east position error caused by an east gravity-model
    error g1, with G = const (3D, nonlinear simulator as markers) and with the gravity
    gradient in the horizontal channels (2D variant: the classical Schuler loop).  Right:
    the vertical channel of the 3D gradient model, which diverges at sqrt(2) w_s."""
    import scipy.linalg

    from .model import continuous_model, state_index
    from .simulation import simulate
    t = np.linspace(0, hours * 3600, 361)
    with style():
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
        for k, (var, dims, lab) in enumerate((("derived", 3, "eq. (5): G = const, no Schuler loop"),
                                              ("derived-gradient", 2, "gravity gradient, horizontal (2D): Schuler"))):
            m = continuous_model(exp, variant=var, dims=dims)
            x0 = np.zeros(m.n)
            x0[state_index("g1", dims)] = g_east
            j = state_index("dq1", dims)
            ax.plot(t / 3600, [(scipy.linalg.expm(m.F * tt) @ x0)[j] for tt in t], color=PALETTE[k], label=f"linear: {lab}")
        r = simulate(exp, hours * 3600, h=1200.0, gravity="true-position", g=(g_east, 0, 0), gnss_noise=False)
        ax.plot(r.t / 3600, r.x[:, state_index("dq1")], "o", color=PALETTE[0], mfc="none", label="nonlinear simulator (3D)")
        ax.set_xlabel("time [h]"); ax.set_ylabel("east position error dq1 [m]")
        ax.set_title(f"Response to g1 = {g_east:g} m/s^2, phi = {exp.site.latitude:g} deg")
        ax.legend(fontsize=8)
        m = continuous_model(exp, variant="derived-gradient")
        x0 = np.zeros(18)
        x0[state_index("g1")] = g_east
        j3 = state_index("dq3")
        tt2 = t[(t > 0) & (t <= 3 * 3600)]
        bx.semilogy(tt2 / 3600, [abs((scipy.linalg.expm(m.F * tt) @ x0)[j3]) for tt in tt2], color=PALETTE[1],
                    label="linear, 3D gradient model")
        r = simulate(exp, 3 * 3600, h=600.0, gravity="computed", g=(g_east, 0, 0), gnss_noise=False)
        bx.semilogy(r.t[1:] / 3600, np.abs(r.x[1:, j3]), "o", color=PALETTE[1], mfc="none", label="nonlinear simulator")
        ws = np.sqrt(exp.site.gm / exp.site.radius ** 3)
        bx.semilogy(tt2 / 3600, 1e-2 * np.exp(np.sqrt(2) * ws * tt2), ":", color="0.4", label="~ exp(sqrt(2) w_s t)")
        bx.set_xlabel("time [h]"); bx.set_ylabel("|vertical error dq3| [m]")
        bx.set_title("The unstable vertical channel (gravity at computed position)")
        bx.legend(fontsize=8)
    return fig


def latitude_sweep_plot(points_by_label: dict, names=("g1", "g2", "g3"), unit: str = "m/s^2"):
    """sigma at T of the named states vs latitude, one line style per label (e.g. variant)."""
    styles = ("-", "--", ":", "-.")
    with style():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for s, (label, pts) in zip(styles, points_by_label.items()):
            lats = [p.exp.site.latitude for p in pts]
            for i, nm in enumerate(names):
                ax.semilogy(lats, [p[nm] for p in pts], s, marker="o", ms=3, color=PALETTE[i],
                            label=f"{nm} ({label})")
        hours = next(iter(points_by_label.values()))[0].hours
        ax.set_xlabel("latitude phi [deg]")
        ax.set_ylabel(f"sigma at T = {hours:g} h [{unit}]")
        ax.set_title("Filter sigma at the horizon vs latitude")
        ax.legend(fontsize=8, ncol=2)
    return fig
