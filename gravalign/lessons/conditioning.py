"""Studies of the chapter "Fig. 1: conditioning"."""

from __future__ import annotations

import math

from gravalign.conditioning import condition_curve
from gravalign.table import Table

__all__ = ["curve_table", "float64_table", "digits_agreement", "curves_over"]


def curve_table(res, pick=(3, 5, 10, 50, 100, 500, 1000, 2000)) -> Table:
    """lg mu of curves 1 and 2 at chosen N of a ConditioningResult (h from the result).

    Parameters
    ----------
    res : ConditioningResult
        From :func:`gravalign.conditioning.condition_curve`; must hold every N of ``pick``.
    pick : sequence of int
        Cycle counts N shown.

    Returns
    -------
    Table
        N, T (h), lg mu of curves 1 and 2.
    """
    i = {n: k for k, n in enumerate(res.N)}
    rows = [(n, n * res.h / 3600, res.original[i[n]], res.normalised[i[n]]) for n in pick]
    return Table(("N", "T (h)", "lg μ original", "lg μ normalised"), rows, ("d", ".2f", ".4f", ".4f"))


def float64_table(res, f64) -> Table:
    """The 50-digit curve 1 beside the three float64 algorithms at the N of ``f64``.

    Parameters
    ----------
    res : ConditioningResult
        The multi-precision curves.
    f64 : Float64Condition
        From :func:`gravalign.conditioning.float64_condition` (``N``, ``svd``, ``qr``, ``normal``).

    Returns
    -------
    Table
        N, the 50-digit lg mu and the three float64 lg mu.
    """
    i = {n: k for k, n in enumerate(res.N)}
    rows = [
        (n, res.original[i[n]] if n in i else math.nan, f64.svd[k], f64.qr[k], f64.normal[k])
        for k, n in enumerate(f64.N)
    ]
    return Table(
        ("N", "50 digits", "float64 SVD", "float64 QR", "float64 normal eq."), rows, ("d", ".4f", ".4f", ".4f", ".4f")
    )


def digits_agreement(exp, res, pick, dps: int = 100) -> float:
    """max |lg mu at res.dps digits - lg mu at ``dps`` digits| over ``pick`` (both curves).

    Parameters
    ----------
    exp : Experiment
        The experiment of ``res``.
    res : ConditioningResult
        The curves to check.
    pick : sequence of int
        Cycle counts N (each in ``res.N``).
    dps : int
        Digits of the reference.

    Returns
    -------
    float
        Largest difference of lg mu.
    """
    i = {n: k for k, n in enumerate(res.N)}
    r = condition_curve(exp, N=list(pick), h=res.h, dps=dps)
    return max(
        max(abs(a - res.original[i[n]]), abs(b - res.normalised[i[n]]))
        for n, a, b in zip(pick, r.original, r.normalised)
    )


def curves_over(
    exp, Ns=(3, 5, 10, 30, 100, 300, 1000), latitudes=(0.0, 30.0, 60.0, 85.0, 89.0), steps=(20.0, 100.0, 500.0)
) -> dict:
    """Condition curves over latitude (h = 100 s) and over the step (the experiment's latitude):
    ``{"latitude": {phi: ConditioningResult}, "step": {h: ConditioningResult}}``.

    Parameters
    ----------
    exp : Experiment
        Base experiment.
    Ns : sequence of int
        Cycle counts N.
    latitudes : sequence of float
        deg.
    steps : sequence of float
        Steps h, s.

    Returns
    -------
    dict
        ``{"latitude": {phi: ConditioningResult}, "step": {h: ConditioningResult}}``.
    """
    return {
        "latitude": {lat: condition_curve(exp.replace(latitude=lat), N=list(Ns), h=100.0) for lat in latitudes},
        "step": {h: condition_curve(exp, N=list(Ns), h=h) for h in steps},
    }
