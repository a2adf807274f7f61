"""Studies of the chapter "Can a real INS weigh the Earth?": its long computations, started together.

The chapter's first cell is one call, :func:`start`: the flow-map check, the design sweeps, the
nonlinear-truth runs and the inu comparison go to the process pool the whole session shares
(:func:`gravalign.gridmap.shared_pool`, both cores) while the chapter reads on; each section then
collects what it needs by name.  Every job goes through :func:`gravalign.lessons.memo.memo`: the
book's build computes and stores it, a live notebook of the same library loads it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from gravalign._params import Experiment
from gravalign.case import Case
from gravalign.gridmap import shared_pool
from gravalign.lessons.memo import memo
from gravalign.realins import (
    TRUTH_CASES,
    aid_table,
    aided_truth,
    design_sweep,
    dwell_sweep,
    inu_comparison,
    inu_simulator_divergence,
    prior_echo,
    realisability,
    robust_design,
    sensitivity,
    solve_attitude_sigma,
    tide_effect,
    tide_residual_year,
    tide_year,
    tradeoff,
    truth_nees,
)
from gravalign.units import MGAL

__all__ = ["Studies", "start", "tide_residual_table"]


@dataclass
class Studies:
    """The chapter's computations under way.

    Attributes
    ----------
    exp : Experiment
        The experiment they share.
    jobs : dict
        Name -> future: ``"aid_table"`` (the chapter's table, prior marks on), ``"realisability"``,
        ``"attitude"`` (the attitude-reference sweep),
        ``"dwell"`` (the dwell sweep), ``"peer"`` (inu, 2 h, height aided), each label of
        :data:`~gravalign.realins.TRUTH_CASES` (its short ids), ``"prior_echo"`` (:func:`gravalign.realins.prior_echo`),
        ``"sensitivity"`` (:func:`gravalign.realins.sensitivity` of z180x180:30min),
        ``"design_z180"``, ``"design_fixed"`` (the design solver for z180:30min and a fixed IMU),
        ``"design_z180_mount"``, ``"design_fixed_mount"`` (the same with a 5″ mount bias),
        ``"robust"`` (:func:`gravalign.realins.robust_design` of z180x180:30min with a 5″ mount:
        the tie trade-off and the design with a 10 % margin and its headroom),
        ``"markov"`` (the white sigma against a 1-h Gauss-Markov reference error, z180x180:30min),
        ``"tide_year_flip_star"`` (the unmodelled tide's bias over 52 start dates of 2020,
        star-referenced horizontal), ``"tide_residual_flip"``, ``"tide_residual_z180"`` (the
        ground-tied unmodelled bias over the same dates and what is left of it when the INS
        subtracts the nominal tide model, :func:`gravalign.realins.tide_residual_year`; its
        ``unmodelled()`` is :func:`gravalign.realins.tide_year`'s result),
        ``"nees"`` (:func:`gravalign.realins.truth_nees` of the second truth case, 40 seeds),
        ``"tide_z180"`` (the unmodelled tide through z180:30min with the 1″ reference) and
        ``"divergence"`` (the nonlinear simulator against free-inertial inu in 3D, central and
        normal field).
    """

    exp: Experiment
    jobs: dict = field(default_factory=dict)

    def __getattr__(self, name: str):
        """``studies.attitude`` is the result of job ``"attitude"`` (waits for it): every job's
        result is an attribute, by the job's name (:meth:`result` for a name held in a variable).
        """
        if name.startswith("_") or name not in self.__dict__.get("jobs", {}):
            raise AttributeError(
                f"{type(self).__name__} has no attribute {name!r}; its studies are "
                f"{', '.join(sorted(self.__dict__.get('jobs', {})))}"
            )
        return self.jobs[name].result()

    def result(self, name: str):
        """The result of job ``name`` (waits for it).

        Parameters
        ----------
        name : str
            A key of :attr:`jobs`.

        Returns
        -------
        object
            What the study returns.
        """
        if name not in self.jobs:
            raise ValueError(f"name must be one of {sorted(self.jobs)}, got {name!r}")
        return self.jobs[name].result()

    def truth_runs(self) -> dict:
        """Short id of :data:`~gravalign.realins.TRUTH_CASES` -> its
        :class:`~gravalign.experiments.KalmanResult`.
        """
        return {key: self.result(key) for key in TRUTH_CASES}

    def aid_table(self, **kw):
        """:func:`gravalign.realins.aid_table` of :attr:`exp` (keywords passed on), through
        :func:`gravalign.lessons.memo.memo`: the started job for ``prior_marks=True`` (the
        chapter's table), else on the shared pool.
        """
        if kw == {"prior_marks": True} and "aid_table" in self.jobs:
            return self.result("aid_table")
        return memo(aid_table, self.exp, executor=shared_pool(), **kw)


def start(exp: Experiment | None = None) -> Studies:
    """Start the chapter's long computations on the shared pool.

    Parameters
    ----------
    exp : Experiment, optional
        Default ``Experiment.paper()``.

    Returns
    -------
    Studies
    """
    exp = exp or Experiment.paper()
    pool = shared_pool()

    def job(fn, *args, **kwargs):  # stored by the build, loaded by a live notebook (lessons.memo)
        return pool.submit(memo, fn, *args, **kwargs)

    # in the order the chapter needs them (the pool is first come, first served): the aid table
    # first, in one worker, so that its cell does not wait for the whole queue; the long design
    # studies of the last sections last, so that the chapter's own cells run beside them
    mount = ("attitude:1arcsec:mount=5arcsec",)
    flip = TRUTH_CASES["tilt-flip-att1"]  # the recommended design's filter, 40 seeds
    jobs = {
        "aid_table": job(aid_table, exp, prior_marks=True),
        "realisability": job(realisability, exp),
        "prior_echo": job(prior_echo, exp),
    }
    jobs.update({key: job(aided_truth, exp, c.variant, c.gravity, c.config, 3.0) for key, c in TRUTH_CASES.items()})
    jobs.update(
        {
            "nees": job(truth_nees, exp, flip.variant, flip.gravity, flip.config, 2.0, seeds=40),
            "attitude": job(design_sweep, exp),
            "dwell": job(dwell_sweep, exp),
            "design_z180": job(solve_attitude_sigma, exp, rotation="z180:30min"),
            "design_fixed": job(solve_attitude_sigma, exp, rotation=None),
            "design_z180_mount": job(solve_attitude_sigma, exp, rotation="z180:30min", aids=mount),
            "design_fixed_mount": job(solve_attitude_sigma, exp, rotation=None, aids=mount),
            "sensitivity": job(sensitivity, exp),
            "tide_z180": job(tide_effect, exp, rotation="z180:30min", aids=("attitude:1arcsec",)),
            # ground-tied, 52 starts of 2020: the unmodelled bias and what a subtracted model leaves
            "tide_residual_flip": job(tide_residual_year, exp, rotation="z180x180:30min", starts=52),
            "tide_year_flip_star": job(tide_year, exp, rotation="z180x180:30min", starts=52, frame="star"),
            "tide_residual_z180": job(tide_residual_year, exp, rotation="z180:30min", starts=52),
            "robust": job(robust_design, Case(exp=exp, rotation="z180x180:30min", aids=mount)),
            "markov": job(
                tradeoff,
                Case(exp=exp, rotation="z180x180:30min", aids=("attitude:1arcsec:markov=0.1arcsec/1h",)),
                "markov",
                fractions=(0.0, 0.5, 0.9),
            ),
            "peer": job(inu_comparison, 2.0, height_aided=True),
            "divergence": job(inu_simulator_divergence),
        }
    )
    return Studies(exp, jobs)


def tide_residual_table(results: dict, target: float = 1e-6):
    """The residual tide bias of each schedule and model-error case, as the chapter's table.

    Parameters
    ----------
    results : dict
        Schedule label -> :class:`~gravalign.realins.TideResidualYear`.
    target : float
        The target, m/s^2 (0.1 mGal): a worst value above it is marked.

    Returns
    -------
    gravalign.table.Table
        One row per schedule and case: median and worst ``|g_h|`` and ``|g3|`` over the start
        dates, mGal (a worst above the target marked "> target").
    """
    from gravalign.table import Table

    def worst(x):
        return f"{x / MGAL:.2g}" + (" (> target)" if x > target else "")

    rows = [
        (
            sched,
            r.labels[i],
            f"{r.median_h[i] / MGAL:.2g}",
            worst(r.worst_h[i]),
            f"{r.median_v[i] / MGAL:.2g}",
            worst(r.worst_v[i]),
        )
        for sched, r in results.items()
        for i in range(len(r.cases))
    ]
    return Table(("schedule", "tide model's error", "median |g_h| (mGal)", "worst", "median |g3|", "worst"), rows)
