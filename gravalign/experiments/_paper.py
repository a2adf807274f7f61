"""The book's experiments, as functions returning frozen dataclasses (figures only draw them).

* :func:`run_experiment` -- Figs. 2-7: one seeded realisation of the paper's experiment and its
  filter, with the truth from the linear model (8) or from the nonlinear simulator;
* :func:`schuler_study` -- what eq. (5) removes: responses to an east gravity error with and
  without the gravity gradient, linear and nonlinear.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gravalign._discretisation import discrete_model
from gravalign._frames import STATE_NAMES_3D, columns, sigma_by_name, state_index
from gravalign._model import continuous_model
from gravalign._params import Experiment, check_experiment
from gravalign._prior import Prior
from gravalign.budget import check_budget, steps_for_hours
from gravalign.kalman import FilterRun, covariance_run, estimate_run, filter_data, simulate_linear
from gravalign.simulation import GRAVITY_MODES, simulate, simulate_from_prior
from gravalign.validation import check_choice, check_positive, check_range

__all__ = ["KalmanResult", "run_experiment", "SchulerStudy", "schuler_study", "TRUTHS"]

TRUTHS = ("linear", "nonlinear")


@dataclass(frozen=True)
class KalmanResult:
    """One realisation of the Kalman experiment (Figs. 2-7).

    Attributes
    ----------
    t : (K+1,) array
        Times, s.
    x : (K+1, n) array
        True error state, SI.
    x_hat : (K+1, n) array
        Filter estimate.
    err : (K+1, n) array
        Estimation error x_hat - x.
    sigma : (K+1, n) array
        Filter standard deviation.
    state_names : tuple of str
    exp : Experiment
    prior : Prior
    seed : int
        The one seed the realisation derives from (the nonlinear truth uses ``seed``,
        ``seed + 1``, ``seed + 2`` for the initial errors, sensor errors and GNSS noise).
    truth : str
        "linear" or "nonlinear".
    gravity : str
        Gravity mechanisation of the nonlinear truth.
    run : FilterRun
    simulation : SimulationResult or None
        The nonlinear simulation (truth="nonlinear").
    """

    t: np.ndarray
    x: np.ndarray
    x_hat: np.ndarray
    err: np.ndarray
    sigma: np.ndarray
    state_names: tuple
    exp: Experiment
    prior: Prior
    seed: int
    truth: str
    gravity: str
    run: FilterRun
    simulation: object = None

    def sigma_of(self, *names: str, at=None):
        """sigma of the named states at the steps nearest to ``at`` (s; default the last step):
        as :meth:`gravalign.kalman.FilterRun.sigma_of`.
        """
        return sigma_by_name(self.t, self.sigma, self.state_names, names, at)

    def z_rms(self, start_hours: float = 0.0) -> dict:
        """RMS of the normalised error err / sigma over t >= start_hours, per state.

        Parameters
        ----------
        start_hours : float
            Start, h (t = 0 is always left out).

        Returns
        -------
        dict
            State name -> RMS (dimensionless; 1 for a consistent filter).
        """
        sel = self.t >= 3600.0 * start_hours
        sel[0] = False
        z = self.err[sel] / self.sigma[sel]
        return dict(zip(self.state_names, np.sqrt(np.mean(z**2, axis=0)).tolist()))


def run_experiment(
    exp: Experiment | None = None,
    hours: float = 24.0,
    seed: int = 20,
    prior: Prior | None = None,
    form: str = "sqrt",
    truth: str = "linear",
    gravity: str = "true-position",
) -> KalmanResult:
    """The experiment of Figs. 2-7: one seeded realisation and its filter.

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.
    hours : float
        Horizon T, h (> 0, at least one step).
    seed : int
        Seed of the realisation.
    prior : Prior, optional
        Initial sigmas (default :class:`~gravalign.Prior`).
    form : str
        Float64 filter form (gains are needed).
    truth : {"linear", "nonlinear"}
        Draw the truth from the linear model (8), or from the nonlinear simulator with the initial
        errors drawn from the prior and seeded Markov sensor errors (eq. (6)), so that the
        filter of ``exp.variant`` meets the physics rather than its own model.
    gravity : str
        The simulator's gravity mechanisation (``truth="nonlinear"``).

    Returns
    -------
    KalmanResult
    """
    exp = Experiment.paper() if exp is None else exp
    if not isinstance(exp, Experiment):
        raise ValueError(f"exp must be a gravalign.Experiment, got {type(exp).__name__}")
    prior = Prior() if prior is None else prior
    if not isinstance(prior, Prior):
        raise ValueError(f"prior must be a gravalign.Prior (initial sigmas), got {type(prior).__name__}")
    hours = check_positive("hours", hours)
    truth = check_choice("truth", truth, TRUTHS)
    gravity = check_choice("gravity", gravity, GRAVITY_MODES)
    dm = discrete_model(exp)
    steps = steps_for_hours(hours, exp.h)
    check_budget(
        f"hours = {hours:g} ({steps:.4g} steps of h = {exp.h:g} s)",
        *estimate_run(dm.n, dm.H.shape[0], steps, str(form), True),
        "ask for fewer hours",
    )
    P0 = prior.covariance(exp, dm.state_names)
    run = covariance_run(dm, P0, steps, form=form, keep=True)
    sim = None
    if truth == "linear":
        x, J = simulate_linear(dm, P0, steps, runs=1, seed=seed)
        x, J = x[0], J[0]
    else:
        sd = np.sqrt(np.diag(prior.covariance(exp.replace(dims=3), STATE_NAMES_3D)))
        sim, _ = simulate_from_prior(exp, sd, steps * exp.h, seed=seed, gravity=gravity)
        keep = columns(STATE_NAMES_3D, dm.state_names)
        x, J = sim.x[:, keep], sim.residuals(exp.dims)
    xh = filter_data(dm, run, J)
    return KalmanResult(
        t=run.t,
        x=x,
        x_hat=xh,
        err=xh - x,
        sigma=run.sigma,
        state_names=dm.state_names,
        exp=exp,
        prior=prior,
        seed=seed,
        truth=truth,
        gravity=gravity,
        run=run,
        simulation=sim,
    )


@dataclass(frozen=True)
class SchulerStudy:
    """Responses to an east gravity-model error g1 (see :func:`schuler_study`).

    Attributes
    ----------
    g_east : float
        The error, m/s^2.
    t : (T,) array
        Times of the linear curves, s.
    horizontal : dict
        label -> (T,) east position error dq1 of a linear model, m.
    sim_t, sim_dq1 : arrays
        Nonlinear simulator (gravity at the true position, 3D): times (s), dq1 (m).
    vertical_t, vertical_linear : arrays
        ``|dq3|`` of the 3D gradient model, m, for 0 < t <= 3 h.
    vsim_t, vsim_dq3 : arrays
        Nonlinear simulator with gravity at the computed position: times (s), ``|dq3|`` (m).
    schuler_rate : float
        w_s = sqrt(GM / R^3), rad/s.
    latitude : float
        deg.
    """

    g_east: float
    t: np.ndarray
    horizontal: dict
    sim_t: np.ndarray
    sim_dq1: np.ndarray
    vertical_t: np.ndarray
    vertical_linear: np.ndarray
    vsim_t: np.ndarray
    vsim_dq3: np.ndarray
    schuler_rate: float
    latitude: float


def schuler_study(exp: Experiment, g_east: float = 1e-4, hours: float = 6.0) -> SchulerStudy:
    """What eq. (5) removes: the east position error caused by g1 with G = const (3D, and the
    nonlinear simulator) and with the gravity gradient in the horizontal channels (2D: the
    classical Schuler loop); and the vertical channel of the 3D gradient model, which diverges
    at sqrt(2) w_s.

    Parameters
    ----------
    exp : Experiment
        Site, sensors.
    g_east : float
        East gravity-model error g1, m/s^2.
    hours : float
        Horizon, h.

    Returns
    -------
    SchulerStudy
        Linear curves (361 times) and the simulator's.
    """
    import scipy.linalg

    check_experiment(exp)
    g_east = check_range("g_east", g_east, -1.0, 1.0)
    hours = check_positive("hours", hours)
    # two simulator runs (horizontal, vertical) at dt <= 5 s: ~200 us a substep (4 RK4 stages)
    check_budget(
        f"hours = {hours:g}",
        2 * 2e-4 * hours * 3600 / min(exp.h, 5.0),
        2 * 8.0 * 40 * hours * 3600 / exp.h,
        "ask for fewer hours",
    )
    t = np.linspace(0, hours * 3600, 361)
    horizontal = {}
    for var, dims, lab in (
        ("derived", 3, "eq. (5): G = const, no Schuler loop"),
        ("derived-gradient", 2, "gravity gradient, horizontal (2D): Schuler"),
    ):
        m = continuous_model(exp, variant=var, dims=dims)
        x0 = np.zeros(m.n)
        x0[state_index("g1", dims)] = g_east
        j = state_index("dq1", dims)
        horizontal[lab] = np.array([(scipy.linalg.expm(m.F * tt) @ x0)[j] for tt in t])
    r = simulate(exp, hours * 3600, h=1200.0, gravity="true-position", g=(g_east, 0, 0), gnss_noise=False)
    m = continuous_model(exp, variant="derived-gradient")
    x0 = np.zeros(18)
    x0[state_index("g1")] = g_east
    j3 = state_index("dq3")
    tv = t[(t > 0) & (t <= 3 * 3600)]
    vl = np.array([abs((scipy.linalg.expm(m.F * tt) @ x0)[j3]) for tt in tv])
    rv = simulate(exp, 3 * 3600, h=600.0, gravity="computed", g=(g_east, 0, 0), gnss_noise=False)
    return SchulerStudy(
        g_east=g_east,
        t=t,
        horizontal=horizontal,
        sim_t=r.t,
        sim_dq1=r.x[:, state_index("dq1")],
        vertical_t=tv,
        vertical_linear=vl,
        vsim_t=rv.t[1:],
        vsim_dq3=np.abs(rv.x[1:, j3]),
        schuler_rate=float(np.sqrt(exp.site.gm / exp.site.radius**3)),
        latitude=exp.site.latitude,
    )
