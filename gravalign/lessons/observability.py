"""Studies of the chapter "Observability: where the claim holds"."""

from __future__ import annotations

from gravalign._params import Experiment
from gravalign.observability import exact_rank, latitude_minor, observability
from gravalign.table import Table

__all__ = ["VARIANT_NAMES", "rank_table", "exact_table", "minor_table"]

VARIANT_NAMES = ("paper", "derived", "derived-tilt", "derived-gradient")


def _map(fn, items) -> list:
    """``[fn(x) for x in items]``, on the shared pool when it has more than one worker (the
    cells are independent: the same values in the same order, in less wall time).
    """
    from gravalign.gridmap import shared_pool, workers

    items = list(items)
    if workers() > 1 and len(items) >= 4:
        return list(shared_pool().map(fn, items))
    return [fn(x) for x in items]


def _rank_cell(args) -> str:
    e, dps = args
    r = observability(e, dps=dps, warn=False)
    return f"{r.rank}/{r.n}" + _lost(r)


def _exact_cell(e) -> str:
    num, exa = observability(e, warn=False).rank, exact_rank(e).rank
    return f"{num} / {exa}" + ("" if num == exa else " **≠**")


def _lost(r) -> str:
    lost = [k for k, v in r.g_estimable.items() if not v]
    return f" (no {', '.join(lost)})" if lost else ""


def rank_table(latitudes=(0.0, 45.0, 89.0, 90.0), variants=VARIANT_NAMES, dims=(3, 2), dps: int = 50) -> Table:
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

    Returns
    -------
    Table
        One row per variant and dims; ``rank/n`` per latitude.
    """
    heads = ("variant", "dims", *(f"φ = {latitudes[0]:g}°",), *(f"{x:g}°" for x in latitudes[1:]))
    return Table(heads, _grid_rows(_rank_cell, variants, dims, latitudes, dps))


def _grid_rows(cell, variants, dims, latitudes, *extra) -> list:
    """One row per variant and dims: (name, "3D", cell(experiment) for each latitude), the cells
    mapped over the shared pool.
    """
    exps = [Experiment.paper(latitude=lat, variant=var, dims=d) for var in variants for d in dims for lat in latitudes]
    cells = _map(cell, [(e, *extra) if extra else e for e in exps])
    n = len(latitudes)
    keys = [(var, d) for var in variants for d in dims]
    return [(f"`{var}`", f"{d}D", *cells[k * n : (k + 1) * n]) for k, (var, d) in enumerate(keys)]


def exact_table(latitudes, variants=VARIANT_NAMES, dims=(3, 2)) -> Table:
    """50-digit rank / exact rational rank per variant, dimension and (rational-trig) latitude.

    Parameters
    ----------
    latitudes : sequence of float
        deg, each with rational cosine and sine.
    variants : sequence of str
        Model variants.
    dims : sequence of int
        3 and/or 2.

    Returns
    -------
    Table
        One row per variant and dims; ``numeric / exact`` per latitude.
    """
    return Table(
        ("variant", "dims", *(f"φ = {x:.2f}°" for x in latitudes)), _grid_rows(_exact_cell, variants, dims, latitudes)
    )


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
