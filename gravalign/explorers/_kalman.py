"""The Kalman explorers of Figs. 2-4 and 5-7 (exported by :mod:`gravalign.explorers`).

Each grid point (latitude x sensor grade x variant) is one :func:`gravalign.experiments.run_experiment` of
the paper's experiment (square-root filter, 24 h, seed 20), computed once per process by
:func:`kalman_point` and shared by :func:`errors_explorer` and :func:`sigma_explorer`; the state
group (g, dq, beta) is a further control that only selects columns.  The grid constants and
caption helpers shared with the Fig. 1 and observability explorers live here too.
"""

from __future__ import annotations

import warnings

import numpy as np

import gravalign as ga
from gravalign._frames import columns
from gravalign.explorers._core import make_explorer
from gravalign.explorers._parts import Control, f32, log_indices
from gravalign.figures import FIGURE_NUMBERS
from gravalign.gridmap import grid_map
from gravalign.units import BOOK_UNITS, UNIT_FACTORS
from gravalign.validation import check_choice

#: latitude grid of the Kalman and Fig. 1 explorers, deg
LATITUDES = (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0)
#: sensor grades shown (names of :data:`gravalign.SENSOR_GRADES`)
GRADES = ("strategic", "paper", "tactical")
#: state groups of Figs. 2-4 / 5-7: name prefix -> (the book's unit, SI per that unit, the paper's
#: figure numbers of the errors and of sigma): the explorers draw in the book's units
#: (:data:`gravalign.units.BOOK_UNITS`: g in mGal, beta in arcsec), as every table of the book
GROUPS = {k: (BOOK_UNITS[k], UNIT_FACTORS[BOOK_UNITS[k]]) + tuple(FIGURE_NUMBERS[k]) for k in ("g", "dq", "beta")}
_COLOURS = ("#0072B2", "#D55E00", "#009E73")  # components 1, 2, 3 (Okabe-Ito, as figures.py)
_HOURS, _SEED, _ERR_EVERY, _SIGMA_POINTS = 24.0, 20, 60, 40


def _state(name: str) -> tuple:
    """(group, component) of a state name, e.g. "beta2" -> ("beta", 2)."""
    return name.rstrip("123"), int(name[-1])


def _span(vals) -> str:
    v = list(vals)
    if len(v) > 2 and np.allclose(np.diff(v), v[1] - v[0]):
        return f"{v[0]:g} to {v[-1]:g} every {v[1] - v[0]:g}"
    return ", ".join(f"{x:g}" for x in v)


# ------------------------------------------------------------------ Kalman (Figs. 2-7)
def kalman_point(latitude, grade, variant, hours=_HOURS, seed=_SEED):
    """One grid point of Figs. 2-7: :func:`gravalign.experiments.run_experiment` of the paper's experiment.

    Parameters
    ----------
    latitude : float
        Latitude, deg.
    grade : str
        A key of :data:`gravalign.SENSOR_GRADES`.
    variant : str
        Model variant.
    hours : float
        Horizon T, h.
    seed : int
        Seed of the realisation.

    Returns
    -------
    dict
        ``names`` (n,), ``h`` (s), ``err_idx`` (k,) cycles every ``_ERR_EVERY``, ``err`` and
        ``err_sigma`` (k, n) SI; ``sig_idx`` (m,) ~``_SIGMA_POINTS`` log-spaced cycles,
        ``t_sig`` (m,) h, ``sigma`` (m, n) SI.
    """
    grade = check_choice("grade", grade, tuple(ga.SENSOR_GRADES))
    exp = ga.Experiment.paper(latitude=latitude, variant=variant, **ga.SENSOR_GRADES[grade])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = ga.experiments.run_experiment(exp, hours=hours, seed=seed)
    t, err, sig = np.asarray(r.t), np.asarray(r.err), np.asarray(r.sigma)
    ue = np.arange(0, len(t), _ERR_EVERY)
    ls = log_indices(len(t), _SIGMA_POINTS)
    return {
        "names": tuple(r.state_names),
        "h": float(exp.h),
        "err_idx": ue,
        "err": err[ue],
        "err_sigma": sig[ue],
        "sig_idx": ls,
        "t_sig": t[ls] / 3600.0,
        "sigma": sig[ls],
    }


_KALMAN: dict = {}


def _kalman_grid(latitudes, grades, variants, executor=None):
    """kalman_point for every (latitude, grade, variant), computed once per process."""
    keys = [(float(a), g, v) for a in latitudes for g in grades for v in variants]
    todo = [k for k in keys if k not in _KALMAN]
    if todo:
        res = grid_map(kalman_point, [dict(latitude=a, grade=g, variant=v) for a, g, v in todo], executor)
        _KALMAN.update(zip(todo, res))
    return _KALMAN


def _lookup(latitude, grade, variant, quantity):
    return _KALMAN[(float(latitude), grade, variant)]


def _kalman_controls(latitudes, grades, variants):
    return [
        Control("latitude", "latitude φ [deg]", latitudes, default=45.0 if 45.0 in latitudes else None),
        Control("grade", "sensors", grades, default="paper" if "paper" in grades else None),
        Control("variant", "variant", variants),
        Control("quantity", "states", tuple(GROUPS)),
    ]


def _kalman_caption(latitudes, grades, variants, what):
    gr = "; ".join(
        f"{g}: σv = {ga.SENSOR_GRADES[g]['sig_v']:.3g} rad/s, σf = {ga.SENSOR_GRADES[g]['sig_f']:.3g} m/s²"
        for g in grades
    )
    return (
        f"Grid: latitude {_span(latitudes)} deg x sensor grade ({gr}) x variants {', '.join(variants)}; "
        f"the paper's experiment otherwise (h = 20 s, T = {_HOURS:g} h, seed {_SEED}), square-root filter. " + what
    )


def _errors_traces(p, d):
    unit, scale = GROUPS[p["quantity"]][:2]
    names = list(d["names"])
    dt = _ERR_EVERY * d["h"] / 3600.0
    out = []
    for i in (1, 2, 3):
        nm = f"{p['quantity']}{i}"
        ax = "" if i == 1 else str(i)
        if nm not in names:
            continue
        j = columns(names, (nm,))[0]
        common = dict(type="scatter", mode="lines", x0=0.0, dx=dt, xaxis="x", yaxis=f"y{ax}", legendgroup=str(i))
        out.append(
            dict(
                common,
                y=f32(d["err"][:, j] / scale),
                name=f"{i}: error",
                line=dict(color=_COLOURS[i - 1], width=1),
                hovertemplate=f"t = %{{x:.2f}} h<br>Δ{nm} = %{{y:.3e}} {unit}<extra></extra>",
            )
        )
        for sgn in (1, -1):
            out.append(
                dict(
                    common,
                    y=f32(sgn * d["err_sigma"][:, j] / scale),
                    name=f"{i}: ±σ",
                    showlegend=sgn > 0,
                    line=dict(color=_COLOURS[i - 1], width=1, dash="dash"),
                    hovertemplate=f"t = %{{x:.2f}} h<br>{'+' if sgn > 0 else '−'}σ({nm}) = %{{y:.3e}} {unit}"
                    "<extra></extra>",
                )
            )
    return out


def _errors_ranges(p, d):
    """y ranges of Figs. 2-4 as the library's fig_errors (+-4 median sigma after the first 10%)
    and the axis titles with the unit, per point (the state group is a control).
    """
    names, out = list(d["names"]), {}
    unit, scale = GROUPS[p["quantity"]][:2]
    for i in (1, 2, 3):
        nm = f"{p['quantity']}{i}"
        ax = f"yaxis{'' if i == 1 else i}"
        out[f"{ax}.title.text"] = f"{p['quantity']}_{i} [{unit}]"
        if nm in names:
            s = d["err_sigma"][:, columns(names, (nm,))[0]] / scale
            m = float(np.nanmedian(s[len(s) // 10 :]))
            out[f"{ax}.range"] = [-4 * m, 4 * m]
    return out


def _three_axes(ylabel_of):
    lay = dict(xaxis=dict(title="time [h]", anchor="y3"), plot_height=520)
    for i, dom in ((1, [0.70, 1.0]), (2, [0.35, 0.65]), (3, [0.0, 0.30])):
        lay["yaxis" if i == 1 else f"yaxis{i}"] = dict(domain=dom, title=ylabel_of(i), exponentformat="e")
    return lay


def errors_explorer(latitudes=LATITUDES, grades=GRADES, variants=("paper", "derived"), executor=None):
    """Figs. 2-4 explorer: estimation errors of one seeded realisation with ±sigma, components 1-3.

    Grid: ``latitudes`` (deg) x ``grades`` (:data:`gravalign.SENSOR_GRADES`) x ``variants`` x the
    state group (g, dq, beta); each point is :func:`kalman_point` (``run_experiment``, 24 h,
    seed 20), errors sampled every 20 min.

    Parameters
    ----------
    latitudes : tuple of float
        Latitudes, deg.
    grades : tuple of str
        Keys of :data:`gravalign.SENSOR_GRADES`.
    variants : tuple of str
        Model variants.
    executor : Executor, optional
        See :func:`gravalign.gridmap.grid_map`.

    Returns
    -------
    Explorer
        Nine traces per point: error, +sigma, -sigma of components 1, 2, 3, in the book's units
        (g mGal, dq m, beta arcsec).
    """
    _kalman_grid(latitudes, grades, variants, executor)
    caption = _kalman_caption(
        latitudes, grades, variants, "Errors of one realisation (solid) and ±σ of the filter (dashed), every 20 min."
    )
    return make_explorer(
        "errors",
        _kalman_controls(latitudes, grades, variants),
        _lookup,
        _errors_traces,
        title=lambda p: (
            f"Fig. {GROUPS[p['quantity']][2]}: errors of {p['quantity']}_i, "
            f"φ = {p['latitude']:g}°, {p['grade']} sensors, {p['variant']}"
        ),
        caption=caption,
        layout=_three_axes(lambda i: f"component {i}"),
        relayout=_errors_ranges,
        executor="serial",
    )


def _sigma_axis_title(p, d):
    return {"yaxis.title.text": f"σ of {p['quantity']}_i [{GROUPS[p['quantity']][0]}]"}


def _sigma_traces(p, d):
    unit, scale = GROUPS[p["quantity"]][:2]
    names = list(d["names"])
    out = []
    for i in (1, 2, 3):
        nm = f"{p['quantity']}{i}"
        if nm in names:
            j = columns(names, (nm,))[0]
            out.append(
                dict(
                    type="scatter",
                    mode="lines",
                    x=f32(d["t_sig"]),
                    y=f32(d["sigma"][:, j] / scale),
                    name=f"{i}",
                    line=dict(color=_COLOURS[i - 1]),
                    hovertemplate=f"t = %{{x:.3g}} h<br>σ({nm}) = %{{y:.3e}} {unit}<extra></extra>",
                )
            )
    return out


def sigma_explorer(latitudes=LATITUDES, grades=GRADES, variants=("paper", "derived"), executor=None):
    """Figs. 5-7 explorer: sigma of the estimates of g_i, dq_i, beta_i over time (log-log).

    Grid: as :func:`errors_explorer` (the same runs); sigma at 40 log-spaced times from h to 24 h.

    Parameters
    ----------
    latitudes : tuple of float
        Latitudes, deg.
    grades : tuple of str
        Keys of :data:`gravalign.SENSOR_GRADES`.
    variants : tuple of str
        Model variants.
    executor : Executor, optional
        See :func:`gravalign.gridmap.grid_map`.

    Returns
    -------
    Explorer
        Three traces per point: sigma of components 1, 2, 3 against time (h), in the book's
        units (g mGal, dq m, beta arcsec).
    """
    _kalman_grid(latitudes, grades, variants, executor)
    caption = _kalman_caption(
        latitudes, grades, variants, f"σ of the estimates at {_SIGMA_POINTS} log-spaced times (components 1, 2, 3)."
    )
    layout = dict(
        xaxis=dict(type="log", title="time [h]"),
        yaxis=dict(type="log", exponentformat="e"),
        legend=dict(title=dict(text="component")),
    )
    return make_explorer(
        "sigmas",
        _kalman_controls(latitudes, grades, variants),
        _lookup,
        _sigma_traces,
        title=lambda p: (
            f"Fig. {GROUPS[p['quantity']][3]}: σ of {p['quantity']}_i "
            f"[{GROUPS[p['quantity']][0]}], φ = {p['latitude']:g}°, "
            f"{p['grade']} sensors, {p['variant']}"
        ),
        caption=caption,
        layout=layout,
        relayout=_sigma_axis_title,
        executor="serial",
    )
