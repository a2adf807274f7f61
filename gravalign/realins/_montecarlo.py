"""A nonlinear Monte Carlo of a design: the claimed sigma of g against the error the filter
actually makes on the nonlinear INS.

For one :class:`~gravalign.case.Case` (a stated design: schedule, reference at its stated sigma,
every stated error source), each seed draws the initial errors from the case's own prior
covariance P0 (every state: dq, dp, beta, g, v, f, the aid biases, the IMU's scale factors and
correlated GNSS error, with the correlations of a consistent prior), realises the same error
sources in the nonlinear simulator (:func:`gravalign.simulation.simulate`: the Gauss-Markov
gyros and accelerometers of eq. (6), the white and correlated GNSS errors, the reference's white,
tie, mount and Gauss-Markov errors, the scale factors with their turn jumps, the angle random
walk, GNSS velocity noise), runs it over the full horizon, and filters its residuals with the
case's own filter (:func:`gravalign.kalman.filter_data`, the gains computed once).  The error of
each g component at the horizon, over the seeds, is the design's actual error.

:func:`monte_carlo_point` is one seed (the ``"montecarlo"`` study of :mod:`gravalign.studies`,
so that a pool or a Dask cluster runs the seeds); :func:`gravalign.report.confirm_design` runs
the seeds through :func:`gravalign.studies.run_study` and :func:`summarise` judges: the actual
RMS of each component with its 99 % interval (chi-square with one degree of freedom per seed)
against the claimed sigma, and the mean normalised error squared (NEES) per component with its
99 % interval.  A component whose RMS interval lies wholly above its claimed sigma *exceeds its
claim* -- the report says so in its headline.

The simulator's gravity is the mechanisation of the variant (``derived-gradient``: the INS
computes G0 at its own position; ``derived``: at the true position; ``derived-tilt``: a constant
vector): the printed ``paper`` variant is the flow of no INS and has no Monte Carlo.  The RK4
step is the measurement step h by default, at most 20 s (``dt``; eq. (6)'s errors are drawn on
a grid of min(h, 5 s) whatever it is); :func:`monte_carlo_point` at 20 s and at 5 s agree to a
few hundredths of sigma (tests, h = 60 s; at dt = 60 s the difference is a tenth).

Units: SI.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from gravalign._frames import STATE_NAMES_3D, columns
from gravalign.case import G_NAMES, Case
from gravalign.validation import check_count, check_instance

__all__ = ["GRAVITY_OF_VARIANT", "MonteCarlo", "monte_carlo_cost", "monte_carlo_point", "summarise"]

#: model variant -> the simulator's gravity mechanisation whose flow it is
GRAVITY_OF_VARIANT = {"derived": "true-position", "derived-gradient": "computed", "derived-tilt": "constant"}

DT_MAX = 20.0  #: s: the default RK4 step is the largest h / n not above this (h itself for h <= 20 s)
_KEPT: OrderedDict = OrderedDict()  # case -> (kept run, sqrt of P0): the gains once per process
_KEPT_LOCK = threading.Lock()


def _check_case(case: Case) -> Case:
    check_instance("case", case, Case, "a Case (gravalign.case.Case)")
    if case.variant not in GRAVITY_OF_VARIANT:
        raise ValueError(
            f"case.variant must be one of {', '.join(GRAVITY_OF_VARIANT)} for a Monte Carlo (the flow of an "
            f"INS mechanisation), got {case.variant!r}"
        )
    if case.exp.dims != 3:
        raise ValueError(f"case.exp.dims must be 3 for a Monte Carlo (the simulator is 3D), got {case.exp.dims}")
    return case


def _kept(case: Case):
    with _KEPT_LOCK:
        if case in _KEPT:
            _KEPT.move_to_end(case)
            return _KEPT[case]
    done = case.run(keep=True)
    w, V = np.linalg.eigh(0.5 * (done.P0 + done.P0.T))
    L = V * np.sqrt(np.clip(w, 0.0, None))  # x0 = L z ~ N(0, P0), for any P0 >= 0
    with _KEPT_LOCK:
        _KEPT[case] = (done, L)
        while len(_KEPT) > 4:
            _KEPT.popitem(last=False)
    return done, L


class _ClosedLoop:
    """The case's filter run step by step on the simulator's residuals, resetting the INS with its
    estimate of dq, dp, beta at every step (an aided INS's closed loop).  In the linear model the
    reset moves the truth and the estimate alike, so the estimation error and the claimed sigma
    are those of the open loop; in the nonlinear INS it keeps the errors small (the vertical
    channel of an INS that computes its own gravity diverges within hours without it).
    """

    def __init__(self, done, names):
        from gravalign.kalman import float_segments

        self.segs, sch = float_segments(done.model)
        self.seq = sch.segments(len(done.run.gains))
        self.gains = done.run.gains
        self.x = np.zeros(len(names))
        self.nav = np.array(columns(names, STATE_NAMES_3D[:9]))

    def __call__(self, k: int, Jk: np.ndarray):
        g = self.segs[self.seq[k - 1]]
        xp = g.Phi @ self.x
        self.x = xp + self.gains[k - 1] @ (Jk - g.H @ xp)
        corr = self.x[self.nav].copy()
        self.x[self.nav] = 0.0
        return corr


def monte_carlo_cost(case: Case) -> float:
    """Estimated seconds of one seed (:func:`monte_carlo_point`): the simulator's and the filter's
    declared costs (:func:`gravalign.simulation.simulate`, :func:`gravalign.kalman.estimate_run`).
    """
    from gravalign.kalman import estimate_run
    from gravalign.simulation import simulate_cost

    _check_case(case)
    t_sim = simulate_cost(case.steps, math.ceil(case.exp.h / DT_MAX - 1e-9), len(case.aids))[0]
    return t_sim + 2 * estimate_run(case.n_states, 6, case.steps, case.form, True)[0]


def monte_carlo_point(case: Case, seed: int, dt: float | None = None) -> dict:
    """One seed of the Monte Carlo of ``case`` (module docstring).

    Parameters
    ----------
    case : Case
        The design (a derived variant, 3D).
    seed : int
        Seeds ``seed`` (the initial errors), ``seed + 1`` (eq. (6)'s sensor errors), ``seed + 2``
        (GNSS and aid noise), ``seed + 3`` (the IMU's noises), in [0, 2^62].
    dt : float, optional
        RK4 step, s (default h / n, the largest not above 20 s, ``DT_MAX``; it must divide h).

    Returns
    -------
    dict
        ``error_g1..3`` (estimate minus truth at the horizon, m/s^2) and ``sigma_g1..3`` (the
        filter's claimed sigma there, m/s^2).
    """
    from gravalign.imu_errors import ImuTruth
    from gravalign.simulation import markov_sensor_errors, simulate

    case = _check_case(case)
    if isinstance(seed, float) and seed.is_integer():
        seed = int(seed)
    seed = check_count("seed", seed, minimum=0, maximum=2**62)
    h = case.exp.h
    dt = h / math.ceil(h / DT_MAX - 1e-9) if dt is None else float(dt)
    done, L = _kept(case)
    names = list(done.model.state_names)
    x0 = L @ np.random.default_rng(seed).standard_normal(len(names))
    val = dict(zip(names, x0))

    def vec(group):
        return tuple(float(val.get(f"{group}{i}", 0.0)) for i in (1, 2, 3))

    T = case.steps * h
    e3 = case.exp
    # eq. (6)'s errors on a grid of their own (min(h, 5 s), as simulate_from_prior): one realisation
    # whatever the RK4 step
    sens = markov_sensor_errors(e3, T, min(h, 5.0), seed=seed + 1, v0=vec("v"), f0=vec("f"))
    imu = case.imu
    truth = None
    if imu.any:
        truth = ImuTruth(
            accel_scale=vec("sa"),
            gyro_scale=vec("sg"),
            arw=imu.arw,
            gnss_sigma=imu.gnss_sigma,
            gnss_tau=imu.gnss_tau,
            gnss_velocity=imu.gnss_velocity,
            turn_jumps=imu.turn_jumps,
            seed=seed + 3,
            gnss_b0=tuple(-x for x in vec("cq")) if imu.gnss_sigma else None,
            turn_scale=vec("st") if imu.turn_scale is not None else None,
        )
    bias = {nm: float(val[nm]) for nm in names if nm[:2] in ("ba", "bz", "bm")}
    rot = None if case.rotation.kind == "none" else case.rotation
    loop = _ClosedLoop(done, names)
    sim = simulate(
        e3,
        T,
        dq0=vec("dq"),
        dp0=vec("dp"),
        beta0=vec("beta"),
        g=vec("g"),
        sensors=sens,
        gravity=GRAVITY_OF_VARIANT[case.variant],
        seed=seed + 2,
        dt=dt,
        orientation=rot,
        aids=case.aids,
        aid_bias=bias,
        imu=truth,
        feedback=loop,
    )
    jg = columns(names, G_NAMES)
    jt = columns(STATE_NAMES_3D, G_NAMES)
    err = loop.x[jg] - sim.x[-1, jt]
    sig = done.run.sigma[-1, jg]
    out = {f"error_{n}": float(e) for n, e in zip(G_NAMES, err)}
    out.update({f"sigma_{n}": float(s) for n, s in zip(G_NAMES, sig)})
    return out


@dataclass(frozen=True)
class MonteCarlo:
    """The Monte Carlo confirmation of one design (:func:`gravalign.report.confirm_design`).

    Attributes
    ----------
    seeds : tuple of int
        The seeds run.
    errors : (S, 3) array
        Estimate minus truth of g1..3 at the horizon, m/s^2, per seed.
    claimed : (3,) tuple
        The filter's sigma of g1..3 at the horizon, m/s^2 (the design's claim).
    rms : (3,) tuple
        Actual RMS error, m/s^2.
    rms_interval : (3, 2) tuple
        Its 99 % interval, m/s^2 (the sigma whose chi-square quantiles bound the sum of squares).
    nees : (3,) tuple
        Mean (error / claimed sigma)^2 per component (1 for a consistent filter).
    nees_interval : (float, float)
        The 99 % interval of that mean for a consistent filter.
    exceeds : (3,) tuple of bool
        The RMS interval lies wholly above the claimed sigma.
    consistent : (3,) tuple of bool
        NEES inside its interval.
    hours : float
        Horizon, h.
    target : float or None
        The design's target, m/s^2.
    failed : tuple of str
        Messages of seeds that failed (none when all ran).
    setup : dict
        The case (:meth:`~gravalign.case.Case.setup`).
    """

    seeds: tuple
    errors: np.ndarray
    claimed: tuple
    rms: tuple
    rms_interval: tuple
    nees: tuple
    nees_interval: tuple
    exceeds: tuple
    consistent: tuple
    hours: float
    target: float | None = None
    failed: tuple = ()
    setup: dict = field(default_factory=dict)

    @property
    def confirmed(self) -> bool:
        """Every seed ran and no component's actual error exceeds its claim."""
        return not self.failed and not any(self.exceeds)

    def verdict(self) -> str:
        """``"confirmed"`` or ``"NOT CONFIRMED: ..."`` in words."""
        if self.failed:
            return f"NOT CONFIRMED: {len(self.failed)} of {len(self.seeds)} seeds failed ({self.failed[0][:120]})"
        bad = [n for n, x in zip(G_NAMES, self.exceeds) if x]
        if bad:
            return (
                f"NOT CONFIRMED: the actual error of {', '.join(bad)} exceeds its claimed sigma "
                "(the whole 99 % interval of its RMS lies above the claim)"
            )
        return "confirmed"

    def as_dict(self) -> dict:
        """JSON-ready fields (errors per seed included)."""
        return {
            "seeds": list(self.seeds),
            "hours": self.hours,
            "target": self.target,
            "claimed_sigma": list(self.claimed),
            "rms": list(self.rms),
            "rms_interval_99": [list(x) for x in self.rms_interval],
            "nees": list(self.nees),
            "nees_interval_99": list(self.nees_interval),
            "exceeds_claim": list(self.exceeds),
            "nees_consistent": list(self.consistent),
            "confirmed": self.confirmed,
            "verdict": self.verdict(),
            "failed": list(self.failed),
            "errors": self.errors.tolist(),
        }


def summarise(seeds, errors, claimed, hours: float, target=None, failed=(), setup=None) -> MonteCarlo:
    """The statistics of :class:`MonteCarlo` from the errors of the seeds.

    Parameters
    ----------
    seeds : sequence of int
    errors : (S, 3) array_like
        m/s^2, the failed seeds' rows NaN.
    claimed : (3,) array_like
        m/s^2.
    hours : float
    target : float, optional
    failed : sequence of str
    setup : dict, optional

    Returns
    -------
    MonteCarlo
    """
    from scipy.stats import chi2

    e = np.asarray(errors, dtype=float)
    ok = np.all(np.isfinite(e), axis=1)
    e_ok = e[ok]
    n = int(len(e_ok))
    claimed = tuple(float(c) for c in claimed)
    if n < 2:
        nan = float("nan")
        return MonteCarlo(
            tuple(int(s) for s in seeds),
            e,
            claimed,
            (nan,) * 3,
            ((nan, nan),) * 3,
            (nan,) * 3,
            (nan, nan),
            (False,) * 3,
            (False,) * 3,
            float(hours),
            target,
            tuple(failed) or ("fewer than 2 seeds ran",),
            dict(setup or {}),
        )
    ss = np.sum(e_ok**2, axis=0)
    rms = np.sqrt(ss / n)
    qlo, qhi = chi2.ppf(0.005, n), chi2.ppf(0.995, n)
    lo, hi = np.sqrt(ss / qhi), np.sqrt(ss / qlo)
    nees = np.mean((e_ok / np.array(claimed)) ** 2, axis=0)
    nlo, nhi = qlo / n, qhi / n
    return MonteCarlo(
        seeds=tuple(int(s) for s in seeds),
        errors=e,
        claimed=claimed,
        rms=tuple(float(x) for x in rms),
        rms_interval=tuple((float(a), float(b)) for a, b in zip(lo, hi)),
        nees=tuple(float(x) for x in nees),
        nees_interval=(float(nlo), float(nhi)),
        exceeds=tuple(bool(a > c) for a, c in zip(lo, claimed)),
        consistent=tuple(bool(nlo <= x <= nhi) for x in nees),
        hours=float(hours),
        target=target,
        failed=tuple(failed),
        setup=dict(setup or {}),
    )
