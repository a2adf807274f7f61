"""The book's static explorers (:mod:`gravalign.explorers`): Fig. 1, Figs. 2-4, Figs. 5-7 and
observability versus latitude, each precomputed from the library on a grid at build time.

Every function returns an :class:`~gravalign.explorers.Explorer` (it displays itself in a
notebook and in the built book; ``.caption`` says what the grid is).  The grid arguments
default to the book's grids, sized so that all four explorers take about 40 s on 2 cores;
tests pass smaller ones.  The Kalman runs behind Figs. 2-4 and 5-7 are shared: each grid point
is one :func:`gravalign.experiments.run_experiment` (square-root filter), computed once per process.

The Kalman explorers (and the grid constants they share with the others) are in
:mod:`gravalign.explorers`; this module holds the Fig. 1 and observability explorers
(multi-precision conditioning and rank of the model's operators); the package exports the rest.
"""

from __future__ import annotations

import warnings

import numpy as np

import gravalign as ga
from gravalign.conditioning import condition_curve
from gravalign.explorers._core import make_explorer
from gravalign.explorers._kalman import _COLOURS, LATITUDES, _span
from gravalign.explorers._parts import Control, f32
from gravalign.gridmap import grid_map
from gravalign.observability import observability

#: cycle counts N of the Fig. 1 explorer (log-spaced, 3..1000)
FIG1_N = (3, 4, 5, 7, 10, 15, 20, 30, 50, 70, 100, 150, 200, 300, 500, 700, 1000)
#: latitudes of the observability explorer, deg (finer towards the pole)
OBS_LATITUDES = (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0, 90.0)


# ------------------------------------------------------------------ Fig. 1
def _fig1_point(latitude, h, variant, Ns=FIG1_N):
    r = condition_curve(ga.Experiment.paper(latitude=latitude, variant=variant), N=Ns, h=h, dps=50)
    return {"N": list(r.N), "original": list(r.original), "normalised": list(r.normalised)}


def _fig1_traces(p, d):
    N = np.array(d["N"], dtype=float)
    out = []
    for key, name, c in (("original", "1: original", _COLOURS[0]), ("normalised", "2: column-normalised", _COLOURS[1])):
        y = np.array([v if np.isfinite(v) else np.nan for v in d[key]])
        out.append(
            dict(
                type="scatter",
                mode="lines+markers",
                x=f32(N),
                y=f32(y),
                name=name,
                line=dict(color=c),
                marker=dict(size=5),
                hovertemplate="N = %{x}<br>lg mu = %{y:.3f}<extra>" + name + "</extra>",
            )
        )
    return out


def fig1_explorer(
    latitudes=LATITUDES, steps=(20.0, 50.0, 100.0, 200.0), variants=("paper", "derived"), Ns=FIG1_N, executor=None
):
    """Fig. 1 explorer: lg mu(N) of the operator of eq. (7), curves 1 (original) and 2 (unit columns).

    Grid: ``latitudes`` (deg) x step ``h`` (s, ``steps``) x ``variants``; N log-spaced from 3 to
    1000 (``Ns``).  Values: :func:`gravalign.conditioning.condition_curve` at 50 digits (Arb).

    Parameters
    ----------
    latitudes : tuple of float
        Latitudes, deg.
    steps : tuple of float
        Steps h, s.
    variants : tuple of str
        Model variants.
    Ns : tuple of int
        Cycle counts N (each >= 3).
    executor : Executor, optional
        See :func:`gravalign.gridmap.grid_map`.

    Returns
    -------
    Explorer
        Two traces (curves 1, 2) per point, each of ``len(Ns)`` values of lg mu.
    """
    from functools import partial

    controls = [
        Control("latitude", "latitude φ [deg]", latitudes, default=45.0 if 45.0 in latitudes else None),
        Control("h", "step h [s]", steps, default=100.0 if 100.0 in steps else None),
        Control("variant", "variant", variants),
    ]
    caption = (
        f"Grid: latitude {_span(latitudes)} deg, step h in {{{', '.join(f'{h:g}' for h in steps)}}} s, "
        f"variants {', '.join(variants)}; N = {Ns[0]}..{Ns[-1]} ({len(Ns)} values, log-spaced); "
        "lg mu(N) by condition_curve at 50 digits. The dotted line is 1/eps of float64."
    )
    layout = dict(
        xaxis=dict(type="log", title="number of cycles N (T = N h)"),
        yaxis=dict(title="lg mu(N)"),
        shapes=[
            dict(type="line", xref="paper", x0=0, x1=1, y0=16, y1=16, line=dict(dash="dot", color="#666", width=1))
        ],
    )
    return make_explorer(
        "fig1",
        controls,
        partial(_fig1_point, Ns=tuple(Ns)),
        _fig1_traces,
        title=lambda p: f"Fig. 1: lg mu(N), φ = {p['latitude']:g}°, h = {p['h']:g} s, {p['variant']}",
        caption=caption,
        layout=layout,
        executor=executor,
    )


# ------------------------------------------------------------------ observability
def _obs_at(variant, dims, latitude, k=3):
    """Rank, n and the k smallest column-normalised singular values at one latitude (50 digits)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = observability(ga.Experiment.paper(latitude=float(latitude), variant=variant, dims=dims), dps=50, warn=False)
    return _obs_summary(r, k)


def _obs_summary(r, k=3):
    """(rank, n, the k smallest singular values) of an ObservabilityResult."""
    return r.rank, r.n, sorted(float(s) for s in r.singular_values)[:k]


def _obs_grid(variants, dims, latitudes, executor=None, results=None) -> dict:
    """{(variant, dims): data} over the latitudes; one job per latitude (the jobs balance on 2 cores),
    or read from ``results`` (variant, dims, latitude) -> ObservabilityResult.
    """
    pts = [dict(variant=v, dims=d, latitude=float(a)) for v in variants for d in dims for a in latitudes]
    keys = [(p["variant"], p["dims"], p["latitude"]) for p in pts]
    if results is not None:
        if not isinstance(results, dict):
            raise ValueError(
                f"results must be a dict (variant, dims, latitude) -> ObservabilityResult, got {type(results).__name__}"
            )
        missing = [k for k in keys if k not in results]
        if missing:
            raise ValueError(f"results must hold every point of the explorer; they lack {missing[:3]}")
        if any(results[k].dps < 50 for k in keys):
            raise ValueError("results must be computed at 50 digits or more (observability(dps=50))")
        res = {k: _obs_summary(results[k]) for k in keys}
    else:
        res = dict(zip(keys, grid_map(_obs_at, pts, executor)))
    out = {}
    for v in variants:
        for d in dims:
            rows = [res[(v, d, float(a))] for a in latitudes]
            out[(v, d)] = {
                "latitudes": list(latitudes),
                "rank": [r[0] for r in rows],
                "n": rows[0][1],
                "smallest": np.array([r[2] for r in rows]),
            }
    return out


_OBS: dict = {}


def _obs_lookup(variant, dims):
    return _OBS[(variant, dims)]


def _obs_traces(p, d):
    lat = f32(d["latitudes"])
    out = [
        dict(
            type="scatter",
            mode="lines+markers",
            x=lat,
            y=f32(d["rank"]),
            name="rank of O",
            yaxis="y",
            line=dict(color="#000000"),
            hovertemplate="φ = %{x:g}°<br>rank %{y} of " + str(d["n"]) + "<extra></extra>",
        ),
        dict(
            type="scatter",
            mode="lines",
            x=lat,
            y=f32(np.full(len(lat), d["n"])),
            name=f"n = {d['n']}",
            yaxis="y",
            line=dict(color="#999999", dash="dot"),
            hoverinfo="skip",
        ),
    ]
    for k in range(d["smallest"].shape[1]):
        # float64 (they span 1e-61..1); below 1e-45 is zero at 50 digits: not drawn (as figures.py)
        v = np.where(d["smallest"][:, k] > 1e-45, d["smallest"][:, k], np.nan)
        nm = "σ_min" if k == 0 else f"σ_(n-{k})"
        out.append(
            dict(
                type="scatter",
                mode="lines+markers",
                x=lat,
                y=np.asarray(v, dtype=float),
                name=nm,
                yaxis="y2",
                line=dict(color=_COLOURS[k]),
                hovertemplate="φ = %{x:g}°<br>" + nm + " = %{y:.3e}<extra></extra>",
            )
        )
    return out


def observability_explorer(
    variants=tuple(ga.VARIANTS), dims=(3, 2), latitudes=OBS_LATITUDES, executor=None, results: dict | None = None
):
    """Observability versus latitude: rank of the operator O and its three smallest
    column-normalised singular values.

    Grid: ``variants`` x ``dims`` (3D, 2D), each drawn over ``latitudes`` (deg); values from
    :func:`gravalign.observability.observability` at 50 digits.

    Parameters
    ----------
    variants : tuple of str
        Model variants.
    dims : tuple of int
        3 and/or 2.
    latitudes : tuple of float
        Latitudes, deg (the x axis).
    executor : Executor, optional
        See :func:`gravalign.gridmap.grid_map`.
    results : dict, optional
        ``(variant, dims, latitude) -> ObservabilityResult`` at 50 digits holding every point
        (:func:`gravalign.lessons.observability.observability_grid`): read, not computed.

    Returns
    -------
    Explorer
        Per point: rank, n, and the three smallest singular values, each ``(len(latitudes),)``.
    """
    controls = [
        Control("variant", "variant", variants),
        Control("dims", "model", dims, labels=tuple(f"{d}D" for d in dims), widget="buttons"),
    ]
    caption = (
        f"Grid: variants {', '.join(variants)} x {', '.join(f'{d}D' for d in dims)} models; latitudes "
        f"{', '.join(f'{a:g}' for a in latitudes)} deg; rank and singular values of the column-normalised "
        "observability operator at 50 digits (observability())."
    )
    layout = dict(
        xaxis=dict(title="latitude φ [deg]", anchor="y2"),
        plot_height=460,
        yaxis=dict(domain=[0.68, 1.0], title="rank", dtick=1),
        yaxis2=dict(domain=[0.0, 0.6], type="log", title="smallest singular values", exponentformat="e"),
    )
    _OBS.clear()
    _OBS.update(_obs_grid(variants, dims, latitudes, executor, results))
    return make_explorer(
        "observability",
        controls,
        _obs_lookup,
        _obs_traces,
        title=lambda p: f"Observability vs latitude: {p['variant']}, {p['dims']}D",
        caption=caption,
        layout=layout,
        executor="serial",
    )
