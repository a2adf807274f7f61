"""Studies of the chapter "Observability: where the claim holds"."""

from __future__ import annotations

import numpy as np

from gravalign._params import Experiment
from gravalign.observability import ObservabilityResult, exact_rank, latitude_minor, observability
from gravalign.table import Table
from gravalign.validation import check_count

__all__ = [
    "VARIANT_NAMES",
    "SV_LATITUDES",
    "page_points",
    "observability_grid",
    "rank_table",
    "exact_table",
    "minor_table",
    "smallest_from_grid",
]

VARIANT_NAMES = ("paper", "derived", "derived-tilt", "derived-gradient")
#: latitudes of the page's singular-value figure (printed model, 3D), deg: towards the pole
SV_LATITUDES = (0.0, 30.0, 60.0, 75.0, 85.0, 88.0, 89.0, 89.9, 89.99, 90.0)


def page_points() -> list:
    """Every (variant, dims, latitude) the chapter shows at 50 digits: the explorer's grid
    (:data:`gravalign.explorers.OBS_LATITUDES`, which holds the rank table's 0, 45, 89, 90 deg)
    and the singular-value figure's :data:`SV_LATITUDES`.

    Returns
    -------
    list of (str, int, float)
    """
    from gravalign.explorers import OBS_LATITUDES

    pts = [(v, d, float(lat)) for v in VARIANT_NAMES for d in (3, 2) for lat in OBS_LATITUDES]
    return pts + [("paper", 3, float(lat)) for lat in SV_LATITUDES]


def _map(fn, items) -> list:
    """``[fn(x) for x in items]``, on the shared pool when it has more than one worker (the
    cells are independent: the same values in the same order, in less wall time).
    """
    from gravalign.gridmap import shared_pool, workers

    items = list(items)
    if workers() > 1 and len(items) >= 4:
        return list(shared_pool().map(fn, items))
    return [fn(x) for x in items]


def _observe(args):
    e, dps = args
    return observability(e, dps=dps, warn=False)


def _rank_cell(r) -> str:
    return f"{r.rank}/{r.n}" + _lost(r)


def observability_grid(points, dps: int = 50) -> dict:
    """:func:`~gravalign.observability.observability` at each (variant, dims, latitude), once:
    the page's rank table, its singular-value figure and its explorer read the same results.

    Parameters
    ----------
    points : iterable of (str, int, float)
        Variant, dims (3 or 2) and latitude (deg) of each point; repeated points are computed once.
    dps : int
        Decimal digits.

    Returns
    -------
    dict
        ``(variant, dims, latitude) -> ObservabilityResult``, in the order first given.
    """
    if isinstance(points, (str, bytes, dict)) or not hasattr(points, "__iter__"):
        raise ValueError(f"points must be a sequence of (variant, dims, latitude), got {points!r:.60}")
    points = list(points)
    bad = [p for p in points if not (isinstance(p, (tuple, list)) and len(p) == 3)]
    if bad or not points:
        raise ValueError(f"points must be a non-empty sequence of (variant, dims, latitude), got {bad[:1] or points}")
    bad = [p for p in points if isinstance(p[1], bool) or p[1] not in (2, 3)]
    if bad:
        raise ValueError(f"points: dims must be 2 or 3, got {bad[0][1]!r} in {bad[0]}")
    try:
        keys = list(dict.fromkeys((str(v), int(d), float(lat)) for v, d, lat in points))
    except (TypeError, ValueError):
        raise ValueError(
            f"points must hold (variant, dims, latitude) as (str, 2 or 3, deg), got {points[:3]}"
        ) from None
    exps = [Experiment.paper(latitude=lat, variant=v, dims=d) for v, d, lat in keys]
    return dict(zip(keys, _map(_observe, [(e, dps) for e in exps])))


def _check_grid(grid) -> dict:
    """``grid`` as :func:`observability_grid` returns it, or a clear refusal."""
    if not isinstance(grid, dict) or not all(isinstance(r, ObservabilityResult) for r in grid.values()):
        raise ValueError(
            "grid must be the dict observability_grid returns ((variant, dims, latitude) -> ObservabilityResult), "
            f"got {type(grid).__name__}"
        )
    return grid


def smallest_from_grid(grid: dict, variant: str, dims: int, latitudes, k: int = 3) -> np.ndarray:
    """The k smallest singular values at each latitude, read from :func:`observability_grid`'s
    results (what :func:`~gravalign.observability.smallest_singular_values` computes).

    Parameters
    ----------
    grid : dict
        From :func:`observability_grid`, holding every latitude asked for.
    variant : str
    dims : int
    latitudes : sequence of float
        deg.
    k : int
        How many.

    Returns
    -------
    (len(latitudes), k) array
        Ascending in each row (dimensionless).
    """
    k = check_count("k", k, minimum=1)
    _check_grid(grid)
    missing = [lat for lat in latitudes if (variant, dims, float(lat)) not in grid]
    if missing:
        raise ValueError(f"latitudes {missing} of {variant!r} {dims}D are not in the grid")
    return np.array([sorted(grid[(variant, dims, float(lat))].singular_values)[:k] for lat in latitudes])


def _exact_cell(args) -> str:
    e, num = args  # num: the 50-digit rank when already known, else None
    num = observability(e, warn=False).rank if num is None else num
    exa = exact_rank(e).rank
    return f"{num} / {exa}" + ("" if num == exa else " **≠**")


def _lost(r) -> str:
    lost = [k for k, v in r.g_estimable.items() if not v]
    return f" (no {', '.join(lost)})" if lost else ""


def rank_table(
    latitudes=(0.0, 45.0, 89.0, 90.0), variants=VARIANT_NAMES, dims=(3, 2), dps: int = 50, grid: dict | None = None
) -> Table:
    """Rank of the observability operator (``dps`` digits) per variant, dimension and latitude,
    with the anomaly components that are not estimable.

    Parameters
    ----------
    latitudes : sequence of float
        deg.
    variants : sequence of str
        Model variants.
    dims : sequence of int
        3 and/or 2.
    dps : int
        Decimal digits.
    grid : dict, optional
        Results of :func:`observability_grid` holding every cell: read, not computed (their own
        digits decide; ``dps`` is then not used).

    Returns
    -------
    Table
        One row per variant and dims; ``rank/n`` per latitude.
    """
    heads = ("variant", "dims", *(f"φ = {latitudes[0]:g}°",), *(f"{x:g}°" for x in latitudes[1:]))
    pts = [(v, d, lat) for v in variants for d in dims for lat in latitudes]
    grid = observability_grid(pts, dps) if grid is None else _check_grid(grid)
    missing = [p for p in pts if (str(p[0]), int(p[1]), float(p[2])) not in grid]
    if missing:
        raise ValueError(f"grid must hold every cell of the table; it lacks {missing[:3]}")
    cells = [_rank_cell(grid[(str(v), int(d), float(lat))]) for v, d, lat in pts]
    return Table(heads, _rows(cells, variants, dims, len(latitudes)))


def _rows(cells, variants, dims, n) -> list:
    """Table rows (name, "3D", n cells) from cells ordered variant, dims, latitude."""
    keys = [(var, d) for var in variants for d in dims]
    return [(f"`{var}`", f"{d}D", *cells[k * n : (k + 1) * n]) for k, (var, d) in enumerate(keys)]


def exact_table(latitudes, variants=VARIANT_NAMES, dims=(3, 2), grid: dict | None = None) -> Table:
    """50-digit rank / exact rational rank per variant, dimension and (rational-trig) latitude.

    Parameters
    ----------
    latitudes : sequence of float
        deg, each with rational cosine and sine.
    variants : sequence of str
        Model variants.
    dims : sequence of int
        3 and/or 2.
    grid : dict, optional
        Results of :func:`observability_grid`: a cell it holds at 50 digits takes its numeric
        rank from there (the rest are computed).

    Returns
    -------
    Table
        One row per variant and dims; ``numeric / exact`` per latitude.
    """
    grid = {} if grid is None else _check_grid(grid)
    items = []
    for var in variants:
        for d in dims:
            for lat in latitudes:
                r = grid.get((str(var), int(d), float(lat)))
                known = r.rank if r is not None and r.dps == 50 else None
                items.append((Experiment.paper(latitude=lat, variant=var, dims=d), known))
    heads = ("variant", "dims", *(f"φ = {x:.2f}°" for x in latitudes))
    return Table(heads, _rows(_map(_exact_cell, items), variants, dims, len(latitudes)))


def minor_table(variants=VARIANT_NAMES, dims=(3, 2)) -> Table:
    """A maximal minor of the exact Krylov matrix as a function of latitude, and its zeros.

    Parameters
    ----------
    variants : sequence of str
        Model variants.
    dims : sequence of int
        3 and/or 2.

    Returns
    -------
    Table
        Generic rank, a maximal minor, and where it vanishes: at the poles, at the equator,
        elsewhere (deg).
    """
    rows = []
    keys = [(var, d) for var in variants for d in dims]
    for (var, d), r in zip(keys, _map(latitude_minor, [Experiment.paper(variant=var, dims=d) for var, d in keys])):
        tr = r["trig"]
        form = (
            f"$K\\,\\sin^{{{tr['sin_power']}}}\\varphi\\,\\cos^{{{tr['cos_power']}}}\\varphi$, $K = {tr['constant']}$"
            if tr
            else "factors: " + ", ".join(f"`{f}`^{e}" for f, e in r["factors"])
        )
        zeros = [float(z) for z in r["zeros_deg"]]
        poles = any(abs(abs(z) - 90.0) < 1e-9 for z in zeros)
        equator = any(abs(z) < 1e-9 for z in zeros)
        other = [z for z in zeros if abs(abs(z) - 90.0) >= 1e-9 and abs(z) >= 1e-9]
        rows.append(
            (
                f"`{var}`",
                f"{d}D",
                str(r["rank"]),
                form,
                "yes" if poles else "no",
                "yes" if equator else "no",
                "; ".join(f"{z:g}°" for z in other) or "none",
            )
        )
    return Table(
        (
            "variant",
            "dims",
            "generic rank",
            "a maximal minor",
            "zero at the poles (±90°)",
            "zero at the equator (0°)",
            "other zeros in (−90°, 90°)",
        ),
        rows,
    )
