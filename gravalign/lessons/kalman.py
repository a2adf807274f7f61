"""Studies of the chapter "Figs. 2-7: the Kalman experiment"."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gravalign._discretisation import discrete_model
from gravalign._frames import columns
from gravalign._params import Experiment
from gravalign._prior import Prior
from gravalign.experiments import g_sigma
from gravalign.kalman import covariance_run
from gravalign.lessons.memo import memo
from gravalign.lessons.show import figure, value
from gravalign.table import Table
from gravalign.units import ARCSEC, MGAL

__all__ = [
    "sigma_table",
    "precision_study",
    "Consistency",
    "consistency",
    "z_table",
    "SecondOrder",
    "second_order_vertical",
    "error_budget",
    "budget_table",
    "grade_table",
    "run",
    "precision_table",
    "consistency_figure",
    "latitude_sweeps",
    "grades",
    "error_budget_figure",
]


#: how each group is shown: unit and factor from SI
_SHOWN = {"g": ("mGal", 1 / MGAL), "dq": ("m", 1.0), "beta": ("arcsec", 1 / ARCSEC)}


def sigma_table(run, hours=(1, 6, 24)) -> Table:
    """sigma of g, dq, beta at the given hours (mGal, m, arcsec) of a FilterRun.

    Parameters
    ----------
    run : FilterRun
        A covariance run.
    hours : sequence of float
        Times shown, h.

    Returns
    -------
    Table
        One row per state of g, dq, beta; one column per hour.
    """
    S = run.at_hours(hours)
    names = list(run.state_names)
    rows = []
    for grp, (unit, scale) in _SHOWN.items():
        for i in (1, 2, 3):
            nm = f"{grp}{i}"
            if nm in names:
                j = columns(names, (nm,))[0]
                rows.append((nm, unit, *(S[k, j] * scale for k in range(len(hours)))))
    heads = ("state", "unit", *(f"{h:g} h" for h in hours[:-1]), f"{hours[-1]:g} h = T")
    return Table(heads, rows, ("", "") + (".3g",) * len(hours))


def precision_study(
    exp: Experiment,
    steps: int = 4320,
    variants=("paper", "derived"),
    forms=("sqrt", "joseph", "conventional"),
    prior: Prior | None = None,
) -> Table:
    """Each float64 form against the 50-digit Arb reference: max relative difference of sigma,
    health counters and where the form breaks down.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, step h.
    steps : int
        Cycles K.
    variants : sequence of str
        Model variants.
    forms : sequence of str
        float64 covariance-run forms compared.
    prior : Prior, optional
        Default ``Prior()``.

    Returns
    -------
    Table
        One row per variant and form.
    """
    prior = prior or Prior()
    rows = []
    for var in variants:
        e = exp.replace(variant=var)
        dm = discrete_model(e)
        P0 = prior.covariance(e, dm.state_names)
        ref = covariance_run(dm, P0, steps, form="mp50")
        for form in forms:
            rr = covariance_run(dm, P0, steps, form=form, health=True, on_failure="stop")
            ok = ~np.isnan(rr.sigma).any(axis=1)
            rel = float(np.max(np.abs(rr.sigma[ok] - ref.sigma[ok]) / ref.sigma[ok]))
            fail = f"breaks at cycle {rr.failed_at}" if rr.failed_at else "runs to T"
            rows.append((f"`{var}`", form, rel, rr.asym_steps, rr.indef_steps, fail))
    return Table(
        ("variant", "form", "max rel. diff. of σ vs 50 digits", "asymmetric steps", "indefinite steps", ""),
        rows,
        ("", "", ".1e", "d", "d", ""),
    )


@dataclass(frozen=True)
class Consistency:
    """Chi-square consistency of a Monte Carlo run.

    Attributes
    ----------
    bands : dict
        "nees"/"nis" -> (lo, hi), the two-sided 95 % bounds of the mean over the runs.
    inside : dict
        "nees"/"nis" -> fraction of steps whose mean lies inside its band.
    rms_over_sigma : (n,) array
        Sample RMS / filter sigma at T.
    runs : int
    """

    bands: dict
    inside: dict
    rms_over_sigma: np.ndarray
    runs: int


def consistency(mc) -> Consistency:
    """Bands and fractions of steps inside them for the mean NEES and NIS of a MonteCarloResult.

    Parameters
    ----------
    mc : MonteCarloResult
        From :func:`gravalign.kalman.monte_carlo`.

    Returns
    -------
    Consistency
        Bands, fractions inside, RMS / sigma at T (n,).
    """
    import scipy.stats

    runs = mc.nees.shape[0]
    bands, inside = {}, {}
    for key, dof in (("nees", mc.nees_dof), ("nis", mc.nis_dof)):
        lo, hi = scipy.stats.chi2.ppf([0.025, 0.975], runs * dof) / runs
        mean = getattr(mc, key).mean(axis=0)
        bands[key] = (float(lo), float(hi))
        inside[key] = float(np.mean((mean >= lo) & (mean <= hi)))
    return Consistency(bands=bands, inside=inside, rms_over_sigma=mc.rms[-1] / mc.sigma[-1], runs=runs)


def z_table(
    results: dict,
    states=("g1", "g2", "g3", "dq1", "dq2", "dq3", "beta1", "beta2", "beta3"),
    start_hours: float = 1.0,
    header: str = "filter model",
    code_labels: bool = True,
) -> Table:
    """RMS of err / sigma after ``start_hours`` for each labelled KalmanResult.

    Parameters
    ----------
    results : dict
        Label -> :class:`~gravalign.experiments.KalmanResult`.
    states : sequence of str
        State names (columns).
    start_hours : float
        Start of the RMS, h.
    header : str
        Heading of the label column.
    code_labels : bool
        Show the labels as code (variant names).

    Returns
    -------
    Table
        One row per result.
    """
    rows = []
    for label, r in results.items():
        z = r.z_rms(start_hours)
        rows.append((f"`{label}`" if code_labels else label, *(z[s] for s in states)))
    return Table((header, *states), rows, ("",) + (".3g",) * len(states))


@dataclass(frozen=True)
class SecondOrder:
    """The vertical error of a filter against the second-order term R (beta1^2 + beta2^2)/2.

    Attributes
    ----------
    t : (K+1,) array, s
    err : (K+1,) array
        Filter error of dq3, m.
    term : (K+1,) array
        R (beta1^2 + beta2^2) / 2 from the simulator's true beta, m.
    correlation : float
        Over t >= 1 h.
    """

    t: np.ndarray
    err: np.ndarray
    term: np.ndarray
    correlation: float


def second_order_vertical(result) -> SecondOrder:
    """Compare the dq3 error of a KalmanResult with nonlinear truth to ``R |beta_h|^2 / 2``.

    Parameters
    ----------
    result : KalmanResult
        From ``run_experiment(..., truth="nonlinear")``.

    Returns
    -------
    SecondOrder
        (K+1,) error and term, m, and their correlation.
    """
    sim = result.simulation
    if sim is None:
        raise ValueError("result must come from run_experiment(..., truth='nonlinear')")
    term = result.exp.site.radius * (sim.x[:, 6] ** 2 + sim.x[:, 7] ** 2) / 2
    err = result.err[:, columns(result.state_names, ("dq3",))[0]]
    k1 = int(np.searchsorted(result.t, 3600.0))
    return SecondOrder(t=result.t, err=err, term=term, correlation=float(np.corrcoef(err[k1:], term[k1:])[0, 1]))


def error_budget(exp: Experiment, steps: int = 4320) -> dict:
    """sigma(g) at T with each error source made negligible in turn: {case: (3,) array}.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, variant, step h.
    steps : int
        Cycles K.

    Returns
    -------
    dict
        Case label -> (3,) sigma(g1..g3), m/s^2.
    """
    return {
        "all sources": g_sigma(exp, steps=steps),
        "sigma_q -> 1e-4 m": g_sigma(exp.replace(sigma_q=1e-4), steps=steps),
        "sig_v -> 1e-12": g_sigma(exp.replace(sig_v=1e-12), steps=steps),
        "sig_f -> 1e-9": g_sigma(exp.replace(sig_f=1e-9), steps=steps),
        "prior beta -> 1e-6": g_sigma(exp, Prior(beta=1e-6), steps=steps),
    }


def budget_table(cases: dict, label: str = "case") -> Table:
    """sigma(g1..g3) per labelled case, shown in mGal (the book's unit of g).

    Parameters
    ----------
    cases : dict
        Case label -> (3,) sigma, m/s^2.
    label : str
        Header of the first column.

    Returns
    -------
    Table
        One row per case, one number per cell, mGal (the unit in the headers).
    """
    return Table(
        (label, "σ(g1) [mGal]", "σ(g2) [mGal]", "σ(g3) [mGal]"),
        [(k, *(x / MGAL for x in v)) for k, v in cases.items()],
        ("", ".3g", ".3g", ".3g"),
    )


def grade_table(points: dict) -> Table:
    """sigma(g1..g3) at T for each sensor grade of a grade sweep.

    Parameters
    ----------
    points : dict
        Grade name -> :class:`~gravalign.experiments.SweepPoint`.

    Returns
    -------
    Table
        One row per grade, one number per cell, mGal (the unit in the headers).
    """
    return Table(
        ("sensor grade", "σ(g1) at T [mGal]", "σ(g2) at T [mGal]", "σ(g3) at T [mGal]"),
        [(k, p["g1"] / MGAL, p["g2"] / MGAL, p["g3"] / MGAL) for k, p in points.items()],
        ("", ".3g", ".3g", ".3g"),
    )


# --- the chapter's stored runs: each is the library call its docstring names, through
# gravalign.lessons.memo.memo (the build computes and stores it, a live notebook loads it)


def run(exp: Experiment, **kwargs):
    """:func:`gravalign.experiments.run_experiment` of ``exp`` (keywords passed on), stored.

    Parameters
    ----------
    exp : Experiment
    **kwargs
        ``hours``, ``seed``, ``prior``, ``truth``, ... of ``run_experiment``.

    Returns
    -------
    gravalign.experiments.KalmanResult
    """
    from gravalign.experiments import run_experiment

    return memo(run_experiment, exp, **kwargs)


def precision_table(exp: Experiment, steps: int = 4320) -> Table:
    """:func:`precision_study`, stored; glues ``sqrt-rel`` (the square-root form's largest
    relative difference of sigma from the 50-digit reference).

    Parameters
    ----------
    exp : Experiment
    steps : int
        Filter steps.

    Returns
    -------
    Table
    """
    prec = memo(precision_study, exp, steps=steps)
    value("sqrt-rel", max(row[2] for row in prec.rows if row[1] == "sqrt"))
    return prec


def consistency_figure(dm, exp: Experiment, steps: int = 180, runs: int = 500, seed: int = 1) -> Consistency:
    """A seeded Monte Carlo of eq. (8) from the default prior (:func:`gravalign.kalman.monte_carlo`,
    stored), its :func:`consistency`, and the figure ``nees-nis`` glued.

    Parameters
    ----------
    dm : gravalign.DiscreteModel
    exp : Experiment
        For the prior's covariance.
    steps, runs, seed : int
        Of the Monte Carlo.

    Returns
    -------
    Consistency
    """
    from gravalign._discretisation import DiscreteModel, ModelSchedule
    from gravalign.figures import nees_nis_plot
    from gravalign.kalman import monte_carlo
    from gravalign.validation import check_instance

    check_instance("dm", dm, (DiscreteModel, ModelSchedule), "a DiscreteModel (gravalign.discrete_model(exp))")
    check_instance("exp", exp, Experiment, "a gravalign.Experiment")
    mc = memo(monte_carlo, dm, Prior().covariance(exp, dm.state_names), steps=steps, runs=runs, seed=seed)
    cons = consistency(mc)
    figure("nees-nis", nees_nis_plot(mc, cons))
    return cons


def latitude_sweeps(latitudes, exp: Experiment, hours: float = 24.0, variants=("paper", "derived")) -> dict:
    """:func:`gravalign.experiments.latitude_sweep` of each variant, stored, on the shared pool
    (both cores; spawned workers: never a forked kernel).

    Parameters
    ----------
    latitudes : sequence of float
        deg.
    exp : Experiment
        The base experiment.
    hours : float
    variants : sequence of str

    Returns
    -------
    dict
        Variant -> list of :class:`~gravalign.experiments.SweepPoint`.
    """
    from gravalign.experiments import latitude_sweep
    from gravalign.gridmap import shared_pool
    from gravalign.validation import check_instance

    check_instance("exp", exp, Experiment, "a gravalign.Experiment")
    ex = shared_pool()
    return {v: memo(latitude_sweep, latitudes, base=exp.replace(variant=v), hours=hours, executor=ex) for v in variants}


def grades(hours: float = 24.0) -> dict:
    """:func:`gravalign.experiments.grade_sweep` of the paper's experiment, stored, on the shared pool.

    Parameters
    ----------
    hours : float

    Returns
    -------
    dict
        Grade name -> :class:`~gravalign.experiments.SweepPoint`.
    """
    from gravalign.experiments import grade_sweep
    from gravalign.gridmap import shared_pool

    return memo(grade_sweep, hours=hours, executor=shared_pool())


def error_budget_figure(exp: Experiment, steps: int = 4320) -> dict:
    """:func:`error_budget`, stored, with the figure ``error-budget`` glued.

    Parameters
    ----------
    exp : Experiment
    steps : int

    Returns
    -------
    dict
        As :func:`error_budget`.
    """
    from gravalign.figures import error_budget_plot

    cases = memo(error_budget, exp, steps=steps)
    figure("error-budget", error_budget_plot(cases))
    return cases
