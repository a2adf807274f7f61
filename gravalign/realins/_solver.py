"""The design solver: the largest white sigma of an attitude reference that meets a target on g.

:func:`solve_attitude_sigma` answers: with this rotation schedule, these extra aids and error
options, over ``hours``, how poor may an attitude reference be (white noise sigma per sample,
rad) so that sigma of all three components g1, g2, g3 at the horizon is at most ``target``
(m/s^2)?  The answer is a root of the filter's own answer, not an interpolation between sweep
points:

    F(x) = ln max_i sigma(g_i; sigma_a = e^x) - ln target = 0.

sigma(g_i) does not increase when the reference improves (more information never raises a
posterior sigma), so F is monotone and the root unique.  The bracket comes from guesses of the
variance model sigma_i^2 = a_i + b_i sigma_a^2 (a floor plus the reference's share) through the
two runs nearest the target, pushed 3 % past the predicted root; Brent's method
(:func:`scipy.optimize.brentq`, tolerance ``rtol`` in ln sigma_a) closes it, and the root is the
largest run that meets the target.  It is then checked by two further runs at 0.99 and 1.01
times it: the first must meet the target, the second must miss it.  A solve of the chapter's
cases takes 7 to 9 filter runs.

If even a perfect reference (sigma -> 1e-12 rad, the smallest the aid accepts) misses the
target, the target is out of reach: the answer gives that floor, the component that sets it
and the state most correlated with that component at the horizon (the error source that no
reference removes, e.g. ``f3`` for the vertical without a flip).

Every filter run is :func:`gravalign.realins.run_config` (square-root form).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from gravalign._params import Experiment, check_experiment
from gravalign.aids import Aid, check_aids
from gravalign.realins._configs import AidConfig, run_config
from gravalign.rotation import parse_rotation
from gravalign.units import ARCSEC, MGAL
from gravalign.validation import check_positive, check_range

SIGMA_MIN = 1e-12      #: rad: the smallest attitude sigma an aid accepts (a "perfect" reference)
SIGMA_MAX = 1.0        #: rad: the largest (a reference that tells nothing)
from gravalign.realins._design import G_NAMES


@dataclass(frozen=True)
class DesignCheck:
    """One filter run of the solver.

    Attributes
    ----------
    attitude_sigma : float
        Reference white sigma, rad.
    sigma_g : (3,) tuple of float
        sigma(g1), sigma(g2), sigma(g3) at the horizon, m/s^2.
    meets : bool
        All three <= target.
    """

    attitude_sigma: float
    sigma_g: tuple
    meets: bool

    def as_dict(self) -> dict:
        """JSON-ready fields (arcsec added)."""
        return {"attitude_sigma_rad": self.attitude_sigma, "attitude_sigma_arcsec": self.attitude_sigma / ARCSEC,
                "sigma_g": list(self.sigma_g), "meets": self.meets}


@dataclass(frozen=True)
class DesignSolution:
    """The answer of :func:`solve_attitude_sigma`.

    Attributes
    ----------
    reachable : bool
        Some reference sigma in [SIGMA_MIN, SIGMA_MAX] meets the target.
    attitude_sigma : float or None
        The root, rad (None when out of reach; SIGMA_MAX when even a useless reference meets it).
    target : float
        m/s^2.
    sigma_g : (3,) tuple
        sigma(g1..3) at the root (or at the floor), m/s^2.
    limiting : str
        The component whose sigma equals the target at the root (or sets the floor).
    inside, outside : DesignCheck or None
        Runs at 0.99 and 1.01 times the root.
    floor : DesignCheck or None
        The run with a perfect reference (SIGMA_MIN), when it was needed.
    floor_state : str or None
        Out of reach only: the state most correlated with the limiting component at the horizon.
    floor_correlation : float or None
        That correlation coefficient.
    runs : int
        Filter runs made.
    seconds : float
        Wall time, s.
    setup : dict
        variant, rotation, aids, hours, latitude, h, errors.
    note : str
        One sentence saying what the answer means.
    """

    reachable: bool
    attitude_sigma: float | None
    target: float
    sigma_g: tuple
    limiting: str
    inside: DesignCheck | None
    outside: DesignCheck | None
    floor: DesignCheck | None
    floor_state: str | None
    floor_correlation: float | None
    runs: int
    seconds: float
    setup: dict = field(default_factory=dict)
    note: str = ""

    def as_dict(self) -> dict:
        """JSON-ready fields; the root as ``attitude_sigma_arcsec`` (and ``_rad``)."""
        s = self.attitude_sigma
        return {"reachable": self.reachable, "attitude_sigma_arcsec": None if s is None else s / ARCSEC,
                "attitude_sigma_rad": s, "target": self.target, "target_mgal": self.target / MGAL,
                "sigma_g": list(self.sigma_g), "limiting": self.limiting,
                "inside": None if self.inside is None else self.inside.as_dict(),
                "outside": None if self.outside is None else self.outside.as_dict(),
                "floor": None if self.floor is None else self.floor.as_dict(),
                "floor_state": self.floor_state, "floor_correlation": self.floor_correlation,
                "runs": self.runs, "seconds": self.seconds, "setup": self.setup, "note": self.note}


def _split_aids(aids):
    """(bias of the attitude reference, rad; its starting sigma, rad or None; the other aids)."""
    bias, start, rest = 0.0, None, []
    for a in check_aids(aids):
        if a.kind == "attitude":
            bias, start = a.bias, a.sigma
        else:
            rest.append(a)
    return bias, start, tuple(rest)


def solve_attitude_sigma(exp: Experiment | None = None, variant: str = "derived-gradient",
                         rotation=None, hours: float = 24.0, target: float = 1e-6, aids=(), prior=None,
                         errors=None, rtol: float = 1e-3, start: float | None = None) -> DesignSolution:
    """The largest white sigma of an attitude reference for which sigma(g1), sigma(g2),
    sigma(g3) at ``hours`` are all <= ``target``.

    Parameters
    ----------
    exp : Experiment, optional
        Site, sensors, step h (default :meth:`Experiment.paper`).
    variant : str
        Model variant.
    rotation : str, RotationSchedule or None
        Indexing schedule spec (None: a fixed IMU).
    hours : float
        Horizon, h, > 0.
    target : float
        sigma(g) target, m/s^2, in (0, 1].
    aids : sequence of Aid or str
        Further aids. An ``attitude`` entry gives the reference's bias (its sigma is only the
        starting guess of the search, the solver sets the sigma); others (``azimuth``) are added
        as they are.
    prior : Prior, optional
        Prior of the states of eq. (3) (default ``Prior()``).
    errors : mapping, optional
        Further error options, passed to :func:`gravalign.realins.run_config` as keyword
        arguments (none by default: today's model, the paper's sensors).
    rtol : float
        Relative tolerance of the root in sigma, in [1e-8, 1e-2].
    start : float, optional
        Starting guess, rad (default the attitude aid's sigma or 1 arcsec).

    Returns
    -------
    DesignSolution
        The root and its checks, or the floor when the target is out of reach.
    """
    from scipy.optimize import brentq

    t0 = time.perf_counter()
    exp = Experiment.paper() if exp is None else check_experiment(exp)
    hours = check_positive("hours", hours)
    target = check_range("target", target, 1e-15, 1.0)
    if target <= 0:
        raise ValueError(f"target must be > 0 m/s^2, got {target!r}")
    rtol = check_range("rtol", rtol, 1e-8, 1e-2)
    rot = parse_rotation(rotation, "rotation")
    bias, guess, rest = _split_aids(aids)
    errors = dict(errors or {})
    if not all(isinstance(k, str) for k in errors):
        raise ValueError(f"errors must map option names (str) to values, got keys {list(errors)!r}")
    if start is not None:
        guess = check_range("start", start, SIGMA_MIN, SIGMA_MAX)
    guess = guess or ARCSEC
    cache: dict = {}

    def sig(s):
        """(3,) sigma(g) at the horizon with reference sigma s (rad), cached."""
        s = float(f"{s:.13g}")                    # exp(log(s)) is not always s: one run per value
        if s not in cache:
            cfg = AidConfig("", None if rot.kind == "none" else rot, (Aid("attitude", s, bias),) + rest)
            try:
                run = run_config(exp, variant, cfg, hours, prior, **errors)[2]
            except TypeError as exc:
                if errors and "unexpected keyword" in str(exc):
                    raise ValueError(f"errors: an option is not known to run_config: {exc}; "
                                     f"given {sorted(errors)}") from None
                raise
            names = list(run.state_names)
            cache[s] = tuple(float(run.sigma[-1, names.index(n)]) for n in G_NAMES)
        return cache[s]

    def F(x):
        return math.log(max(sig(math.exp(x)))) - math.log(target)

    def check(s):
        g = sig(s)
        return DesignCheck(attitude_sigma=s, sigma_g=g, meets=bool(max(g) <= target))

    setup = {"variant": variant, "rotation": rot.label, "aids": [a.label for a in rest],
             "attitude_bias_arcsec": bias / ARCSEC, "hours": hours, "latitude": exp.site.latitude, "h": exp.h,
             "errors": {k: repr(v) for k, v in errors.items()}}
    lo_x, hi_x = math.log(SIGMA_MIN), math.log(SIGMA_MAX)
    x0 = min(max(math.log(guess), lo_x), hi_x)
    f0 = F(x0)
    floor = None
    if f0 > 0:                                   # too poor: first ask whether any reference does it
        floor = check(SIGMA_MIN)
        if not floor.meets:
            comp = G_NAMES[int(np.argmax(floor.sigma_g))]
            state, rho = _most_correlated(exp, variant, rot, bias, rest, hours, prior, errors, comp)
            return DesignSolution(
                reachable=False, attitude_sigma=None, target=target, sigma_g=floor.sigma_g, limiting=comp,
                inside=None, outside=None, floor=floor, floor_state=state, floor_correlation=rho,
                runs=len(cache) + 1, seconds=time.perf_counter() - t0, setup=setup,
                note=f"out of reach: even a perfect reference (sigma = {SIGMA_MIN:g} rad) leaves sigma({comp}) = "
                     f"{max(floor.sigma_g) / MGAL:.4g} mGal > {target / MGAL:.4g} mGal; {comp} is most "
                     f"correlated with {state} (rho = {rho:+.3f}) at the horizon")
    elif x0 == hi_x:
        return _no_reference(sig, target, cache, t0, setup)
    # bracket the root.  Each guess comes from the variance model sigma_i^2 = a_i + b_i s^2 per
    # component (independent information adds: a floor a_i, and a share of the reference growing
    # like s^2), fitted through the two nearest runs; the guess is pushed 2 % past the predicted
    # root so that it lands on the far side.  Where the fit fails (b_i <= 0), a secant step of
    # slope 1 in log-log, growing at most x8 a time and by at most a factor 20 in sigma.
    d = -1.0 if f0 > 0 else 1.0
    pts = [(x0, f0)] + ([(lo_x, F(lo_x))] if floor is not None else [])
    dx = d * max(1.2 * abs(f0), 0.05)
    for _ in range(60):
        # fit through the two runs nearest the target; the floor run only while there is no other
        runs_ = sorted((p for p in pts if p[0] != lo_x), key=lambda p: abs(p[1]))
        near = runs_[1] if len(runs_) > 1 else ((lo_x, None) if floor is not None else None)
        xa = runs_[0][0]
        pred = _variance_guess(sig, target, xa, near[0]) if near is not None else None
        if pred is not None:
            xb = pred + d * 0.03
        else:
            xb = xa + dx
            dx = d * min(2 * abs(dx), 8 * abs(dx), 3.0)
        xb = min(max(xb, lo_x), hi_x)
        if xb in [x for x, _ in pts]:
            xb = min(max(xa + dx, lo_x), hi_x)
            dx *= 2
        fb = F(xb)
        pts.append((xb, fb))
        if (fb > 0) != (f0 > 0):
            break
        if xb == hi_x:                           # met even at SIGMA_MAX
            return _no_reference(sig, target, cache, t0, setup)
    # the tightest bracket the runs give: the largest sigma that meets, the smallest that misses
    a = max(x for x, f in pts if f <= 0)
    b = min(x for x, f in pts if f > 0)
    brentq(F, a, b, xtol=rtol, rtol=4 * np.finfo(float).eps, maxiter=100)
    # brentq stops with a bracket narrower than xtol: its largest run that meets is the root
    root = max(k for k, g in cache.items() if max(g) <= target)
    g = sig(root)
    inside, outside = check(root * 0.99), check(root * 1.01)
    return DesignSolution(reachable=True, attitude_sigma=root, target=target, sigma_g=g,
                          limiting=G_NAMES[int(np.argmax(g))], inside=inside, outside=outside, floor=floor,
                          floor_state=None, floor_correlation=None, runs=len(cache),
                          seconds=time.perf_counter() - t0, setup=setup,
                          note=f"largest reference sigma meeting {target / MGAL:.4g} mGal on g1, g2, g3: "
                               f"{root / ARCSEC:.4g} arcsec (limited by {G_NAMES[int(np.argmax(g))]}); "
                               f"x0.99 meets: {inside.meets}, x1.01 meets: {outside.meets}")


def _variance_guess(sig, target, xa, xb):
    """ln of the root predicted by sigma_i^2 = a_i + b_i s^2 through the runs at e^xa, e^xb
    (None when no component gives a usable fit)."""
    sa, sb = math.exp(xa), math.exp(xb)
    if sa == sb:
        return None
    ga, gb = np.array(sig(sa)), np.array(sig(sb))
    b = (ga ** 2 - gb ** 2) / (sa ** 2 - sb ** 2)
    a = ga ** 2 - b * sa ** 2
    roots = [math.sqrt((target ** 2 - ai) / bi) for ai, bi in zip(a, b) if bi > 0 and target ** 2 > ai]
    if not roots or any(bi > 0 and target ** 2 <= ai for ai, bi in zip(a, b)):
        return None
    return math.log(min(roots))


def _no_reference(sig, target, cache, t0, setup):
    g = sig(SIGMA_MAX)
    return DesignSolution(reachable=True, attitude_sigma=SIGMA_MAX, target=target, sigma_g=g,
                          limiting=G_NAMES[int(np.argmax(g))], inside=None, outside=None, floor=None,
                          floor_state=None, floor_correlation=None, runs=len(cache),
                          seconds=time.perf_counter() - t0, setup=setup,
                          note="the target is met with a reference of sigma 1 rad: no reference is needed")


def _most_correlated(exp, variant, rot, bias, rest, hours, prior, errors, comp):
    """The state (not g) most correlated with ``comp`` at the horizon with a perfect reference,
    and the coefficient (Joseph-form covariance of the final step)."""
    cfg = AidConfig("", None if rot.kind == "none" else rot, (Aid("attitude", SIGMA_MIN, bias),) + rest)
    m, _, run = run_config(exp, variant, cfg, hours, prior, form="sqrt", keep=True, **errors)
    P = run.P_post[-1]
    names = list(m.state_names)
    i = names.index(comp)
    d = np.sqrt(np.clip(np.diag(P), 1e-300, None))
    rho = P[i] / (d[i] * d)
    cand = [j for j, nm in enumerate(names) if nm not in G_NAMES]
    j = max(cand, key=lambda j: abs(rho[j]))
    return names[j], float(rho[j])
