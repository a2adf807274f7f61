"""What an unmodelled solid-Earth tide does to a real-INS design: sigma unchanged (the covariance run
never sees data), the estimate moved, roughly to the tide's mean over the run.

The tide signal is :mod:`gravalign.gravity`'s; this module runs it through a design's filter:
one start (:func:`tide_effect`), a year of starts (:func:`tide_year`), and what is left of the
year's bias when the INS subtracts the nominal body-tide model (:func:`tide_residual_year`: the
model's Love numbers against the real Earth's, a factor error, ocean loading, a clock error).
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

import numpy as np

from gravalign._frames import columns
from gravalign._params import Experiment, check_experiment
from gravalign.aids import check_aids
from gravalign.gravity import DELTA, GAMMA, STAR_FACTOR, TIDE_FRAMES, tide_acceleration, times_utc
from gravalign.kalman import float_segments
from gravalign.realins._configs import AidConfig, check_config, run_config
from gravalign.validation import check_choice, check_instance, check_positive, check_range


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


def tide_effect(
    exp=None,
    variant: str = "derived-gradient",
    rotation="z180x180:30min",
    aids=("attitude:1arcsec",),
    hours: float = 24.0,
    longitude: float = 0.0,
    start=_dt.datetime(2020, 3, 1),
    frame: str = "ground",
) -> TideEffect:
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
        Default :meth:`gravalign.Experiment.paper`; its latitude is the site's.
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
    ig = columns(m.state_names, ("g1", "g2", "g3"))
    return TideEffect(
        t=run.t, tide=tide, g_error=err, final_error=err[-1], final_sigma=run.sigma[-1, ig], tide_mean=tide.mean(axis=0)
    )


def _utc(start):
    """A naive UTC datetime from a naive (UTC) or timezone-aware one."""
    check_instance("start", start, _dt.datetime, "a datetime.datetime (UTC)")
    if start.tzinfo is not None and start.utcoffset() is not None:
        start = start.astimezone(_dt.UTC).replace(tzinfo=None)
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
    return K, segs, sch.segments(K), len(names), columns(names, ("g1", "g2", "g3"))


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
        err[k] = tide_mid[k - 1] - e[ig]  # x_hat_g = x_g - e_g; the static g is 0
    return err


def _tide_final_operator(m, run) -> np.ndarray:
    """(K, 3, 3) G_k with e_K[g] = sum_k G_k (tide_mid[k-1] - tide_mid[k-2]): the final g error's
    response to each step's tide change (the recursion of :func:`_tide_errors` run backward once,
    P_K = S B_K, P_k = P_(k+1) B_k, B_k = (I - K_k H) Phi_k, G_k = P_k[:, g]).
    """
    K, segs, seq, n, ig = _steps(m, run)
    P = np.eye(n)[ig]
    G = np.empty((K, 3, 3))
    for k in range(K, 0, -1):
        g = segs[seq[k - 1]]
        P = (P - (P @ run.gains[k - 1]) @ g.H) @ g.Phi
        G[k - 1] = P[:, ig]
    return G


def _final_error(G, tide_mid) -> np.ndarray:
    """The final error of g (3,) for a tide at the midpoints, through :func:`!_tide_final_operator`."""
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


def _year_run(exp, variant, rotation, aids, hours, longitude, year, starts):
    """The shared set-up of :func:`tide_year` and :func:`tide_residual_year`, checked: (exp, the
    model, the covariance run, its backward operator G (:func:`!_tide_final_operator`), the start
    dates, the setup dict).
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
    G = _tide_final_operator(m, run)  # once: each start date is then a sum of K 3x3 products
    rot = cfg.rotation if cfg.rotation is None or isinstance(cfg.rotation, str) else cfg.rotation.label
    setup = {
        "rotation": rot,
        "aids": [a.label for a in check_aids(cfg.aids)],
        "hours": hours,
        "latitude": exp.site.latitude,
        "longitude": longitude,
        "h": exp.h,
        "variant": variant,
        "year": year,
    }
    return exp, m, run, G, dates, setup


def tide_year(
    exp=None,
    variant: str = "derived-gradient",
    rotation="z180x180:30min",
    aids=("attitude:1arcsec",),
    hours: float = 24.0,
    longitude: float = 0.0,
    year: int = 2020,
    starts: int = 52,
    frame: str = "ground",
) -> TideYear:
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
    frame = check_choice("frame", frame, TIDE_FRAMES)
    exp, m, run, G, dates, setup = _year_run(exp, variant, rotation, aids, hours, longitude, year, starts)
    setup.pop("year")
    fin = np.array([_final_error(G, _tide_series(exp, longitude, d, hours, frame)[1]) for d in dates])
    hz, vt = np.max(np.abs(fin[:, :2]), axis=1), np.abs(fin[:, 2])
    return TideYear(
        starts=dates,
        final_error=fin,
        horizontal=hz,
        vertical=vt,
        median_h=float(np.median(hz)),
        worst_h=float(hz.max()),
        median_v=float(np.median(vt)),
        worst_v=float(vt.max()),
        frame=frame,
        setup=setup,
    )


#: The K1 line's frequency: one turn per sidereal day, deg/h (Doodson 1921; the 165.555 line of
#: Cartwright & Tayler 1971).  Only K1 sits on the free-core-nutation resonance's near side.
K1_DEG_PER_HOUR = 15.0410686

#: (h, k) of the real Earth per band, against the single nominal pair of
#: :func:`gravalign.gravity.tide_acceleration` (h = 0.6078, k = 0.3010, IERS Conventions 2010,
#: 6.2 and 7.1.1): Wahr (1981, Geophys. J. R. astr. Soc. 64, 705), elastic, elliptical, rotating
#: Earth; the same diurnal resonance is in the IERS Conventions' frequency-dependent corrections
#: (Tables 6.5a, 7.3a).  The free-core-nutation resonance pulls K1's h and k down by ~15 %: its
#: gravimetric factor 1 + h - 3k/2 is 1.136 (nominal 1.156, -1.8 %), its tilt factor 1 + k - h is
#: 0.736 (nominal 0.693, +6 %); O1, P1, Q1 and the semidiurnal lines sit within 0.1 % of nominal.
#: psi1 and phi1 (~1 % of K1's amplitude, on the resonance's far side) are lumped with "diurnal".
LOVE_BANDS = {
    "long-period": (0.6078, 0.3010),
    "K1": (0.520, 0.256),
    "diurnal": (0.603, 0.298),
    "semidiurnal": (0.609, 0.302),
}

#: A uniform relative error of the model's factors (all bands, vertical and horizontal): what is
#: left once the resonance is modelled -- inelasticity (+0.5 % in h and k at tidal periods against
#: the seismic Earth, IERS 2010 6.2), the latitude dependence of the factors of an elliptical Earth
#: (0.1-0.4 %, Dehant, Defraigne & Wahr 1999), and the gap between observed and theoretical
#: gravimetric factors (0.4-0.8 %, Dehant & Ducarme 1987; 0.1-0.3 % with superconducting
#: gravimeters and loading corrected, Baker & Bos 2003).
FACTOR_ERROR = 0.005

#: Ocean-tide loading, unmodelled by a body-tide model, as (label, vertical ratio, horizontal ratio)
#: of the load tide to the body tide in every time-varying band, at any phase lag (the worst taken):
#: the gravity load tide is ~1-3 % of the body tide far inland, 5-10 % at coastal sites (Torge &
#: Mueller, Geodesy, 4th ed., 2012, 8.3.6; Agnew, Earth tides, Treatise on Geophysics 3, 2015, 6.1),
#: and the tilt load is far larger than the gravity load: near a coast it can exceed the body tide's
#: tilt (Agnew 2015).
OCEAN_LOADING = (("inland", 0.02, 0.1), ("coastal", 0.10, 1.0))

#: The INS's clock error, s: tide(t + dt) - tide(t).  GNSS time is good to < 1 us; 1 s is a free
#: clock set by hand.
CLOCK_ERROR_S = 1.0


@dataclass(frozen=True)
class TideResidualYear:
    """What is left of the tide's bias when the INS subtracts the nominal body-tide model
    (:func:`gravalign.gravity.tide_acceleration`), over many start dates, case by case.

    Attributes
    ----------
    cases : tuple of str
        ``"unmodelled"`` (no model subtracted: :func:`tide_year`'s bias), ``"love"`` (the real
        Earth's band Love numbers, :data:`LOVE_BANDS`), ``"factor"`` (a uniform factor error),
        ``"loading:<label>"`` (ocean loading, one per :data:`OCEAN_LOADING` entry), ``"clock"``.
    labels : tuple of str
        Each case in words with its parameter.
    final_error : (C, S, 3) array
        The residual error of g1, g2, g3 at the horizon, case by case and start by start, m/s^2;
        for a loading case at the worst phase lag (``load_lag_deg=None``) the largest ``|e_i|``
        over the bands' phase lags, per component (non-negative).
    horizontal, vertical : (C, S) arrays
        max(``|e1|``, ``|e2|``) and ``|e3|``, m/s^2.
    median_h, worst_h, median_v, worst_v : (C,) arrays
        Their median and largest over the start dates, m/s^2.
    starts : tuple of datetime.datetime
        UTC start dates.
    frame : str
        ``"ground"`` or ``"star"``.
    permanent : (3,) array
        The permanent tide at the site (the year's mean of the zonal band), m/s^2 (ox): a constant
        inside the unmodelled bias, whose bookkeeping (tide-free, zero-tide, mean-tide) is a
        convention of the static g (IERS Conventions 2010, 1.1 and 6.2.2).
    model : dict
        The model-error parameters used (love, factor, loading, load_lag_deg, clock_s).
    setup : dict
        rotation, aids, hours, latitude, longitude, h, variant, year.
    """

    cases: tuple
    labels: tuple
    final_error: np.ndarray
    horizontal: np.ndarray
    vertical: np.ndarray
    median_h: np.ndarray
    worst_h: np.ndarray
    median_v: np.ndarray
    worst_v: np.ndarray
    starts: tuple
    frame: str
    permanent: np.ndarray
    model: dict
    setup: dict

    def unmodelled(self) -> TideYear:
        """The ``"unmodelled"`` case as :func:`tide_year` returns it (the same numbers).

        Returns
        -------
        TideYear
        """
        fin, hz, vt = self.final_error[0], self.horizontal[0], self.vertical[0]
        setup = {k: v for k, v in self.setup.items() if k != "year"}
        return TideYear(
            starts=self.starts,
            final_error=fin,
            horizontal=hz,
            vertical=vt,
            median_h=float(np.median(hz)),
            worst_h=float(hz.max()),
            median_v=float(np.median(vt)),
            worst_v=float(vt.max()),
            frame=self.frame,
            setup=setup,
        )

    def case(self, key: str) -> dict:
        """One case's numbers.

        Parameters
        ----------
        key : str
            One of :attr:`cases`.

        Returns
        -------
        dict
            label, median_h, worst_h, median_v, worst_v (m/s^2).
        """
        key = check_choice("key", key, self.cases)
        i = self.cases.index(key)
        return {
            "label": self.labels[i],
            "median_h": float(self.median_h[i]),
            "worst_h": float(self.worst_h[i]),
            "median_v": float(self.median_v[i]),
            "worst_v": float(self.worst_v[i]),
        }


_GRID_S = 600.0  #: s, the grid of the bands in :func:`tide_residual_year`


def _wrap(lon):
    """A longitude, deg, in [-180, 180)."""
    return (lon + 180.0) % 360.0 - 180.0


def _tide_at(exp, longitude, days, frame, shift=0.0):
    """The tide (K, 3) at ``days`` of the site moved ``shift`` deg east, m/s^2 (ox)."""
    return tide_acceleration(exp.site.latitude, _wrap(longitude + shift), days, radius=exp.site.radius, frame=frame)


def _orders(exp, longitude, days, frame):
    """The tide split by the order m of its spherical harmonics, with each band's 90-deg lagged copy.

    The potential of the Moon and the Sun at a site depends on its longitude lam and on the
    sidereal time th only through the hour angle th + lam - alpha; its order-m part varies as
    cos(m (th + lam) - ...).  So the tide at lam + D (in that site's own east, north, up) is the
    tide at lam with th moved by D: T(lam + D) = sum_m Re(c_m exp(i m D)), and a discrete Fourier
    sum over the 8 longitudes D_j = 45 j deg separates the orders of degrees 2 and 3 exactly:
    c_0 = (1/8) sum_j T_j, c_m = (2/8) sum_j T_j exp(-i m D_j) (m = 1, 2, 3).  The band is
    B_m = Re c_m; lagging it by p is Re(c_m exp(-i p)) = cos p B_m + sin p B_mq, B_mq = Im c_m.
    B3 also takes the Nyquist bin (1/8) sum_j (-1)^j T_j (order 4 of degree 4, ~3e-4 of the tide),
    so that T(lam) = B0 + B1 + B2 + B3 exactly.

    Returns
    -------
    dict
        "B0", "B1", "B1q", "B2", "B2q", "B3", "B3q" -> (K, 3) arrays, m/s^2: long-period,
        diurnal, semidiurnal, terdiurnal (degree 3 only) and their lagged copies.
    """
    D = np.radians(45.0 * np.arange(8))
    T = np.stack([_tide_at(exp, longitude, days, frame, 45.0 * j) for j in range(8)])  # (8, K, 3)
    out = {"B0": T.mean(axis=0)}
    for mm in (1, 2, 3):
        c = 0.25 * np.einsum("j,jkc->kc", np.exp(-1j * mm * D), T)
        out[f"B{mm}"], out[f"B{mm}q"] = c.real, c.imag
    out["B3"] = out["B3"] + np.einsum("j,jkc->kc", np.cos(4 * D), T) / 8  # the Nyquist bin: order 4, ~3e-4 of the tide
    return out


def _year_lines(exp, longitude, year, frame):
    """The slowly varying lines of the year, fitted once: the permanent tide P (3,) (the year's mean
    of B0) and K1, (c, s) (2, 3) with K1(t) = c cos(w t) + s sin(w t), w = :data:`K1_DEG_PER_HOUR`,
    t in days since J2000.0 (least squares on B1 sampled hourly over the year; P1 is 2 cycles a year
    off K1 and psi1, phi1 1 and 2, so a year's fit leaves them out; O1 is 26.7 cycles off).
    """
    t0 = _dt.datetime(year, 1, 1)
    hours = (_dt.datetime(year + 1, 1, 1) - t0).total_seconds() / 3600.0
    days = times_utc(t0, hours, 3600.0)[:-1]
    B = _orders(exp, longitude, days, frame)
    wt = np.radians(K1_DEG_PER_HOUR * 24.0) * days
    A = np.stack([np.cos(wt), np.sin(wt)], axis=1)
    return B["B0"].mean(axis=0), np.linalg.lstsq(A, B["B1"], rcond=None)[0]


def _k1(cs, days, lag=0.0):
    """K1 (K, 3) at ``days`` from the fit (c, s) of :func:`!_year_lines`, lagged ``lag`` rad, m/s^2."""
    wt = np.radians(K1_DEG_PER_HOUR * 24.0) * np.asarray(days)[:, None] - lag
    return np.cos(wt) * cs[0] + np.sin(wt) * cs[1]


def _factor_errors(love, frame):
    """(band -> (3,) relative error of the horizontal, horizontal, vertical factor) of the real
    Earth's (h, k) against the nominal model's (DELTA; GAMMA or STAR_FACTOR).
    """
    out = {}
    for band, (h, k) in love.items():
        hz = (1 + k - h) / GAMMA if frame == "ground" else (1 + k) / STAR_FACTOR
        out[band] = np.array([hz - 1, hz - 1, (1 + h - 1.5 * k) / DELTA - 1])
    return out


def tide_residual_year(
    exp=None,
    variant: str = "derived-gradient",
    rotation="z180x180:30min",
    aids=("attitude:1arcsec",),
    hours: float = 24.0,
    longitude: float = 0.0,
    year: int = 2020,
    starts: int = 52,
    frame: str = "ground",
    love=None,
    factor: float = FACTOR_ERROR,
    loading=OCEAN_LOADING,
    load_lag_deg=None,
    clock_s: float = CLOCK_ERROR_S,
) -> TideResidualYear:
    """The bias left in the g estimate when the INS subtracts the nominal solid-Earth tide model,
    over a year of start dates, for each error of that model; the unmodelled bias beside them.

    The INS that subtracts a model sees truth - model.  The filter is linear, so the residual
    bias is its response to that difference, through the same backward operator as
    :func:`tide_year` (:func:`!_tide_final_operator`, computed once).  The cases, each alone:

    * ``love``: the model's single (h, k) against the real Earth's per band (:data:`LOVE_BANDS`):
      truth - model = sum over the bands b of E_b B_b, E_b = diag(eh, eh, ev) the relative factor
      errors, the bands those of :func:`!_orders` with K1 split off the diurnal band
      (:func:`!_year_lines`); the terdiurnal band (degree 3) nominal: the model's degree-2 factors on
      the degree-3 tide (~2 % of the Moon's) err by ~-7 % (Wahr 1981: 1 + 2h3/3 - 4k3/3 = 1.07),
      ~0.1 % of the tide, inside the ``factor`` case;
    * ``factor``: a uniform relative error ``factor`` of every factor: ``factor`` x the tide;
    * ``loading:<label>``: the ocean load tide, ``A (B0 - P + sum_m (cos p B_m + sin p B_mq))``,
      m = 1, 2, 3, A = diag(ah, ah, av), P the permanent tide (its load is part of the static
      field), p the phase lag: ``load_lag_deg``, or, if None, the worst lag of each band for each
      component (``|r(B0 - P)| + sum_m |(r(B_m), r(B_mq))|``, r the response);
    * ``clock``: tide(t + ``clock_s``) - tide(t).

    The ephemeris (:func:`gravalign.gravity.tide_acceleration`, ~1 %) is the same in truth and
    model here: a real model's precise ephemeris and harmonic development (e.g. Hartmann & Wenzel
    1995) err by < 0.01 % of the tide, far below these cases.

    Parameters
    ----------
    exp, variant, rotation, aids, hours, longitude, year, starts, frame
        As :func:`tide_year`.
    love : dict, optional
        band -> (h, k) of the real Earth, bands among "long-period" (with the permanent tide),
        "K1", "diurnal" (the other diurnal lines), "semidiurnal"; a band left out is nominal.
        Default :data:`LOVE_BANDS`.
    factor : float
        Relative factor error of the ``factor`` case, in [-0.5, 0.5]; default :data:`FACTOR_ERROR`.
    loading : sequence of (str, float, float)
        (label, vertical ratio, horizontal ratio) of each loading case, ratios in [0, 10];
        default :data:`OCEAN_LOADING`.
    load_lag_deg : float or None
        The loading's phase lag, deg (every band); None: the worst lag of each band.
    clock_s : float
        Clock error of the ``clock`` case, s, in [-3600, 3600]; default :data:`CLOCK_ERROR_S`.

    Returns
    -------
    TideResidualYear
    """
    frame = check_choice("frame", frame, TIDE_FRAMES)
    love = dict(LOVE_BANDS if love is None else love)
    for band, hk in love.items():
        check_choice("love band", band, tuple(LOVE_BANDS))
        check_range(f"h of {band}", hk[0], 0.0, 2.0), check_range(f"k of {band}", hk[1], 0.0, 2.0)
    factor = check_range("factor", factor, -0.5, 0.5)
    loading = tuple(
        (
            str(lab),
            check_range("vertical loading ratio", av, 0.0, 10.0),
            check_range("horizontal loading ratio", ah, 0.0, 10.0),
        )
        for lab, av, ah in loading
    )
    lag = None if load_lag_deg is None else np.radians(check_range("load_lag_deg", load_lag_deg, -360.0, 360.0))
    clock_s = check_range("clock_s", clock_s, -3600.0, 3600.0)
    exp, m, run, G, dates, setup = _year_run(exp, variant, rotation, aids, hours, longitude, year, starts)
    nominal = (STAR_FACTOR - GAMMA, STAR_FACTOR - 1.0)  # the model's (h, k): 1 + k, 1 + k - h
    E = _factor_errors({b: love.get(b, nominal) for b in LOVE_BANDS}, frame)
    perm, cs = _year_lines(exp, longitude, year, frame)
    cases = ("unmodelled", "love", "factor") + tuple(f"loading:{lab}" for lab, _, _ in loading) + ("clock",)
    labels = ("no model subtracted", "Love numbers per band (K1 resonance)", f"factors off by {factor:.2%}")
    labels += tuple(
        f"ocean loading, {lab} ({av:.0%} vertical, {ah:.0%} horizontal"
        + (", worst lag)" if lag is None else f", lag {load_lag_deg:g} deg)")
        for lab, av, ah in loading
    )
    labels += (f"clock off by {clock_s:g} s",)
    fin = np.zeros((len(cases), len(dates), 3))
    from scipy.interpolate import CubicSpline

    for j, d in enumerate(dates):
        days = times_utc(d, hours, exp.h)
        mid = days[:-1] + 0.5 * exp.h / 86400.0
        T0 = _tide_at(exp, longitude, mid, frame)  # = _tide_series(...)[1]: the unmodelled tide
        # the bands and the clock's difference on a 10-min grid, splined to the midpoints: the
        # spline's error ~(w dt)^4 / 384 = 1e-7 of the semidiurnal tide (w = 1.4e-4 rad/s, dt = 600 s)
        grid = times_utc(d, hours + 1.0, _GRID_S) - 0.5 / 24
        B = {k: CubicSpline(grid, v)(mid) for k, v in _orders(exp, longitude, grid, frame).items()}
        K1 = _k1(cs, mid)
        clock = CubicSpline(
            grid, _tide_at(exp, longitude, grid + clock_s / 86400.0, frame) - _tide_at(exp, longitude, grid, frame)
        )(mid)
        fin[0, j] = _final_error(G, T0)
        fin[1, j] = _final_error(
            G, E["long-period"] * B["B0"] + E["K1"] * K1 + E["diurnal"] * (B["B1"] - K1) + E["semidiurnal"] * B["B2"]
        )  # terdiurnal: nominal
        fin[2, j] = _final_error(G, factor * T0)
        for i, (_, av, ah) in enumerate(loading):
            A = np.array([ah, ah, av])
            r0 = _final_error(G, A * (B["B0"] - perm))
            if lag is not None:
                fin[3 + i, j] = r0 + _final_error(
                    G,
                    A * (np.cos(lag) * (B["B1"] + B["B2"] + B["B3"]) + np.sin(lag) * (B["B1q"] + B["B2q"] + B["B3q"])),
                )
            else:
                fin[3 + i, j] = np.abs(r0) + sum(
                    np.hypot(_final_error(G, A * B[f"B{o}"]), _final_error(G, A * B[f"B{o}q"])) for o in (1, 2, 3)
                )
        fin[-1, j] = _final_error(G, clock)
    hz, vt = np.max(np.abs(fin[:, :, :2]), axis=2), np.abs(fin[:, :, 2])
    return TideResidualYear(
        cases=cases,
        labels=labels,
        final_error=fin,
        horizontal=hz,
        vertical=vt,
        median_h=np.median(hz, axis=1),
        worst_h=hz.max(axis=1),
        median_v=np.median(vt, axis=1),
        worst_v=vt.max(axis=1),
        starts=dates,
        frame=frame,
        permanent=perm,
        model={"love": love, "factor": factor, "loading": loading, "load_lag_deg": load_lag_deg, "clock_s": clock_s},
        setup=setup,
    )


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
    ig = columns(names, ("g1", "g2", "g3"))
    x = np.zeros(len(names))
    J = np.zeros((steps + 1, segs[0].H.shape[0]))
    for k in range(1, steps + 1):
        g = segs[seq[k - 1]]
        x[ig] = tide_mid[k - 1]
        x = g.Phi @ x
        J[k] = g.H @ x
    return J
