"""Design studies of the chapter "Can a real INS weigh the Earth?" (frozen dataclasses).

* :func:`pair_study` -- two states' sigma and correlation over time: the tilt / deflection-of-the-
  vertical ambiguity (g1, beta2) and the g / f separation by rotation (g3, f3);
* :func:`design_sweep`, :func:`dwell_sweep`, :func:`design_grid` -- sigma(g) at T against the
  attitude-reference accuracy and the dwell;
* :func:`plain_answers` -- the chapter's three answers read off the table and the sweep.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gravalign._frames import columns
from gravalign._model import continuous_model
from gravalign._params import Experiment, check_experiment
from gravalign.aids import check_aids
from gravalign.case import G_NAMES
from gravalign.realins._configs import CONFIGS, AidConfig, AidTable, check_config, run_config
from gravalign.rotation import ROTATION_KINDS, parse_rotation
from gravalign.units import ARCSEC
from gravalign.validation import check_choice, check_positive, check_reals

#: allowed attitude-reference sigmas (arcsec) and dwells (min): the aid's SIGMA in [1e-12, 1] rad
#: and the schedule's dwell in [1e-3, 3.2e7] s (USAGE.md's ranges table)
SIGMA_ARCSEC_RANGE = (1e-12 / ARCSEC, 1.0 / ARCSEC)
DWELL_MIN_RANGE = (1e-3 / 60.0, 3.2e7 / 60.0)


def _exp(exp) -> Experiment:
    return Experiment.paper() if exp is None else check_experiment(exp)


def _sigmas(name, xs) -> np.ndarray:
    return np.array(check_reals(name, xs, *SIGMA_ARCSEC_RANGE))


def _dwells(name, xs) -> np.ndarray:
    return np.array(check_reals(name, xs, *DWELL_MIN_RANGE))


def _kind(kind) -> str:
    return check_choice("kind", kind, tuple(k for k in ROTATION_KINDS if k != "none"))


@dataclass(frozen=True)
class DesignSweep:
    """sigma(g) at T against a design parameter.

    Attributes
    ----------
    x : (k,) array
        The parameter (attitude sigma in arcsec, or dwell in min).
    parameter : str
        Its name and unit.
    horizontal, vertical : dict
        Curve label -> (k,) sigma, m/s^2 (horizontal: max of g1, g2).
    hours : float
        T, h.
    variant : str
        Model variant.
    extra : dict
        Further data (empty by default).
    """

    x: np.ndarray
    parameter: str
    horizontal: dict
    vertical: dict
    hours: float
    variant: str
    extra: dict = field(default_factory=dict)


def g_sigma_hv(exp, variant, cfg, hours):
    """(horizontal = max of sigma(g1), sigma(g2); vertical sigma(g3)) at ``hours``, m/s^2, of
    :func:`gravalign.realins.run_config`.
    """
    check_config(cfg, "cfg")
    run = run_config(exp, variant, cfg, hours)[2]
    s = run.sigma_of(*G_NAMES)
    return max(s[0], s[1]), s[2]


def design_sweep(
    exp: Experiment | None = None,
    sigmas_arcsec=(0.1, 0.3, 1, 3, 10, 30, 100),
    rotations=(None, "z180x180:30min"),
    variant: str = "derived-gradient",
    hours: float = 24.0,
) -> DesignSweep:
    """sigma(g_horizontal), sigma(g_vertical) at ``hours`` against the attitude-reference sigma.

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.
    sigmas_arcsec : sequence of float
        Attitude-reference sigmas, arcsec.
    rotations : sequence of str or None
        Indexing schedule specs, one curve each (None: no turns).
    variant : str
        Model variant.
    hours : float
        T, h.

    Returns
    -------
    DesignSweep
        ``x`` (k,) arcsec; one (k,) curve per rotation, m/s^2.
    """
    exp = _exp(exp)
    xs = _sigmas("sigmas_arcsec", sigmas_arcsec)
    if (
        isinstance(rotations, (str, bytes, set, frozenset, dict))
        or not hasattr(rotations, "__len__")
        or not len(rotations)
    ):
        raise ValueError(
            f"rotations must be a non-empty sequence of rotation specs or None "
            f"(e.g. (None, 'z180x180:30min')), got {rotations!r:.60}"
        )
    for i, rot in enumerate(rotations):
        parse_rotation(rot, f"rotations[{i}]")
    hours = check_positive("hours", hours)
    hor, ver = {}, {}
    for rot in rotations:
        lab = parse_rotation(rot).label
        vals = [g_sigma_hv(exp, variant, AidConfig("", rot, (f"attitude:{s:g}arcsec",)), hours) for s in xs]
        hor[lab], ver[lab] = np.array([v[0] for v in vals]), np.array([v[1] for v in vals])
    return DesignSweep(
        x=xs,
        parameter="attitude-reference sigma, arcsec",
        horizontal=hor,
        vertical=ver,
        hours=float(hours),
        variant=variant,
    )


def dwell_sweep(
    exp: Experiment | None = None,
    dwells_min=(5, 10, 20, 30, 60, 120),
    kind: str = "z180x180",
    aids=("attitude:1arcsec",),
    variant: str = "derived-gradient",
    hours: float = 24.0,
) -> DesignSweep:
    """sigma(g_horizontal), sigma(g_vertical) at ``hours`` against the dwell of the schedule ``kind``.

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.
    dwells_min : sequence of float
        Dwells, min.
    kind : str
        Schedule kind (:func:`gravalign.rotation.parse_rotation`).
    aids : sequence of str
        Aid specs.
    variant : str
        Model variant.
    hours : float
        T, h.

    Returns
    -------
    DesignSweep
        ``x`` (k,) min; one (k,) curve, m/s^2.
    """
    exp = _exp(exp)
    xs = _dwells("dwells_min", dwells_min)
    kind = _kind(kind)
    check_aids(aids)
    aids = (aids,) if isinstance(aids, str) else tuple(aids or ())
    hours = check_positive("hours", hours)
    vals = [g_sigma_hv(exp, variant, AidConfig("", f"{kind}:{d:g}min", tuple(aids)), hours) for d in xs]
    lab = f"{kind}" + (" + " + ", ".join(a if isinstance(a, str) else a.label for a in aids) if aids else "")
    return DesignSweep(
        x=xs,
        parameter="dwell, min",
        horizontal={lab: np.array([v[0] for v in vals])},
        vertical={lab: np.array([v[1] for v in vals])},
        hours=float(hours),
        variant=variant,
    )


def design_grid(
    sigmas_arcsec,
    dwells_min,
    kind: str = "z180x180",
    variant: str = "derived-gradient",
    hours: float = 24.0,
    exp: Experiment | None = None,
) -> dict:
    """sigma(g_h), sigma(g_v) (m/s^2) on a grid attitude sigma x dwell: the explorer's data.

    Parameters
    ----------
    sigmas_arcsec : sequence of float
        Attitude-reference sigmas, arcsec (a values).
    dwells_min : sequence of float
        Dwells, min (d values).
    kind : str
        Schedule kind.
    variant : str
        Model variant.
    hours : float
        T, h.
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.

    Returns
    -------
    dict
        ``{"sigma_arcsec": (a,), "dwell_min": (d,), "horizontal": (a, d), "vertical": (a, d)}``.
    """
    exp = _exp(exp)
    a, d = _sigmas("sigmas_arcsec", sigmas_arcsec), _dwells("dwells_min", dwells_min)
    kind = _kind(kind)
    hours = check_positive("hours", hours)
    H, V = np.empty((len(a), len(d))), np.empty((len(a), len(d)))
    for i, s in enumerate(a):
        for j, dw in enumerate(d):
            H[i, j], V[i, j] = g_sigma_hv(
                exp, variant, AidConfig("", f"{kind}:{dw:g}min", (f"attitude:{s:g}arcsec",)), hours
            )
    return {"sigma_arcsec": a, "dwell_min": d, "horizontal": H, "vertical": V}


@dataclass(frozen=True)
class PairStudy:
    """sigma of two states and their correlation coefficient over time, per configuration.

    Attributes
    ----------
    t : (K+1,) array
        Times, s.
    first, second : str
        State names (e.g. "g1", "beta2").
    scale : float
        Factor applied to sigma(second) (e.g. ``|G0|`` for a tilt).
    sigma_first, sigma_second, corr : dict
        Configuration label -> (K+1,) array (SI; corr dimensionless).
    variant : str
        Model variant.
    """

    t: np.ndarray
    first: str
    second: str
    scale: float
    sigma_first: dict
    sigma_second: dict
    corr: dict
    variant: str


def pair_study(
    exp: Experiment | None = None,
    first: str = "g1",
    second: str = "beta2",
    scale: float | None = None,
    configs=(CONFIGS["gnss"], CONFIGS["att1"]),
    variant: str = "derived-gradient",
    hours: float = 24.0,
) -> PairStudy:
    """How two states share what the data tell: sigma of each and their correlation over time.

    With ``second`` a tilt and ``scale`` = ``|G0|`` (the default for beta), the deflection-of-the-vertical
    / tilt ambiguity; with ``second`` an accelerometer error, the g / f separation by rotation.
    sigma comes from the square-root form; the correlation from the covariance of the Joseph form
    (full P at every step; its sigma agree with the square-root form's to ~1e-3 here).

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.
    first, second : str
        State names.
    scale : float, optional
        Factor on sigma(second) (default ``|G0|`` = GM / R^2, m/s^2, for a beta; else 1).
    configs : sequence of AidConfig
        Configurations compared.
    variant : str
        Model variant.
    hours : float
        Horizon, h.

    Returns
    -------
    PairStudy
        (K+1,) curves per configuration.
    """
    exp = _exp(exp)
    if (
        isinstance(configs, (str, bytes, set, frozenset, dict, AidConfig))
        or not hasattr(configs, "__len__")
        or not len(configs)
    ):
        raise ValueError(f"configs must be a non-empty sequence of AidConfig, got {configs!r:.60}")
    for i, cfg in enumerate(configs):
        check_config(cfg, f"configs[{i}]")
        names = continuous_model(exp, variant=variant, aids=cfg.aids).state_names
        check_choice("first", first, names)
        check_choice("second", second, names)
    if scale is not None:
        scale = check_positive("scale", scale)
    hours = check_positive("hours", hours)
    if scale is None:
        scale = exp.site.gm / exp.site.radius**2 if second.startswith("beta") else 1.0
    s1, s2, cc = {}, {}, {}
    t = None
    for cfg in configs:
        m, P0, run = run_config(exp, variant, cfg, hours)
        i, j = columns(m.state_names, (first, second))
        P = np.array([P0] + list(run_config(exp, variant, cfg, hours, form="joseph", keep=True)[2].P_post))
        s1[cfg.label] = run.sigma[:, i]
        s2[cfg.label] = scale * run.sigma[:, j]
        cc[cfg.label] = P[:, i, j] / np.sqrt(P[:, i, i] * P[:, j, j])
        t = run.t
    return PairStudy(
        t=t, first=first, second=second, scale=float(scale), sigma_first=s1, sigma_second=s2, corr=cc, variant=variant
    )


@dataclass(frozen=True)
class PlainAnswers:
    """The chapter's three answers, as numbers (m/s^2, rad, arcsec).

    Attributes
    ----------
    east_gnss : float
        sigma(g1) at T, realisable model, GNSS only, m/s^2.
    east_estimable_gnss : bool
        g1 orthogonal to the null space (GNSS only).
    east_best : float
        Smallest sigma(g1) at T over the configurations, m/s^2.
    east_best_config : str
        Its configuration.
    min_no_rotation : float
        Smallest sigma(g_i) at T of the realisable model without rotation, m/s^2.
    min_rotation : float
        Smallest sigma(g_i) at T with rotation, m/s^2.
    min_rotation_state : str
        Its state and configuration.
    sigma_f : float
        Accelerometer sigma, m/s^2.
    attitude_needed_arcsec : float
        Attitude-reference sigma giving sigma(g_h) = target with rotation, arcsec.
    bias_needed_arcsec : float
        ``|G0|`` b = target: the largest tolerable bias of that reference, arcsec.
    target : float
        m/s^2.
    meets : dict
        Configuration -> all three sigma(g_i) at T <= target.
    """

    east_gnss: float
    east_estimable_gnss: bool
    east_best: float
    east_best_config: str
    min_no_rotation: float
    min_rotation: float
    min_rotation_state: str
    sigma_f: float
    attitude_needed_arcsec: float
    bias_needed_arcsec: float
    target: float
    meets: dict


def plain_answers(
    table: AidTable,
    sweep: DesignSweep,
    variant: str = "derived-gradient",
    target: float = 1e-6,
    rotation: str = "z180x180:30min",
    exp: Experiment | None = None,
) -> PlainAnswers:
    """Read the answers off the aid table and the attitude design sweep (log-log interpolation).

    Parameters
    ----------
    table : AidTable
        From :func:`gravalign.realins.aid_table`.
    sweep : DesignSweep
        From :func:`design_sweep`.
    variant : str
        The realisable model variant.
    target : float
        sigma(g) target, m/s^2.
    rotation : str
        Schedule spec of the sweep curve used.
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.

    Returns
    -------
    PlainAnswers
        The numbers of the chapter's answers.
    """
    exp = Experiment.paper() if exp is None else check_experiment(exp)
    T = max(table.hours)
    rows = [r for r in table.rows if r.variant == variant]
    gnss = rows[0]
    best = min(rows, key=lambda r: r.sigma_g[T][0])
    norot = [r for r, c in zip(rows, CONFIGS.values()) if c.rotation is None]
    rot = [r for r, c in zip(rows, CONFIGS.values()) if c.rotation is not None]
    rmin = min(rot, key=lambda r: r.sigma_g[T].min())
    y = np.log(sweep.horizontal[parse_rotation(rotation).label])
    x = np.log(sweep.x)
    need = float(np.exp(np.interp(np.log(target), y, x))) if y.min() < np.log(target) < y.max() else float("nan")
    G0 = exp.site.gm / exp.site.radius**2
    return PlainAnswers(
        east_gnss=float(gnss.sigma_g[T][0]),
        east_estimable_gnss=bool(gnss.g_estimable.get("g1")),
        east_best=float(best.sigma_g[T][0]),
        east_best_config=best.config,
        min_no_rotation=float(min(r.sigma_g[T].min() for r in norot)),
        min_rotation=float(rmin.sigma_g[T].min()),
        min_rotation_state=f"g{int(np.argmin(rmin.sigma_g[T])) + 1} ({rmin.config})",
        sigma_f=table.sigma_f,
        attitude_needed_arcsec=need,
        bias_needed_arcsec=float(target / G0 / ARCSEC),
        target=float(target),
        meets={r.config: bool(np.all(r.sigma_g[T] <= target)) for r in rows},
    )
