"""Parameter sweeps of the Kalman experiment, over any ``concurrent.futures.Executor``.

Each point of a sweep is an independent covariance run, so a sweep is a ``map``: pass a
``ProcessPoolExecutor`` to use the cores of one machine, or Dask's
``distributed.Client.get_executor()`` (a real ``concurrent.futures.Executor``) to scale out
unchanged.  Ray has no ``concurrent.futures.Executor``: ``ray.util.ActorPool.map`` calls
``fn(actor, value)`` and ``ray.util.multiprocessing.Pool`` is a ``multiprocessing.Pool``, so
neither works here as it is; an Executor of your own whose ``submit`` wraps a Ray task in a
``concurrent.futures.Future`` does.  Without an executor the points run one after the other.
The work function is a module-level function of picklable arguments, as process pools require.
For studies over grids of named parameters, with labelled results and failure handling, see
:mod:`gravalign.studies`.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from gravalign._discretisation import discrete_model
from gravalign._params import SENSOR_GRADES, Experiment, check_experiment
from gravalign._prior import Prior
from gravalign.budget import check_budget, steps_for_hours
from gravalign.kalman import covariance_run, estimate_run, parse_form
from gravalign.validation import RANGES, check_choice, check_positive, check_reals

__all__ = ["SweepPoint", "sigma_at_horizon", "g_sigma", "sweep", "latitude_sweep", "grade_sweep"]


@dataclass(frozen=True)
class SweepPoint:
    """One point of a sweep: the experiment and the filter sigma of every state at T.

    Attributes
    ----------
    exp : Experiment
        The experiment of the point.
    hours : float
        T, h.
    sigma : dict
        State name -> sigma at T, SI.
    """

    exp: Experiment
    hours: float
    sigma: dict

    def __getitem__(self, name: str) -> float:
        """sigma of a named state at T, SI."""
        return self.sigma[name]


def sigma_at_horizon(exp: Experiment, hours: float = 24.0, prior=None, form: str = "sqrt") -> SweepPoint:
    """Square-root (default) covariance run of eq. (8) to ``hours``; sigma of every state at T.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, variant, step h.
    hours : float
        T, h, > 0.
    prior : Prior, optional
        Default ``Prior()``.
    form : str
        Covariance-run form (``"sqrt"``: square-root filter).

    Returns
    -------
    SweepPoint
        sigma of every state at T, SI.
    """
    hours = check_positive("hours", hours)
    prior = prior or Prior()
    dm = discrete_model(exp)
    if not isinstance(prior, Prior):
        raise ValueError(f"prior must be a gravalign.Prior or None, got {type(prior).__name__}")
    steps = steps_for_hours(hours, exp.h)
    check_budget(
        f"hours = {hours:g} ({steps:.4g} steps of h = {exp.h:g} s)",
        *estimate_run(
            dm.n,
            dm.H.shape[0],
            steps,
            check_choice("form", form, ("conventional", "joseph", "sqrt")) if not str(form).startswith("mp") else form,
            False,
        ),
        "ask for fewer hours",
    )
    run = covariance_run(dm, prior.covariance(exp, dm.state_names), steps, form=form)
    return SweepPoint(exp=exp, hours=hours, sigma=dict(zip(dm.state_names, run.sigma[-1].tolist())))


def g_sigma(exp: Experiment, prior: Prior | None = None, steps: int = 4320) -> np.ndarray:
    """sigma(g1, g2, g3) after ``steps`` cycles of the square-root filter, m/s^2.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, variant, step h.
    prior : Prior, optional
        Default ``Prior()``.
    steps : int
        Cycles K.

    Returns
    -------
    (3,) array
        m/s^2.
    """
    prior = prior or Prior()
    dm = discrete_model(exp)
    run = covariance_run(dm, prior.covariance(exp, dm.state_names), steps)
    return run.sigma_of("g1", "g2", "g3")


def _point(args):
    return sigma_at_horizon(*args)


def sweep(
    experiments, hours: float = 24.0, prior=None, form: str = "sqrt", executor: Executor | None = None
) -> list[SweepPoint]:
    """sigma at T for each experiment, in order, mapped over ``executor`` (or serially).

    Parameters
    ----------
    experiments : iterable of Experiment
        The points.
    hours : float
        T, h.
    prior : Prior, optional
        Default ``Prior()``.
    form : str
        Covariance-run form.
    executor : Executor, optional
        Maps the points (default: serially).

    Returns
    -------
    list of SweepPoint
        In the order of ``experiments``.
    """
    if isinstance(experiments, (str, bytes, dict, set, frozenset)) or not hasattr(experiments, "__iter__"):
        raise ValueError(
            f"experiments must be a sequence of Experiment, got {type(experiments).__name__} {experiments!r:.60}"
        )
    experiments = [check_experiment(e, f"experiments[{i}]") for i, e in enumerate(experiments)]
    hours = check_positive("hours", hours)
    if prior is not None and not isinstance(prior, Prior):
        raise ValueError(f"prior must be a gravalign.Prior or None, got {type(prior).__name__}")
    parse_form(form)
    jobs = [(e, hours, prior, form) for e in experiments]
    mapper = executor.map if executor is not None else map
    return list(mapper(_point, jobs))


def latitude_sweep(
    latitudes, base: Experiment | None = None, executor: Executor | None = None, **kw
) -> list[SweepPoint]:
    """The paper's experiment (or ``base``) at each latitude (deg).

    Parameters
    ----------
    latitudes : iterable of float
        deg.
    base : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.
    executor : Executor, optional
        Maps the points (default: serially).
    **kw
        ``hours``, ``prior``, ``form`` of :func:`sweep`.

    Returns
    -------
    list of SweepPoint
        One per latitude.
    """
    latitudes = check_reals("latitudes", latitudes, *RANGES["latitude"])
    base = Experiment.paper() if base is None else check_experiment(base, "base")
    return sweep([base.replace(latitude=lat) for lat in latitudes], executor=executor, **kw)


def grade_sweep(grades=None, base: Experiment | None = None, executor: Executor | None = None, **kw) -> dict:
    """The experiment for each sensor grade: {grade name: SweepPoint}.

    Parameters
    ----------
    grades : dict, optional
        Grade name -> ``dict(sig_v=..., sig_f=...)`` (rad/s, m/s^2); default ``SENSOR_GRADES``.
    base : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.
    executor : Executor, optional
        Maps the points (default: serially).
    **kw
        ``hours``, ``prior``, ``form`` of :func:`sweep`.

    Returns
    -------
    dict
        Grade name -> SweepPoint.
    """
    if grades is not None and (
        not isinstance(grades, dict) or not grades or not all(isinstance(g, dict) for g in grades.values())
    ):
        raise ValueError(
            f"grades must be a non-empty dict: grade name -> dict(sig_v=..., sig_f=...), got {grades!r:.60}"
        )
    grades = grades or SENSOR_GRADES
    base = Experiment.paper() if base is None else check_experiment(base, "base")
    pts = sweep([base.replace(**g) for g in grades.values()], executor=executor, **kw)
    return dict(zip(grades, pts))


def as_array(points, names) -> np.ndarray:
    """sigma of the named states for a list of points.

    Parameters
    ----------
    points : sequence of SweepPoint
        The points.
    names : sequence of str
        State names.

    Returns
    -------
    (len(points), len(names)) array
        SI.
    """
    return np.array([[p[nm] for nm in names] for p in points])
