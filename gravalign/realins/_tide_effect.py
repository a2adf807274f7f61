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
                start=_dt.datetime(2020, 3, 1), frame: str = "ground") -> TideEffect:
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
        UTC of t = 0 (naive, or aware: converted to UTC).
    frame : {"ground", "star"}
        The horizontal tide against the tilting ground (1 + k - h) or seen from a star-referenced
        attitude (1 + k) (:func:`gravalign.gravity.tide_acceleration`).

    Returns
    -------
    TideEffect
    """
    exp = Experiment.paper() if exp is None else check_experiment(exp)
    check_aids(aids)
    cfg = check_config(AidConfig("", rotation, (aids,) if isinstance(aids, str) else tuple(aids or ())))
    hours = check_positive("hours", hours)
    longitude = check_range("longitude", longitude, -360.0, 360.0)
    start = _utc(start)
    m, _, run = run_config(exp, variant, cfg, hours, keep=True)
    tide, tide_mid = _tide_series(exp, longitude, start, hours, frame)
    err = _tide_errors(m, run, tide_mid)
    ig = [list(m.state_names).index(f"g{i}") for i in (1, 2, 3)]
    return TideEffect(t=run.t, tide=tide, g_error=err, final_error=err[-1], final_sigma=run.sigma[-1, ig],
                      tide_mean=tide.mean(axis=0))


def _utc(start):
    """A naive UTC datetime from a naive (UTC) or timezone-aware one."""
    check_instance("start", start, _dt.datetime, "a datetime.datetime (UTC)")
    if start.tzinfo is not None and start.utcoffset() is not None:
        start = start.astimezone(_dt.timezone.utc).replace(tzinfo=None)
    return start


def _tide_series(exp, longitude, start, hours, frame):
    """The tide at each step (K+1, 3) and at each step's midpoint (K, 3), m/s^2."""
    days = times_utc(start, hours, exp.h)
    mid = days[:-1] + 0.5 * exp.h / 86400.0
    tide = tide_acceleration(exp.site.latitude, longitude, days, radius=exp.site.radius, frame=frame)
    tide_mid = tide_acceleration(exp.site.latitude, longitude, mid, radius=exp.site.radius, frame=frame)
    return tide, tide_mid


def _steps(m, run):
    """(K, the float64 segments, the segment of each step, n, the columns of g1..3) of a run."""
    K = len(run.gains)
    segs, sch = float_segments(m)
    names = list(m.state_names)
    return K, segs, sch.segments(K), len(names), [names.index(f"g{i}") for i in (1, 2, 3)]


def _tide_errors(m, run, tide_mid) -> np.ndarray:
    """(K+1, 3) error of the g estimate against the static g, the tide fed in at the midpoints."""
    K, segs, seq, n, ig = _steps(m, run)
    # the truth x_k = Phi (x_(k-1) + D_(k-1)) (D moves the g states to the tide) grows like
    # exp(t / 570 s) in its vertical channel, so residuals of 24 h overflow float64; the filter's
    # error e = x - x_hat = (I - K H) Phi (e + D) does not (same gains, same Phi, exact algebra)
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
    return err


def _tide_final_operator(m, run) -> np.ndarray:
    """(K, 3, 3) G_k with e_K[g] = sum_k G_k (tide_mid[k-1] - tide_mid[k-2]): the final g error's
    response to each step's tide change (the recursion of :func:`_tide_errors` run backward once,
    P_K = S B_K, P_k = P_(k+1) B_k, B_k = (I - K_k H) Phi_k, G_k = P_k[:, g])."""
    K, segs, seq, n, ig = _steps(m, run)
    P = np.eye(n)[ig]
    G = np.empty((K, 3, 3))
    for k in range(K, 0, -1):
        g = segs[seq[k - 1]]
        P = (P - (P @ run.gains[k - 1]) @ g.H) @ g.Phi
        G[k - 1] = P[:, ig]
    return G


def _final_error(G, tide_mid) -> np.ndarray:
    """The final error of g (3,) for a tide at the midpoints, through :func:`_tide_final_operator`."""
    dD = np.diff(np.vstack([np.zeros(3), tide_mid]), axis=0)
    return tide_mid[-1] - np.einsum("kij,kj->i", G, dD)


@dataclass(frozen=True)
class TideYear:
    """The unmodelled tide's bias of the estimate at the horizon over many start dates.

    Attributes
    ----------
    starts : tuple of datetime.datetime
        UTC start dates.
    final_error : (S, 3) array
        Error of g1, g2, g3 at the horizon for each start, m/s^2.
    horizontal, vertical : (S,) arrays
        max(``|e1|``, ``|e2|``) and ``|e3|``, m/s^2.
    median_h, worst_h, median_v, worst_v : float
        Their median and largest, m/s^2.
    frame : str
        ``"ground"`` or ``"star"``.
    setup : dict
        rotation, aids, hours, latitude, longitude, h, variant.
    """

    starts: tuple
    final_error: np.ndarray
    horizontal: np.ndarray
    vertical: np.ndarray
    median_h: float
    worst_h: float
    median_v: float
    worst_v: float
    frame: str
    setup: dict


def tide_year(exp=None, variant: str = "derived-gradient", rotation="z180x180:30min", aids=("attitude:1arcsec",),
              hours: float = 24.0, longitude: float = 0.0, year: int = 2020, starts: int = 52,
              frame: str = "ground") -> TideYear:
    """:func:`tide_effect` for ``starts`` start dates spread evenly over ``year`` (the covariance
    run, and so the gains, computed once): the median and the worst bias an unmodelled tide leaves.

    Parameters
    ----------
    exp, variant, rotation, aids, hours, longitude, frame
        As :func:`tide_effect`.
    year : int
        Calendar year of the start dates, in [1950, 2100].
    starts : int
        Number of start dates, in [1, 2000].

    Returns
    -------
    TideYear
    """
    from gravalign.validation import check_count
    exp = Experiment.paper() if exp is None else check_experiment(exp)
    cfg = check_config(AidConfig("", rotation, (aids,) if isinstance(aids, str) else tuple(aids or ())))
    hours = check_positive("hours", hours)
    longitude = check_range("longitude", longitude, -360.0, 360.0)
    year = check_count("year", year, minimum=1950)
    if year > 2100:
        raise ValueError(f"year must lie in [1950, 2100], got {year}")
    starts = check_count("starts", starts, minimum=1)
    if starts > 2000:
        raise ValueError(f"starts must lie in [1, 2000], got {starts}")
    m, _, run = run_config(exp, variant, cfg, hours, keep=True)
    t0 = _dt.datetime(year, 1, 1)
    span = (_dt.datetime(year + 1, 1, 1) - t0).total_seconds()
    dates = tuple(t0 + _dt.timedelta(seconds=span * i / starts) for i in range(starts))
    G = _tide_final_operator(m, run)              # once: each start date is then a sum of K 3x3 products
    fin = np.array([_final_error(G, _tide_series(exp, longitude, d, hours, frame)[1]) for d in dates])
    hz, vt = np.max(np.abs(fin[:, :2]), axis=1), np.abs(fin[:, 2])
    rot = cfg.rotation if cfg.rotation is None or isinstance(cfg.rotation, str) else cfg.rotation.label
    return TideYear(starts=dates, final_error=fin, horizontal=hz, vertical=vt, median_h=float(np.median(hz)),
                    worst_h=float(hz.max()), median_v=float(np.median(vt)), worst_v=float(vt.max()), frame=frame,
                    setup={"rotation": rot, "aids": [a.label for a in check_aids(cfg.aids)], "hours": hours,
                           "latitude": exp.site.latitude, "longitude": longitude, "h": exp.h, "variant": variant})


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
