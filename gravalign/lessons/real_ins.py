"""Studies of the chapter "Can a real INS weigh the Earth?": its long computations, started together.

The chapter's first cell is one call, :func:`start`: the flow-map check, the design sweeps, the
nonlinear-truth runs and the inu comparison go to the process pool the whole session shares
(:func:`gravalign.gridmap.shared_pool`, both cores) while the chapter reads on; each section then
collects what it needs by name.  Every job goes through :func:`gravalign.lessons.memo.memo`: the
book's build computes and stores it, a live notebook of the same library loads it.

Each later section is one call too (:func:`eigen_table`, :func:`design_solutions`,
:func:`robust_answer`, ...): it glues the numbers its prose quotes and returns the table its cell
shows, so the chapter's cells hold no unit conversion and no index into a result.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from gravalign._params import Experiment
from gravalign._prior import Prior
from gravalign.case import Case
from gravalign.gridmap import shared_pool
from gravalign.imu_errors import ImuErrors
from gravalign.lessons.memo import memo
from gravalign.lessons.show import markdown, values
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
from gravalign.units import ARCSEC, MGAL, PPM

SF_SCHEDULES = ("z180:30min", "z90:30min", "z180x180:30min")  #: the schedules of the scale-factor trade-off

__all__ = [
    "Studies",
    "start",
    "tide_residual_table",
    "eigen_table",
    "gnss_numbers",
    "prior_echo_table",
    "truth_table",
    "nees_table",
    "longitude_terms",
    "ambiguity_figure",
    "deflection_numbers",
    "separation_figure",
    "design_figure",
    "design_solutions",
    "sensitivity_figure",
    "tide_numbers",
    "tide_year_table",
    "tide_residual_numbers",
    "plain_answer_numbers",
    "robust_answer",
    "scale_factor_figure",
    "confirmation_cases",
    "confirmation_json",
    "confirmation_numbers",
    "stored_confirmation",
    "markov_figure",
    "divergence_table",
    "SF_SCHEDULES",
    "CONFIRMATION",
    "CONFIRMATION_PRIORS",
]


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
            "design_z180": job(solve_attitude_sigma, exp, rotation="z180:30min", headroom=True),
            "design_fixed": job(solve_attitude_sigma, exp, rotation=None, headroom=True),
            "design_z180_mount": job(solve_attitude_sigma, exp, rotation="z180:30min", aids=mount, headroom=True),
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
            # schedules x the accelerometer scale factor
            **{
                f"sf_{rot}": job(
                    tradeoff,
                    Case(exp=exp, rotation=rot, aids=("attitude:1arcsec",), imu=ImuErrors(accel_scale=0.01 * PPM)),
                    "accel_scale",
                    fractions=(0.0, 0.5, 0.9),
                )
                for rot in SF_SCHEDULES
            },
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


# --- the chapter's sections: each function is one cell; it glues the numbers its prose names
# (gravalign.lessons.show.values: mGal, arcsec, h or % as each docstring says) and returns
# the table the cell shows


def _studies(studies):
    """``studies`` if it is the chapter's :class:`Studies` (from :func:`start`); else a ValueError."""
    from gravalign.validation import check_instance

    return check_instance("studies", studies, Studies, "the Studies of gravalign.lessons.real_ins.start(exp)")


def _table(table):
    """``table`` if it is an :class:`~gravalign.realins.AidTable`; else a ValueError."""
    from gravalign.realins import AidTable
    from gravalign.validation import check_instance

    return check_instance("table", table, AidTable, "an AidTable (gravalign.realins.aid_table, studies.aid_table())")


def _hours(table, hours) -> float:
    """``hours`` if the table holds that time (h); else a ValueError listing the times it holds."""
    if isinstance(hours, bool) or not isinstance(hours, (int, float)) or float(hours) not in table.hours:
        raise ValueError(f"hours must be one of the table's times {list(table.hours)} (h), got {hours!r}")
    return float(hours)


def eigen_table(exp: Experiment):
    """The psi-angle model's eigen-periods against their closed forms; glues ``psi_rel``,
    ``schuler_min``, ``foucault_h``, ``vert_efold``.

    Parameters
    ----------
    exp : Experiment

    Returns
    -------
    IPython.display.Markdown
        Schuler period (min), Foucault period (h) and vertical e-fold time (s): model and closed form.
    """
    from gravalign.realins import eigen_periods, psi_equivalence

    psi, eig = memo(psi_equivalence, exp), memo(eigen_periods, exp)
    values(
        {
            "psi_rel": psi.rel_diff,
            "schuler_min": eig.schuler_min,
            "foucault_h": eig.foucault_h,
            "vert_efold": eig.vertical_efold_s,
        }
    )
    return markdown(
        f"| quantity | model | closed form |\n|---|---|---|\n"
        f"| Schuler period (min) | {eig.schuler_min:.4g} | {eig.schuler_closed_min:.4g} |\n"
        f"| Foucault period (h) | {eig.foucault_h:.4g} | {eig.foucault_closed_h:.4g} |\n"
        f"| vertical e-fold time (s) | {eig.vertical_efold_s:.4g} | {eig.vertical_closed_s:.4g} |"
    )


def gnss_numbers(table, hours: float = 24.0) -> None:
    """Glue the GNSS-only numbers of the aid table at ``hours``: ``east_gnss``, ``north_gnss``,
    ``vert_gnss``, ``derived_g2`` (mGal) and ``tilt_gnss`` (arcsec).

    Parameters
    ----------
    table : gravalign.realins.AidTable
    hours : float
        One of the table's times, h.
    """
    hours = _hours(_table(table), hours)
    gn = table.row("derived-gradient", "GNSS only")
    values(
        {
            "east_gnss": gn.sigma_g[hours][0] / MGAL,
            "north_gnss": gn.sigma_g[hours][1] / MGAL,
            "vert_gnss": gn.sigma_g[hours][2] / MGAL,
            "derived_g2": table.row("derived", "GNSS only").sigma_g[hours][1] / MGAL,
            "tilt_gnss": gn.sigma_beta[hours][1] / ARCSEC,
        }
    )


def prior_echo_table(studies: Studies):
    """The prior's echo in the GNSS-only sigma(g_h); glues ``echo_1m``, ``echo_100m``,
    ``cons_default``, ``cons_1e5`` and ``cons_g3`` (sigma(g3) under the consistent prior), mGal.

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    gravalign.table.Table
    """
    _studies(studies)
    from gravalign._prior import Prior

    echo = studies.prior_echo
    cons = memo(Case(exp=studies.exp, prior=Prior(init="consistent")).run)
    values(
        {
            "echo_1m": echo.independent[0] / MGAL,
            "echo_100m": echo.independent[2] / MGAL,
            "cons_default": echo.consistent[0] / MGAL,
            "cons_1e5": echo.consistent[1] / MGAL,
            "cons_g3": cons.sigma_g[2] / MGAL,
        }
    )
    return echo.table()


def truth_table(studies: Studies):
    """RMS of z over hours 1-3 of each filter against the nonlinear simulator; glues
    ``dq3_open`` (m: |dq3| after 3 h of the computed-position gravity without aids).

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    gravalign.table.Table
    """
    _studies(studies)
    from gravalign.lessons.kalman import z_table

    runs = studies.truth_runs()
    values({"dq3_open": abs(runs["gradient-gnss"].x[-1, 2])})
    labelled = {TRUTH_CASES[k].label: r for k, r in runs.items()}
    return z_table(
        labelled,
        ("g1", "g2", "g3", "beta1", "beta2", "beta3", "dq1", "dq3"),
        start_hours=1.0,
        header="filter / simulator",
        code_labels=False,
    )


def nees_table(studies: Studies):
    """Mean z^2 over the seeds per state, inside the 99 % interval or not; glues ``nees_lo``,
    ``nees_hi`` (the interval).

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    gravalign.table.Table
    """
    _studies(studies)
    from gravalign.table import Table

    nees = studies.nees
    values({"nees_lo": nees.interval[0], "nees_hi": nees.interval[1]})
    return Table(
        ("state", "mean z² (40 seeds)", "inside the 99 % interval"),
        [(n, f"{nees.mean_z2[n]:.3g}", str(nees.consistent[n])) for n in nees.names],
    )


def longitude_terms(exp: Experiment):
    """The attitude part of the direction a biased reference leaves, term by term; glues
    ``lon_angle`` (arcsec from the spin axis) and ``lon_cf`` (relative difference from the
    closed form).

    Parameters
    ----------
    exp : Experiment

    Returns
    -------
    IPython.display.Markdown
    """
    from gravalign.realins import longitude_direction

    lon = memo(longitude_direction, exp)  # attitude:1arcsec:bias=5arcsec, 30 digits
    values({"lon_angle": lon.angle_arcsec, "lon_cf": lon.closed_form_diff})
    return markdown(" + ".join(f"{v:+.3g} {k}" for k, v in lon.null_space[0].items()))


def ambiguity_figure(exp: Experiment) -> None:
    """Glue the figure ``ambiguity`` (g1 against beta2, GNSS only and a 1″ reference) and
    ``corr_gnss`` (their correlation after 24 h with GNSS only).

    Parameters
    ----------
    exp : Experiment
    """
    from gravalign.figures import pair_plot
    from gravalign.lessons.show import figure
    from gravalign.realins import CONFIGS, pair_study

    amb = memo(pair_study, exp, "g1", "beta2", configs=(CONFIGS["gnss"], CONFIGS["att1"]))
    figure("ambiguity", pair_plot(amb, "east anomaly g1 and tilt about north β2 (×|G0|), realisable model"))
    values({"corr_gnss": amb.corr["GNSS only"][-1]})


def deflection_numbers(exp: Experiment) -> None:
    """Glue the horizontal g of a 1″, 5″ and 30″ deflection (``defl_1``, ``defl_5``,
    ``defl_30``, mGal) and the deflection of 0.1 mGal (``target_arcsec``).

    Parameters
    ----------
    exp : Experiment
    """
    from gravalign.realins import deflection_mgal, mgal_to_deflection_arcsec

    values(
        {
            "defl_1": deflection_mgal(1.0, exp=exp),
            "defl_5": deflection_mgal(5.0, exp=exp),
            "defl_30": deflection_mgal(30.0, exp=exp),
            "target_arcsec": mgal_to_deflection_arcsec(0.1, exp=exp),
        }
    )


def separation_figure(exp: Experiment) -> None:
    """Glue the figure ``separation`` (g3 against f3 under three schedules) and ``sep_flip``
    (sigma(g3) after 24 h with the flip, mGal).

    Parameters
    ----------
    exp : Experiment
    """
    from gravalign.figures import pair_plot
    from gravalign.lessons.show import figure
    from gravalign.realins import AidConfig, pair_study

    rot = (AidConfig("fixed"), AidConfig("z180", "z180:30min"), AidConfig("z180x180", "z180x180:30min"))
    sep = memo(pair_study, exp, "g3", "f3", configs=rot)
    figure("separation", pair_plot(sep, "vertical anomaly g3 and vertical accelerometer error f3, realisable model"))
    values({"sep_flip": sep.sigma_first["z180x180"][-1] / MGAL})


def design_figure(studies: Studies, table) -> None:
    """Glue the figure ``design`` (the attitude-reference and dwell sweeps),
    ``vert_rot_max`` (the largest sigma(g3) of the turned designs, mGal) and ``law_off_min``,
    ``law_off_max`` (%: how far the closed form |G0| sigma_a / sqrt(N) is from the filter's
    horizontal sigma of the flip schedule between 1 and 10 arcsec).

    Parameters
    ----------
    studies : Studies
    table : gravalign.realins.AidTable
        For the accelerometers' sigma^f.
    """
    _studies(studies), _table(table)
    import numpy as np

    from gravalign.figures import design_plot
    from gravalign.lessons.show import figure

    att, dwell = studies.attitude, studies.dwell
    figure("design", design_plot(att, dwell, target=1e-6, sigma_f=table.sigma_f))
    # the closed form |G0| sigma_a / sqrt(N) of a tilt known from N white samples, against the
    # filter's horizontal sigma of the flip schedule between 1 and 10 arcsec
    exp = studies.exp
    n = round(att.hours * 3600 / exp.h)
    g0 = exp.site.gm / exp.site.radius**2
    sel = (att.x >= 1.0 - 1e-9) & (att.x <= 10.0 + 1e-9)
    law = g0 * att.x[sel] * ARCSEC / np.sqrt(n)
    off = np.abs(law / att.horizontal["z180x180:30min"][sel] - 1)
    values(
        {
            "vert_rot_max": max(att.vertical["z180x180:30min"].max(), dwell.vertical[next(iter(dwell.vertical))].max())
            / MGAL,
            "law_off_min": 100 * off.min(),
            "law_off_max": 100 * off.max(),
        }
    )


def design_solutions(studies: Studies):
    """The design solver's answer for each schedule and mount; glues ``a_att``,
    ``a_att_z180``, ``a_att_fixed``, ``a_att_z180_mount`` (arcsec, rounded down: the printed value
    meets), ``z180_g3_margin`` (%: sigma(g3) under the target, one component), ``fixed_mount_src``
    and the limit of each reachable design in words (``a_limit_flip``, ``a_limit_z180``,
    ``a_limit_fixed``, ``a_limit_z180_mount``: :func:`gravalign.realins.limit_words`).

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    IPython.display.Markdown
        :func:`gravalign.realins.design_table` of the five designs.
    """
    _studies(studies)
    from gravalign.realins import design_table, limit_words

    sol = memo(solve_attitude_sigma, studies.exp, rotation="z180x180:30min", hours=24.0, target=1e-6, headroom=True)
    sols = {
        "z180x180:30min": sol,
        "z180:30min": studies.design_z180,
        "fixed IMU": studies.design_fixed,
        "z180:30min, 5″ mount": studies.design_z180_mount,
        "fixed IMU, 5″ mount": studies.design_fixed_mount,
    }
    values(
        {
            "a_att": sol.stated_sigma / ARCSEC,
            "a_att_z180": sols["z180:30min"].stated_sigma / ARCSEC,
            "a_att_fixed": sols["fixed IMU"].stated_sigma / ARCSEC,
            "z180_g3_margin": 100 * (1 - sols["z180:30min"].sigma_g[2] / 1e-6),
            "a_limit_flip": limit_words(sol),
            "a_limit_z180": limit_words(sols["z180:30min"]),
            "a_limit_fixed": limit_words(sols["fixed IMU"]),
            "a_limit_z180_mount": limit_words(sols["z180:30min, 5″ mount"]),
            "a_att_z180_mount": sols["z180:30min, 5″ mount"].stated_sigma / ARCSEC,
            "fixed_mount_src": sols["fixed IMU, 5″ mount"].limiting_source,
        }
    )
    return markdown(design_table(sols))


def sensitivity_figure(studies: Studies) -> None:
    """Glue the figure ``sensitivity`` and the bars the prose names: ``sf_per_ppm``, ``tie_gh``,
    ``tide_bias_v``, ``tide_bias_h`` (mGal), ``tie_closed`` (the
    closed form of a 0.1″ tie, mGal), ``sf_needed_ppm`` (the accelerometer scale factor the target
    allows, ppm) and ``sens_words`` (:meth:`gravalign.realins.Sensitivity.words`).

    Parameters
    ----------
    studies : Studies
    """
    _studies(studies)
    from gravalign.figures import sensitivity_plot
    from gravalign.lessons.show import figure
    from gravalign.realins import deflection_mgal

    sens = studies.sensitivity
    figure("sensitivity", sensitivity_plot(sens))
    values(
        {
            "sf_per_ppm": sens.bar("accel_sf").sigma_v / MGAL,
            "tie_gh": sens.bar("tie").sigma_h / MGAL,
            "tie_closed": deflection_mgal(0.1, exp=studies.exp),
            "tide_bias_v": sens.bar("tide").bias_v / MGAL,
            "tide_bias_h": sens.bar("tide").bias_h / MGAL,
            # sigma(g3) >= F3 sigma(S) (the bar is at 1 ppm): the scale factor the target needs, ppm
            "sf_needed_ppm": sens.target / sens.bar("accel_sf").sigma_v,
            "sens_words": sens.words(),
        }
    )


def tide_numbers(studies: Studies) -> None:
    """Glue the tide's peaks at the site (``tide_v``, ``tide_h``) and the bias it leaves in g3
    through z180:30min (``tide_z180_v``), mGal.

    Parameters
    ----------
    studies : Studies
    """
    _studies(studies)
    from gravalign.gravity import tide_peaks

    tp, tz = tide_peaks(studies.exp.site.latitude), studies.tide_z180
    values(
        {
            "tide_v": tp.vertical / MGAL,
            "tide_h": tp.horizontal / MGAL,
            "tide_z180_v": abs(tz.final_error[2]) / MGAL,
        }
    )


def _residual_years(studies: Studies) -> dict:
    """Schedule -> :class:`~gravalign.realins.TideResidualYear` (ground-tied, 52 starts of
    2020), for :func:`tide_year_table` and :func:`tide_residual_numbers`.

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    dict
        ``"z180x180"`` and ``"z180"``.
    """
    _studies(studies)
    return {"z180x180": studies.tide_residual_flip, "z180": studies.tide_residual_z180}


def tide_year_table(studies: Studies):
    """The unmodelled tide's bias over the year, per schedule and frame; glues
    ``ty_flip_worst_h``, ``ty_star_worst_h``, ``ty_z180_worst_v``, ``ty_z180_median_v`` (mGal).

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    gravalign.table.Table
        Median and worst |bias| of g_h and g3 over the start dates, mGal.
    """
    from gravalign.table import Table

    tr = _residual_years(studies)
    ty = {
        "z180x180, ground-tied": tr["z180x180"].unmodelled(),
        "z180x180, star-referenced": studies.tide_year_flip_star,
        "z180, ground-tied": tr["z180"].unmodelled(),
    }
    values(
        {
            "ty_flip_worst_h": ty["z180x180, ground-tied"].worst_h / MGAL,
            "ty_star_worst_h": ty["z180x180, star-referenced"].worst_h / MGAL,
            "ty_z180_worst_v": ty["z180, ground-tied"].worst_v / MGAL,
            "ty_z180_median_v": ty["z180, ground-tied"].median_v / MGAL,
        }
    )
    return Table(
        ("schedule, horizontal referred to", "median |bias g_h| (mGal)", "worst", "median |bias g3|", "worst"),
        [
            (
                k,
                f"{y.median_h / MGAL:.3g}",
                f"{y.worst_h / MGAL:.3g}",
                f"{y.median_v / MGAL:.3g}",
                f"{y.worst_v / MGAL:.3g}",
            )
            for k, y in ty.items()
        ],
    )


def tide_residual_numbers(studies: Studies):
    """What a subtracted tide model leaves; glues ``tr_perm_h``, ``tr_perm_v`` (the permanent
    tide's part), ``tr_coast_h``, ``tr_coast_v`` (coastal loading), ``tr_love_v`` (a Love-number
    error) and ``tr_clock`` (a clock error), mGal.

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    gravalign.table.Table
        :func:`tide_residual_table` of both schedules.
    """
    tr = _residual_years(studies)
    values(
        {
            "tr_perm_h": abs(tr["z180x180"].permanent[1]) / MGAL,
            "tr_perm_v": abs(tr["z180x180"].permanent[2]) / MGAL,
            "tr_coast_h": max(r.case("loading:coastal")["worst_h"] for r in tr.values()) / MGAL,
            "tr_coast_v": tr["z180"].case("loading:coastal")["worst_v"] / MGAL,
            "tr_love_v": tr["z180"].case("love")["worst_v"] / MGAL,
            "tr_clock": max(max(r.case("clock")["worst_h"], r.case("clock")["worst_v"]) for r in tr.values()) / MGAL,
        }
    )
    return tide_residual_table(tr)


def plain_answer_numbers(studies: Studies, table, hours: float = 24.0) -> None:
    """Glue the chapter's plain answers (:func:`gravalign.realins.plain_answers`): ``a_east``,
    ``a_min_norot``, ``a_min_rot`` (mGal), ``a_min_rot_state``, ``a_meets``, and the best east
    sigma the data decide, ``a_east_best`` (mGal) with its configuration ``a_east_best_cfg``.

    Parameters
    ----------
    studies : Studies
    table : gravalign.realins.AidTable
    hours : float
        One of the table's times, h.
    """
    _studies(studies)
    hours = _hours(_table(table), hours)
    from gravalign.realins import plain_answers

    ans = plain_answers(table, studies.attitude)
    east = [
        (r.sigma_g[hours][0], r.config)
        for r in table.rows
        if r.variant == "derived-gradient" and not r.prior_limited[hours][0]
    ]
    values(
        {
            "a_east": ans.east_gnss / MGAL,
            "a_min_norot": ans.min_no_rotation / MGAL,
            "a_min_rot": ans.min_rotation / MGAL,
            "a_min_rot_state": ans.min_rotation_state,
            "a_meets": ", ".join(k for k, v in ans.meets.items() if v) or "none",
            "a_east_best": min(east)[0] / MGAL,
            "a_east_best_cfg": min(east)[1],
        }
    )


def robust_answer(studies: Studies):
    """The robust design: glues ``r_tie_max``, ``r_tie``, ``r_sigma`` (arcsec), ``r_sentence``,
    ``r_margin`` (%), ``r_room`` and ``r_room_src`` (the least headroom of a stated source, the
    reference aside, and that source) and the figure ``tie_tradeoff``.

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    IPython.display.Markdown
        :func:`gravalign.realins.headroom_table` of the design.
    """
    _studies(studies)
    from gravalign.figures import tradeoff_plot
    from gravalign.lessons.show import figure
    from gravalign.realins import headroom_table

    robust = studies.robust
    values(
        {
            "r_tie_max": robust.tradeoff.largest / ARCSEC,
            "r_tie": robust.tie / ARCSEC,
            "r_sentence": robust.sentence,
            "r_sigma": robust.solution.stated_sigma / ARCSEC,
            "r_margin": 100 * robust.solution.margin,
            "r_room": robust.solution.tightest[1],
            "r_room_src": robust.solution.tightest[0],
        }
    )
    figure("tie_tradeoff", tradeoff_plot(robust.tradeoff))
    return markdown(headroom_table(robust.solution))


def scale_factor_figure(studies: Studies) -> None:
    """Glue the figure ``sf_tradeoff`` (the largest reference sigma against the accelerometer scale
    factor, one curve per schedule) and ``sf_largest_<schedule>`` (the largest scale factor a perfect
    reference tolerates, ppm; NaN where even none meets).

    Parameters
    ----------
    studies : Studies
    """
    _studies(studies)
    from gravalign.figures import tradeoff_plot
    from gravalign.lessons.show import figure

    trades = {rot: studies.result(f"sf_{rot}") for rot in SF_SCHEDULES}
    import numpy as np

    values({f"sf_largest_{rot.split(':')[0]}": t.largest / PPM for rot, t in trades.items()})
    spread = [np.ptp(t.attitude_sigma) / np.max(t.attitude_sigma) for t in trades.values() if len(t.attitude_sigma)]
    values({"sf_flat_pct": 100 * max(spread)})
    figure("sf_tradeoff", tradeoff_plot(trades))


CONFIRMATION = "chapter-robust.json"  #: the stored Monte Carlo of the robust design (gravalign/report/examples)
CONFIRMATION_PRIORS = {"default": Prior(), "coarse-aligned": Prior(beta=20 * ARCSEC)}  #: its two priors


def confirmation_cases(robust) -> dict:
    """The robust design as stated (reference at its stated sigma, its tie, the 5″ mount, the
    paper's errors), under the chapter's prior and after a 20-arcsec coarse alignment.

    Parameters
    ----------
    robust : gravalign.realins.RobustDesign

    Returns
    -------
    dict
        Prior label -> Case.
    """
    from gravalign.aids import Aid

    ref = Aid("attitude", robust.solution.stated_sigma, bias=robust.tie, mount=5 * ARCSEC)
    exp = Experiment.paper()
    return {k: Case(exp=exp, rotation="z180x180:30min", aids=(ref,), prior=p) for k, p in CONFIRMATION_PRIORS.items()}


def confirmation_json(robust, seeds: int = 100, executor=None) -> str:
    """The nonlinear Monte Carlo of each of :func:`confirmation_cases` (:func:`gravalign.report.confirm_design`),
    as the JSON the package stores (:data:`CONFIRMATION`; a test regenerates it byte for byte).

    Parameters
    ----------
    robust : gravalign.realins.RobustDesign
    seeds : int
    executor : optional
        As :func:`gravalign.report.confirm_design`.

    Returns
    -------
    str
    """
    import json

    from gravalign.report import confirm_design

    out = {}
    for k, case in confirmation_cases(robust).items():
        mc = confirm_design(case, seeds=seeds, target=1e-6, executor=executor)
        out[k] = {"case": case.setup(), "monte_carlo": mc.as_dict()}
    return json.dumps(out, indent=1, sort_keys=True, allow_nan=False) + "\n"


def stored_confirmation() -> dict:
    """The stored Monte Carlo of the robust design (:data:`CONFIRMATION`): prior label ->
    {"case": Case.setup(), "monte_carlo": MonteCarlo.as_dict()} (JSON, never run).
    """
    import json
    from importlib import resources

    return json.loads((resources.files("gravalign.report") / "examples" / CONFIRMATION).read_text("utf-8"))


def confirmation_numbers(studies: Studies) -> None:
    """Glue the stored Monte Carlo of the robust design (:data:`CONFIRMATION`): for each prior
    (``default``, ``coarse``) the verdict (``mc_<prior>_verdict``), NEES of g1..3 (``mc_<prior>_nees1..3``)
    and the RMS of g3 against its claim (``mc_<prior>_ratio3``); the store is refused if its
    cases are not this chapter's robust design.

    Parameters
    ----------
    studies : Studies
    """
    import json

    _studies(studies)
    stored = stored_confirmation()
    cases = confirmation_cases(studies.robust)
    for k, case in cases.items():
        if k not in stored or stored[k]["case"] != json.loads(json.dumps(case.setup())):
            raise ValueError(
                f"the stored Monte Carlo ({CONFIRMATION}) is not of this chapter's robust design ({k} prior): "
                "regenerate it with gravalign.lessons.real_ins.confirmation_json"
            )
        mc = stored[k]["monte_carlo"]
        key = k.split("-")[0]
        values(
            {
                f"mc_{key}_verdict": mc["verdict"],
                f"mc_{key}_nees1": mc["nees"][0],
                f"mc_{key}_nees2": mc["nees"][1],
                f"mc_{key}_nees3": mc["nees"][2],
                f"mc_{key}_ratio3": mc["rms"][2] / mc["claimed_sigma"][2],
            }
        )
    values({"mc_seeds": min(len(stored[k]["monte_carlo"]["seeds"]) for k in cases)})


def markov_figure(studies: Studies) -> None:
    """Glue ``mk_max`` (the largest white sigma beside a 1-h Gauss-Markov reference error,
    arcsec) and the figure ``markov_tradeoff``.

    Parameters
    ----------
    studies : Studies
    """
    _studies(studies)
    from gravalign.figures import tradeoff_plot
    from gravalign.lessons.show import figure

    mk = studies.markov
    values({"mk_max": mk.largest / ARCSEC})
    figure("markov_tradeoff", tradeoff_plot(mk))


def divergence_table(studies: Studies):
    """Hours the nonlinear simulator and free-inertial inu stay within tolerance, per injected
    error and field; glues ``div_central``, ``div_normal`` (the least of each, h).

    Parameters
    ----------
    studies : Studies

    Returns
    -------
    IPython.display.Markdown
    """
    _studies(studies)
    div = studies.divergence  # inu_simulator_divergence(4 h), per injected error
    values(
        {
            "div_central": min(v["central"] for v in div.hours_within.values()),
            "div_normal": min(v["normal"] for v in div.hours_within.values()),
        }
    )
    return markdown(
        "| injected error | central field (h) | normal field (h) |\n|---|---|---|\n"
        + "\n".join(f"| {k} | {v['central']:.3g} | {v['normal']:.3g} |" for k, v in div.hours_within.items())
    )
