"""Experiments of the chapter "Can a real INS weigh the Earth?", returning frozen dataclasses.

* :func:`realisability` -- which gravity mechanisation a real INS can implement and which model
  variant its flow map matches;
* :func:`run_config` / :func:`aid_table` -- sigma of g (and beta, dq) at 1 h and 24 h and the rank
  for model variants x aid configurations (GNSS only, attitude / azimuth references, indexing);
* :func:`aided_truth` -- one filter run against the nonlinear simulator, aided and turned.

The flow-map check and the nonlinear-truth run are in :mod:`gravalign.realins`
(``_truth``).

The design studies (sweeps, the tilt / g / f pairs, the plain answers) are in
:mod:`gravalign.realins`.

Units: SI inside; the tables print mGal (1e-5 m/s^2) and arcsec.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gravalign._frames import columns
from gravalign._params import Experiment, check_experiment
from gravalign._prior import Prior
from gravalign.aids import check_aids
from gravalign.case import G_NAMES, Case
from gravalign.imu_errors import ImuErrors
from gravalign.observability import gramian_observability
from gravalign.rotation import parse_rotation
from gravalign.table import Table
from gravalign.units import ARCSEC, MGAL
from gravalign.validation import check_instance


@dataclass(frozen=True)
class AidConfig:
    """An aid configuration: a label, an indexing schedule spec and aid specs.

    Attributes
    ----------
    label : str
        What the tables show.
    rotation : str or None
        Indexing schedule spec (:func:`gravalign.rotation.parse_rotation`), None: no turns.
    aids : tuple of str
        Aid specs (:func:`gravalign.aids.parse_aid`).
    """

    label: str
    rotation: str | None = None
    aids: tuple = ()

    def __post_init__(self):
        if not isinstance(self.label, str):
            raise ValueError(f"label must be a string, got {self.label!r:.40}")
        if self.rotation is not None:
            parse_rotation(self.rotation, "rotation")  # a spec or a RotationSchedule
        check_aids(self.aids)
        if isinstance(self.aids, str):  # one spec, not a sequence of letters
            object.__setattr__(self, "aids", (self.aids,))
        else:
            object.__setattr__(self, "aids", tuple(self.aids or ()))


#: the chapter's aid configurations by short id (the table's rows, in this order)
CONFIGS = {
    "gnss": AidConfig("GNSS only"),
    "att1": AidConfig("+ attitude 1″", None, ("attitude:1arcsec",)),
    "att1-bias5": AidConfig("+ attitude 1″, 5″ bias", None, ("attitude:1arcsec:bias=5arcsec",)),
    "az10": AidConfig("+ azimuth 10″", None, ("azimuth:10arcsec",)),
    "z180": AidConfig("+ 2-position z180", "z180:30min"),
    "z90": AidConfig("+ 4-position z90", "z90:30min"),
    "flip": AidConfig("+ z180 with east flip", "z180x180:30min"),
    "flip-att1": AidConfig("+ flip rotation + attitude 1″", "z180x180:30min", ("attitude:1arcsec",)),
}


@dataclass(frozen=True)
class TruthCase:
    """A nonlinear-truth case of the chapter: a filter model against the simulator.

    Attributes
    ----------
    label : str
        The table's row label.
    variant : str
        Model variant of the filter.
    gravity : str
        The simulator's gravity mechanisation (:data:`gravalign.simulation.GRAVITY_MODES`).
    config : AidConfig
        Rotation and aids.
    """

    label: str
    variant: str
    gravity: str
    config: AidConfig


#: nonlinear-truth cases of the chapter by short id
TRUTH_CASES = {
    "tilt-gnss": TruthCase("`derived-tilt` / G0(q_GNSS), GNSS only", "derived-tilt", "constant", CONFIGS["gnss"]),
    "tilt-flip-att1": TruthCase(
        "`derived-tilt` / G0(q_GNSS), flip rotation + attitude 1″", "derived-tilt", "constant", CONFIGS["flip-att1"]
    ),
    "gradient-gnss": TruthCase(
        "`derived-gradient` / G0(q^), GNSS only", "derived-gradient", "computed", CONFIGS["gnss"]
    ),
}

#: (label, variant): the printed model, eq. (5) with derived signs, and the two realisable ones
MODELS = (
    ("paper", "paper"),
    ("derived (eq. 5)", "derived"),
    ("realisable: G0(q^)", "derived-gradient"),
    ("realisable: G0(q_GNSS)", "derived-tilt"),
)


def run_config(
    exp: Experiment,
    variant: str,
    config: AidConfig,
    hours: float = 24.0,
    prior=None,
    form: str = "sqrt",
    keep: bool = False,
    imu=None,
):
    """(model, P0, FilterRun) of one variant and aid configuration over ``hours``.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, step h.
    variant : str
        Model variant.
    config : AidConfig
        Rotation and aids.
    hours : float
        Horizon, h, > 0 (at least one step).
    prior : Prior, optional
        Prior of the states of eq. (3).
    form : str
        Covariance-run form (``"sqrt"``: square-root filter).
    keep : bool
        Keep the gains (needed by :func:`gravalign.kalman.filter_data`).
    imu : ImuErrors, optional
        Errors a real IMU and GNSS have beyond eq. (6) (:mod:`gravalign.imu_errors`: scale
        factors, ARW, Gauss-Markov GNSS, GNSS velocity noise, turn jumps); None or all off:
        the paper's model.  With ``prior=Prior(init="consistent")`` the correlated GNSS error
        enters the fix too.

    Returns
    -------
    model : ModelSchedule
        The (possibly rotating, aided) model.
    P0 : (n, n) array
        Prior covariance, SI^2.
    run : FilterRun
        The covariance run.
    """
    check_experiment(exp)
    check_config(config)
    if imu is not None and not isinstance(imu, ImuErrors):
        raise ValueError(f"imu must be an ImuErrors (gravalign.imu_errors) or None, got {type(imu).__name__}")
    if prior is not None and not isinstance(prior, Prior):
        raise ValueError(f"prior must be a Prior or None, got {type(prior).__name__}")
    done = config_case(exp, variant, config, hours, prior, form, imu).run(keep=keep)
    return done.model, done.P0, done.run


def config_case(
    exp: Experiment, variant: str, config: AidConfig, hours: float = 24.0, prior=None, form: str = "sqrt", imu=None
) -> Case:
    """The :class:`~gravalign.case.Case` of a variant and an aid configuration (the arguments of
    :func:`run_config`; None: no IMU errors, the default prior).
    """
    return Case(
        exp=exp,
        variant=variant,
        rotation=config.rotation,
        aids=config.aids,
        imu=ImuErrors() if imu is None else imu,
        prior=Prior() if prior is None else prior,
        hours=hours,
        form=form,
    )


def check_config(config, name: str = "config") -> AidConfig:
    """``config`` if it is an :class:`AidConfig` whose rotation and aids parse; else a
    ``ValueError`` naming ``name``.
    """
    check_instance(name, config, AidConfig, "an AidConfig (e.g. AidConfig('GNSS only'))")
    if config.rotation is not None:
        parse_rotation(config.rotation, f"{name}.rotation")
    check_aids(config.aids, f"{name}.aids")
    return config


@dataclass(frozen=True)
class TableRow:
    """One cell row of :class:`AidTable` (SI: m/s^2, rad, m).

    Attributes
    ----------
    model, variant, config : str
        Model label, variant name, configuration label.
    sigma_g, sigma_beta, sigma_dq : dict
        hour -> (3,) sigma of g1..3 (m/s^2), beta1..3 (rad), dq1..3 (m).
    rank : int or None
        Rank of the aided model (None: not computed).
    n : int
        Number of states.
    g_estimable : dict
        {"g1": bool, ...} (empty without the rank).
    null_space : tuple of dict
        Unobservable directions, {state: coefficient}.
    prior_limited : dict
        hour -> (3,) bools, True where sigma(g1..3) is prior-limited
        (:func:`gravalign.kalman.prior_limits`; empty unless the table was made with ``prior_marks``).
    """

    model: str
    variant: str
    config: str
    sigma_g: dict  # hour -> (3,) sigma(g1..3)
    sigma_beta: dict  # hour -> (3,)
    sigma_dq: dict  # hour -> (3,)
    rank: int | None
    n: int
    g_estimable: dict
    null_space: tuple
    prior_limited: dict = field(default_factory=dict)


@dataclass(frozen=True)
class AidTable:
    """sigma of g at the given hours and the rank, for models x aid configurations.

    Attributes
    ----------
    rows : tuple of TableRow
        One per model and configuration.
    hours : tuple of float
        Times reported, h.
    sigma_f : float
        Accelerometer sigma of the experiment, m/s^2.
    rank_dps : int or None
        Digits of the ranks (None: not computed).
    seconds : float
        Wall time of the table, s.
    """

    rows: tuple
    hours: tuple
    sigma_f: float
    rank_dps: int | None
    seconds: float

    def row(self, variant: str, config: str) -> TableRow:
        """The row of a variant name and a configuration label.

        Parameters
        ----------
        variant : str
            Variant name.
        config : str
            Configuration label.

        Returns
        -------
        TableRow
            The first matching row.
        """
        for r in self.rows:
            if r.variant == variant and r.config == config:
                return r
        raise ValueError(f"no row for variant {variant!r} and configuration {config!r}")

    def table(self, variants=None) -> Table:
        """The table in mGal, one row per model and configuration.

        Parameters
        ----------
        variants : sequence of str, optional
            Only these variants (default: all).

        Returns
        -------
        Table
            Model, aids, sigma(g1..3) at each hour (mGal; "(prior)" after a prior-limited one), rank.
        """
        hs = self.hours
        head = ["model", "aids"] + [f"σ(g{i}) {h:g} h [mGal]" for h in hs for i in (1, 2, 3)] + ["rank"]
        out = []
        for r in self.rows:
            if variants and r.variant not in variants:
                continue
            # a prior-limited sigma (table made with prior_marks) is marked "(prior)": not a result
            vals = [
                f"{x / MGAL:.3g}" + (" (prior)" if r.prior_limited and r.prior_limited[h][i] else "")
                for h in hs
                for i, x in enumerate(r.sigma_g[h])
            ]
            rk = "" if r.rank is None else f"{r.rank}/{r.n}"
            out.append([r.model, r.config] + vals + [rk])
        return Table(tuple(head), out)

    def markdown(self, variants=None) -> str:
        """:meth:`table` as Markdown.

        Parameters
        ----------
        variants : sequence of str, optional
            Only these variants (default: all).

        Returns
        -------
        str
            A Markdown table.
        """
        return self.table(variants).markdown()

    def kalman_table(self, config: str = "GNSS only") -> Table:
        """sigma of g (mGal), dq (m), beta (arcsec) at each hour, rank and the states of the
        unobservable directions, one row per model, for one configuration.

        Parameters
        ----------
        config : str
            Configuration label.

        Returns
        -------
        Table
            One number per cell, the unit in the header.
        """
        hs = self.hours
        groups = (
            ("g", "mGal", "sigma_g", 1 / MGAL),
            ("δq", "m", "sigma_dq", 1.0),
            ("β", "arcsec", "sigma_beta", 1 / ARCSEC),
        )
        # one number per cell, the unit in the header
        head = (
            ["model"]
            + [f"σ({grp}{i}) {h:g} h [{unit}]" for grp, unit, _, _ in groups for h in hs for i in (1, 2, 3)]
            + ["rank", "unobservable"]
        )
        out = []
        for r in self.rows:
            if r.config != config:
                continue

            def cell(attr, k, h, i, x, r=r):  # "(prior)" after a prior-limited sigma(g)
                mark = attr == "sigma_g" and r.prior_limited and r.prior_limited[h][i]
                return f"{x * k:.3g}" + (" (prior)" if mark else "")

            vals = [
                cell(attr, k, h, i, x)
                for _, _, attr, k in groups
                for h in hs
                for i, x in enumerate(getattr(r, attr)[h])
            ]
            null = "; ".join("{" + ", ".join(sorted(d)) + "}" for d in r.null_space) or "none"
            out.append([r.model] + vals + [f"{r.rank}/{r.n}", null])
        return Table(tuple(head), out)

    def kalman_markdown(self, config: str = "GNSS only") -> str:
        """:meth:`kalman_table` as Markdown.

        Parameters
        ----------
        config : str
            Configuration label.

        Returns
        -------
        str
            A Markdown table.
        """
        return self.kalman_table(config).markdown()


def _cell(args):
    """One table cell: (label, variant, config, hours, FilterRun sigmas at hours, names, GramianResult)."""
    exp, lab, var, cfg, hours, prior, dps = args[:7]
    case = config_case(exp, var, cfg, max(hours), prior)
    done = case.run()
    run = done.run
    rk = None
    if dps is not None:
        rk = gramian_observability(exp, cfg.rotation, cfg.aids, variant=var, dps=dps)
    marks = {}
    if len(args) > 7 and args[7]:  # prior marks: the same run with the scaled prior
        from gravalign.kalman import PRIOR_SCALE, covariance_run, marks_from_runs

        P0s = case.covariance(done.model.state_names, case.prior.scaled(np.sqrt(PRIOR_SCALE)))
        S2 = covariance_run(done.model, P0s, len(run.t) - 1).at_hours(hours)
        gi = columns(run.state_names, G_NAMES)
        marks = {
            h: tuple(marks_from_runs(G_NAMES, run.at_hours([h])[0][gi], S2[k][gi]).limited[f"g{i}"] for i in (1, 2, 3))
            for k, h in enumerate(hours)
        }
    return lab, var, cfg, run.at_hours(hours), run.state_names, rk, marks


def aid_table(
    exp: Experiment | None = None,
    models=MODELS,
    configs=None,
    hours=(1.0, 24.0),
    rank_dps: int | None = 30,
    prior=None,
    executor=None,
    prior_marks: bool = False,
) -> AidTable:
    """Run every model x configuration (square-root filter, one covariance run each) and its rank.

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.
    models : sequence of (label, variant)
        The models (rows).
    configs : sequence of AidConfig, optional
        The aid configurations (default every one of :data:`CONFIGS`, in its order).
    hours : sequence of float
        Times reported, h; the run lasts max(hours).
    rank_dps : int or None
        Digits of the rank (:func:`gravalign.observability.gramian_observability`); None skips it.
    prior : Prior, optional
        Prior of the states of eq. (3).
    executor : concurrent.futures.Executor, optional
        Maps the cells (a process pool uses every core).
    prior_marks : bool
        Also mark each sigma(g) as prior-limited or not (:func:`gravalign.kalman.prior_limits`: a second
        run with the initial-condition prior x100 in variance; twice the time).

    Returns
    -------
    AidTable
        One row per model and configuration.
    """
    import time

    t0 = time.perf_counter()
    configs = tuple(CONFIGS.values()) if configs is None else configs
    exp = Experiment.paper() if exp is None else check_experiment(exp)
    hours = tuple(float(h) for h in hours)
    args = [(exp, lab, var, cfg, hours, prior, rank_dps, prior_marks) for lab, var in models for cfg in configs]
    cells = list(executor.map(_cell, args)) if executor is not None else [_cell(a) for a in args]
    rows = []
    for lab, var, cfg, S, names, rk, marks in cells:

        def pick(grp, s, names=names):
            return np.asarray(s)[columns(names, [f"{grp}{i}" for i in (1, 2, 3)])]

        rows.append(
            TableRow(
                model=lab,
                variant=var,
                config=cfg.label,
                sigma_g={h: pick("g", S[k]) for k, h in enumerate(hours)},
                sigma_beta={h: pick("beta", S[k]) for k, h in enumerate(hours)},
                sigma_dq={h: pick("dq", S[k]) for k, h in enumerate(hours)},
                rank=None if rk is None else rk.rank,
                n=len(names),
                g_estimable={} if rk is None else rk.g_estimable,
                null_space=() if rk is None else tuple(rk.null_space),
                prior_limited=marks,
            )
        )
    return AidTable(
        rows=tuple(rows),
        hours=hours,
        sigma_f=float(exp.sensors.sig_f[0]),
        rank_dps=rank_dps,
        seconds=time.perf_counter() - t0,
    )
