"""What an unmodelled solid-Earth tide does to a real-INS design: sigma unchanged (the covariance run
never sees data), the estimate moved, roughly to the tide's mean over the run.

The tide signal is :mod:`gravalign.gravity`'s; this module runs it through a design's filter.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

import numpy as np

from gravalign._params import Experiment, check_experiment
from gravalign.aids import check_aids
from gravalign.gravity import tide_acceleration, times_utc
from gravalign.kalman import float_segments
from gravalign.realins._configs import AidConfig, check_config, run_config
from gravalign.validation import check_instance, check_positive, check_range


@dataclass(frozen=True)
class TideEffect:
    """What an unmodelled tide does to one filter run.

    Attributes
    ----------
    t : (K+1,) array
        s.
    tide : (K+1, 3) array
        The tidal g fed in, m/s^2 (ox).
    g_error : (K+1, 3) array
        Estimate of g minus the static g (zero here), m/s^2.
    final_error : (3,) array
        At the horizon, m/s^2.
    final_sigma : (3,) array
        sigma(g) at the horizon, m/s^2 (the same with or without the tide).
    tide_mean : (3,) array
        Mean of the tide over the run, m/s^2.
    """

    t: np.ndarray
    tide: np.ndarray
    g_error: np.ndarray
    final_error: np.ndarray
    final_sigma: np.ndarray
    tide_mean: np.ndarray


def tide_effect(exp=None, variant: str = "derived-gradient", rotation="z180x180:30min",
                aids=("attitude:1arcsec",), hours: float = 24.0, longitude: float = 0.0,
                start=_dt.datetime(2020, 3, 1)) -> TideEffect:
    """Filter the noise-free residuals of a tide alone (true g = 0 + tide(t), every other error 0).

    The truth is propagated with the filter's own transition matrices, the g states of the truth
    set to the tide at each step's midpoint (the tide changes by < 1e-4 of itself in h = 20 s);
    the residuals are H x (aids: the reference's noise-free reading of beta).  Over 24 h those
    residuals overflow (the vertical channel's exp(t / 570 s)), so the estimate comes from the
    filter's error recursion with the same gains; :func:`tide_residuals` gives the residuals
    themselves for a short run, for :func:`gravalign.kalman.filter_data` (the test checks that
    both agree).

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`Experiment.paper`; its latitude is the site's.
    variant : str
        Model variant.
    rotation : str or None
        Indexing schedule.
    aids : sequence of str
        Aids.
    hours : float
        Horizon, h.
    longitude : float
        deg.
    start : datetime.datetime
        UTC of t = 0.

    Returns
    -------
    TideEffect
    """
    exp = Experiment.paper() if exp is None else check_experiment(exp)
    check_aids(aids)
    cfg = check_config(AidConfig("", rotation, (aids,) if isinstance(aids, str) else tuple(aids or ())))
    hours = check_positive("hours", hours)
    longitude = check_range("longitude", longitude, -360.0, 360.0)
    check_instance("start", start, _dt.datetime, "a datetime.datetime (UTC)")
    m, _, run = run_config(exp, variant, cfg, hours, keep=True)
    K = len(run.gains)
    days = times_utc(start, hours, exp.h)
    mid = days[:-1] + 0.5 * exp.h / 86400.0
    tide = tide_acceleration(exp.site.latitude, longitude, days, radius=exp.site.radius)
    tide_mid = tide_acceleration(exp.site.latitude, longitude, mid, radius=exp.site.radius)
    segs, sch = float_segments(m)
    seq = sch.segments(K)
    names = list(m.state_names)
    ig = [names.index(f"g{i}") for i in (1, 2, 3)]
    # the truth x_k = Phi (x_(k-1) + D_(k-1)) (D moves the g states to the tide) grows like
    # exp(t / 570 s) in its vertical channel, so residuals of 24 h overflow float64; the filter's
    # error e = x - x_hat = (I - K H) Phi (e + D) does not (same gains, same Phi, exact algebra)
    n = len(names)
    I = np.eye(n)
    e = np.zeros(n)
    err = np.zeros((K + 1, 3))
    prev = np.zeros(3)
    for k in range(1, K + 1):
        g = segs[seq[k - 1]]
        D = np.zeros(n)
        D[ig] = tide_mid[k - 1] - prev
        prev = tide_mid[k - 1]
        e = (I - run.gains[k - 1] @ g.H) @ (g.Phi @ (e + D))
        err[k] = tide_mid[k - 1] - e[ig]                # x_hat_g = x_g - e_g; the static g is 0
    return TideEffect(t=run.t, tide=tide, g_error=err, final_error=err[-1], final_sigma=run.sigma[-1, ig],
                      tide_mean=tide.mean(axis=0))


def tide_residuals(model, steps: int, tide_mid) -> np.ndarray:
    """Noise-free residuals J (steps+1, m) of the truth x_k = Phi (x_(k-1) + D_(k-1)) whose g states
    follow ``tide_mid`` (steps, 3), m/s^2, every other error 0 (short runs: the truth grows like
    exp(t / 570 s) vertically).

    Parameters
    ----------
    model : DiscreteModel or ModelSchedule
        The filter's model.
    steps : int
        Cycles.
    tide_mid : (steps, 3) array
        g of the truth during each step, m/s^2.

    Returns
    -------
    (steps + 1, m) array
        J[0] = 0.
    """
    segs, sch = float_segments(model)
    seq = sch.segments(steps)
    names = list(sch.state_names)
    ig = [names.index(f"g{i}") for i in (1, 2, 3)]
    x = np.zeros(len(names))
    J = np.zeros((steps + 1, segs[0].H.shape[0]))
    for k in range(1, steps + 1):
        g = segs[seq[k - 1]]
        x[ig] = tide_mid[k - 1]
        x = g.Phi @ x
        J[k] = g.H @ x
    return J
