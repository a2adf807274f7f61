"""The design solver: the largest white sigma of an attitude reference that meets a target on g.

:func:`solve_attitude_sigma` answers, for one :class:`~gravalign.case.Case` (schedule, aids with
every field, IMU and GNSS errors, prior, horizon): how poor may the attitude reference be (white
noise sigma per sample, rad) so that sigma of all three components g1, g2, g3 at the horizon is
at most ``target`` (m/s^2)?  The answer is a root of the filter's own answer, not an
interpolation between sweep points:

    F(x) = ln max_i sigma(g_i; sigma_a = e^x) - ln target = 0.

sigma(g_i) does not increase when the reference improves (more information never raises a
posterior sigma), so F is monotone and the root unique.  The bracket comes from guesses of the
variance model sigma_i^2 = a_i + b_i sigma_a^2 (a floor plus the reference's share) through the
two runs nearest the target, pushed 3 % past the predicted root; Brent's method
(:func:`scipy.optimize.brentq`, tolerance ``rtol`` in ln sigma_a) closes it, and the root is the
largest run that meets the target.  It is then checked by two further runs at 0.99 and 1.01
times it: the first must meet the target, the second must miss it.  Every other field of the
reference (its frame tie, mount bias, Gauss-Markov error) is kept as given: the solver sets the
white sigma only.

**What decides the answer.**  Two different questions, two fields.  The *limit* of a design is
the error source whose growth breaks it first: ``headroom=True`` finds, at the stated answer and
with the stated (nominal) errors, the factor by which each source alone may grow before the target
is missed (a root in the factor, at most :data:`HEADROOM_MAX`), and ``limiting_source`` is the
source other than the reference's white sigma (the design variable, whose headroom is ~1 by
construction) with the smallest headroom -- ``"none"`` when every source may grow
:data:`HEADROOM_MAX` times, ``None`` (with ``limiting_reason``) when the headroom was not asked
for.  The *removal share* is another quantity: each source alone is removed (its sigma x
:data:`~gravalign.case.REMOVED`) at the root and the share of the limiting component's variance
that goes with it is recorded (``removal_share``; ``largest_share_source`` names the largest).  A
source can carry a large share and still have room to grow (the variance it adds saturates), so
the share never names the limit of a reachable design.  Out of reach, the floor of a perfect
reference has no headroom to speak of: ``limiting_source`` is then the source of the largest share
(the one whose removal lowers the floor most).  Where the limiting component is the prior's echo
(the prior-limited mark of :mod:`gravalign.kalman`) and no source carries half of its variance,
``limiting_source`` is ``"prior"``.

**Knife edges.**  ``knife_edge`` says whether some source other than the reference, grown alone
by :data:`KNIFE_EDGE` at the stated answer, makes the design miss: from the headroom when it was
found, else from one run per source at that factor (``knife_edges`` lists them); ``None`` when
neither the headroom nor the attribution was asked for.

**Robust design.**  ``margin=F`` solves the case with every stated error sigma (all sources but
the reference's white sigma) multiplied by 1 + F at once; the answer then meets the target
with that margin, and every headroom is then at least about 1 + F.  The stated answer is the root
rounded *down* to three significant digits in arcsec, so that it meets the target as printed.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from gravalign._frames import columns
from gravalign._params import Experiment, check_experiment
from gravalign._prior import Prior
from gravalign.aids import Aid
from gravalign.case import ERROR_SOURCES, G_NAMES, REMOVED, Case, design_runs, source_value_text
from gravalign.imu_errors import ImuErrors
from gravalign.table import Table
from gravalign.units import ARCSEC, MGAL
from gravalign.validation import check_flag, check_instance, check_range

SIGMA_MIN = 1e-12  #: rad: the smallest attitude sigma an aid accepts (a "perfect" reference)
SIGMA_MAX = 1.0  #: rad: the largest (a reference that tells nothing)
HEADROOM_MAX = 1e3  #: the largest headroom factor searched (a source that may grow 1000x does not limit)
KNIFE_EDGE = 1.1  #: a design whose headroom on some source is below this factor is at a knife edge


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
        return {
            "attitude_sigma_rad": self.attitude_sigma,
            "attitude_sigma_arcsec": self.attitude_sigma / ARCSEC,
            "sigma_g": list(self.sigma_g),
            "meets": self.meets,
        }


@dataclass(frozen=True)
class DesignSolution:
    """The answer of :func:`solve_attitude_sigma`.

    Attributes
    ----------
    reachable : bool
        Some reference sigma in [SIGMA_MIN, SIGMA_MAX] meets the target (with the margin).
    attitude_sigma : float or None
        The root, rad (None when out of reach; SIGMA_MAX when even a useless reference meets it).
    stated_sigma : float or None
        The root rounded down to 3 significant digits in arcsec, rad: the answer as printed.
    target : float
        m/s^2.
    sigma_g : (3,) tuple
        sigma(g1..3) at the root (or at the floor), m/s^2, of the solved (margined) case.
    limiting : str
        The component whose sigma equals the target at the root (or sets the floor).
    limiting_source : str or None
        The limit of the design (module docstring): the source other than the reference with the
        smallest headroom, ``"none"`` when every one may grow :data:`HEADROOM_MAX` times,
        ``"prior"`` when the limiting sigma is the prior's echo; out of reach, the source of the
        floor's largest removal share; None when the headroom was not found.
    limiting_reason : str
        Why ``limiting_source`` is what it is, in words.
    removal_share : dict
        Source -> share of the limiting component's variance that goes when that source alone
        is removed (0..1; the shares need not add to 1, sources interact).  Not the limit.
    largest_share_source : str or None
        The source (reference excluded) of the largest removal share.
    prior : str
        The prior's ``init`` (``"independent"`` or ``"consistent"``).
    prior_limited : dict
        Component -> True where its sigma at the answer is the prior's echo, not a result.
    margin : float
        F: every stated error sigma was multiplied by 1 + F.
    headroom : dict
        Source -> factor by which it alone may grow at the stated answer (nominal errors) before
        the target is missed (empty unless asked; HEADROOM_MAX: at least that).
    knife_edge : bool or None
        Some source other than the reference, grown alone by :data:`KNIFE_EDGE`, makes the stated
        design miss (None: not evaluated).
    knife_edges : tuple of str
        Those sources.
    inside, outside : DesignCheck or None
        Runs at 0.99 and 1.01 times the root.
    floor : DesignCheck or None
        The run with a perfect reference (SIGMA_MIN), when it was needed.
    runs : int
        Filter runs made.
    seconds : float
        Wall time, s.
    setup : dict
        The full case solved (:meth:`~gravalign.case.Case.setup`), its sources and the margin.
    note : str
        What the answer means, in words: margin, headroom, what decides it.
    """

    reachable: bool
    attitude_sigma: float | None
    stated_sigma: float | None
    target: float
    sigma_g: tuple
    limiting: str
    limiting_source: str | None
    limiting_reason: str
    removal_share: dict
    largest_share_source: str | None
    prior: str
    prior_limited: dict
    margin: float
    headroom: dict
    knife_edge: bool | None
    knife_edges: tuple
    inside: DesignCheck | None
    outside: DesignCheck | None
    floor: DesignCheck | None
    runs: int
    seconds: float
    setup: dict = field(default_factory=dict)
    note: str = ""

    @property
    def attribution(self) -> dict:
        """Deprecated spelling of :attr:`removal_share` (a removal share is not the limit)."""
        import warnings

        warnings.warn(
            "DesignSolution.attribution is deprecated: use .removal_share (the limit is .limiting_source, "
            "from the headroom)",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.removal_share

    @property
    def tightest(self) -> tuple | None:
        """(source, headroom) of the smallest headroom other than the reference's, or None."""
        room = {k: v for k, v in self.headroom.items() if k != "reference"}
        if not room:
            return None
        k = min(room, key=room.get)
        return k, room[k]

    def as_dict(self) -> dict:
        """JSON-ready fields; the root as ``attitude_sigma_arcsec`` (and ``_rad``)."""
        s, st = self.attitude_sigma, self.stated_sigma
        return {
            "reachable": self.reachable,
            "attitude_sigma_arcsec": None if s is None else s / ARCSEC,
            "attitude_sigma_rad": s,
            "stated_sigma_arcsec": None if st is None else st / ARCSEC,
            "target": self.target,
            "target_mgal": self.target / MGAL,
            "sigma_g": list(self.sigma_g),
            "limiting": self.limiting,
            "limiting_source": self.limiting_source,
            "limiting_reason": self.limiting_reason,
            "removal_share": dict(self.removal_share),
            "largest_share_source": self.largest_share_source,
            "prior": self.prior,
            "prior_limited": dict(self.prior_limited),
            "margin": self.margin,
            "headroom": dict(self.headroom),
            "headroom_capped": [k for k, v in self.headroom.items() if v >= HEADROOM_MAX],
            "knife_edge": self.knife_edge,
            "knife_edges": list(self.knife_edges),
            "inside": None if self.inside is None else self.inside.as_dict(),
            "outside": None if self.outside is None else self.outside.as_dict(),
            "floor": None if self.floor is None else self.floor.as_dict(),
            "runs": self.runs,
            "seconds": self.seconds,
            "setup": self.setup,
            "note": self.note,
        }


def round_down(sigma: float, digits: int = 3) -> float:
    """``sigma`` (rad) rounded down to ``digits`` significant digits in arcsec, rad: a sigma
    requirement rounds inward (the printed number still meets the target).
    """
    a = sigma / ARCSEC
    e = math.floor(math.log10(a)) - digits + 1
    r = math.floor(a / 10**e * (1 + 1e-12)) * 10**e
    r = float(f"{r:.{digits}g}")
    while r * ARCSEC > sigma:  # never above the root
        r = float(f"{r - 10**e:.{digits}g}")
    return r * ARCSEC


def _legacy_case(exp, variant, rotation, hours, aids, prior, errors):
    """The case of the keyword interface (exp, variant, rotation, hours, aids, prior, errors)."""
    exp = Experiment.paper() if exp is None else check_experiment(exp)
    errors = dict(errors or {})
    if not all(isinstance(k, str) for k in errors):
        raise ValueError(f"errors must map option names (str) to values, got keys {list(errors)!r}")
    unknown = sorted(set(errors) - {"imu"})
    if unknown:
        raise ValueError(f"errors: an option is not known: {unknown}; the one option is 'imu' (an ImuErrors)")
    imu = errors.get("imu") or ImuErrors()
    return Case(
        exp=exp,
        variant=variant,
        rotation=rotation,
        aids=aids,
        imu=imu,
        prior=Prior() if prior is None else prior,
        hours=hours,
    )


def _bracket(F, sig, target: float, x0: float, f0: float, floored: bool, lo_x: float, hi_x: float) -> tuple:
    """Bracket the design root in x = log(sigma): runs of F until one lands on the far side of
    the target from x0.

    Each guess comes from the variance model sigma_i^2 = a_i + b_i s^2 per component
    (independent information adds: a floor a_i, and a share of the reference growing like s^2),
    fitted through the two nearest runs; the guess is pushed 3 % past the predicted root so that
    it lands on the far side.  Where the fit fails (b_i <= 0), a secant step of slope 1 in
    log-log, growing at most x8 a time and by at most a factor 20 in sigma.

    Parameters
    ----------
    F : callable
        x -> log(max sigma(g)) - log(target) at sigma = exp(x).
    sig : callable
        sigma (rad) -> (3,) sigma(g), m/s^2 (cached runs).
    target : float
        m/s^2.
    x0, f0 : float
        The first run: x and F(x).
    floored : bool
        The perfect reference (x = lo_x) has been run and meets the target.
    lo_x, hi_x : float
        The allowed range of x.

    Returns
    -------
    (pts, met_at_max) : (list of (x, F(x)), bool)
        The runs (the last one on the far side unless ``met_at_max``: the target is met even
        at hi_x, so no reference is needed).
    """
    d = -1.0 if f0 > 0 else 1.0
    pts = [(x0, f0)] + ([(lo_x, F(lo_x))] if floored else [])
    dx = d * max(1.2 * abs(f0), 0.05)
    for _ in range(60):
        runs_ = sorted((p for p in pts if p[0] != lo_x), key=lambda p: abs(p[1]))
        near = runs_[1] if len(runs_) > 1 else ((lo_x, None) if floored else None)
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
        if xb == hi_x:  # met even at SIGMA_MAX
            return pts, True
    return pts, False


def solve_attitude_sigma(
    exp: Experiment | None = None,
    variant: str = "derived-gradient",
    rotation=None,
    hours: float = 24.0,
    target: float = 1e-6,
    aids=(),
    prior=None,
    errors=None,
    rtol: float = 1e-3,
    start: float | None = None,
    *,
    case: Case | None = None,
    margin: float = 0.0,
    headroom: bool = False,
    attribute: bool = True,
    executor=None,
) -> DesignSolution:
    """The largest white sigma of an attitude reference for which sigma(g1), sigma(g2),
    sigma(g3) at the horizon are all <= ``target`` (module docstring).

    Parameters
    ----------
    exp : Experiment, optional
        Site, sensors, step h (default :meth:`gravalign.Experiment.paper`); with ``case``, not used.
    variant : str
        Model variant (default ``"derived-gradient"``, as the command line's ``design``).
    rotation : str, RotationSchedule or None
        Indexing schedule spec (None: a fixed IMU).
    hours : float
        Horizon, h, > 0.
    target : float
        sigma(g) target, m/s^2, in [1e-15, 1].
    aids : sequence of Aid or str
        Aids.  The ``attitude`` entry is the reference: its tie, mount and Gauss-Markov error
        are kept, its sigma is only the starting guess; others (``azimuth``) are kept as they are.
    prior : Prior, optional
        Prior of the states of eq. (3) (default ``Prior()``).
    errors : mapping, optional
        ``{"imu": ImuErrors(...)}``: errors of a real IMU and GNSS.
    rtol : float
        Relative tolerance of the root in sigma, in [1e-8, 1e-2].
    start : float, optional
        Starting guess, rad (default the attitude aid's sigma or 1 arcsec).
    case : Case, optional
        The whole case (replaces exp, variant, rotation, hours, aids, prior, errors).
    margin : float
        F in [0, 10]: solve with every stated error sigma x (1 + F) (module docstring).
    headroom : bool
        Also find each source's headroom at the stated answer.
    attribute : bool
        Attribute the limiting variance to the sources (one run per source).
    executor : concurrent.futures.Executor, optional
        Maps the attribution and headroom runs.

    Returns
    -------
    DesignSolution
        The root and its checks, or the floor when the target is out of reach.
    """
    from scipy.optimize import brentq

    t0 = time.perf_counter()
    if case is None:
        case = _legacy_case(exp, variant, rotation, hours, aids, prior, errors)
    else:
        check_instance("case", case, Case, "a Case (gravalign.case.Case)")
    target = check_range("target", target, 1e-15, 1.0)
    rtol = check_range("rtol", rtol, 1e-8, 1e-2)
    margin = check_range("margin", margin, 0.0, 10.0)
    headroom, attribute = check_flag("headroom", headroom), check_flag("attribute", attribute)
    nominal = case
    solved = case.scaled({k: 1.0 + margin for k in case.sources() if k != "reference"}) if margin else case
    # one estimate for the whole solve (a root needs ~10 runs; attribution and headroom more)
    n_src = len(solved.sources()) + 1
    solved.check_budget(
        runs=design_runs(n_src, attribute, headroom),
        what=f"a design solve of {case.hours:g} h (h = {case.exp.h:g} s)",
    )
    ref = case.reference
    guess = ref.sigma if ref is not None else ARCSEC
    if start is not None:
        guess = check_range("start", start, SIGMA_MIN, SIGMA_MAX)
    counter = {"runs": 0}
    cache: dict = {}
    mp = executor.map if executor is not None else map

    def sig(s):
        """(3,) sigma(g) at the horizon with reference sigma s (rad), cached."""
        s = float(f"{s:.13g}")  # exp(log(s)) is not always s: one run per value
        if s not in cache:
            cache[s] = tuple(float(x) for x in solved.with_reference(s).run().sigma_g)
            counter["runs"] += 1
        return cache[s]

    def F(x):
        return math.log(max(sig(math.exp(x)))) - math.log(target)

    def check(s):
        g = sig(s)
        return DesignCheck(attitude_sigma=s, sigma_g=g, meets=bool(max(g) <= target))

    setup = {**solved.setup(), "sources": nominal.sources(), "margin": margin, "nominal_case": nominal.describe()}
    common = dict(target=target, prior=nominal.prior.init, margin=margin)
    lo_x, hi_x = math.log(SIGMA_MIN), math.log(SIGMA_MAX)
    x0 = min(max(math.log(guess), lo_x), hi_x)
    f0 = F(x0)
    floor = None

    def finish(root, stated, inside, outside):
        return _finish(
            root,
            stated,
            inside,
            outside,
            floor,
            sig,
            nominal,
            solved,
            setup,
            common,
            counter,
            t0,
            attribute,
            headroom,
            mp,
        )

    if f0 > 0:  # too poor: first ask whether any reference does it
        floor = check(SIGMA_MIN)
        if not floor.meets:
            comp = G_NAMES[int(np.argmax(floor.sigma_g))]
            what = _decide(solved.with_reference(SIGMA_MIN), comp, attribute, mp, counter)
            share_src = what["largest_share_source"]
            if what["limiting_source"] is None:
                what["limiting_source"] = share_src or "not attributed"
                what["limiting_reason"] = (
                    "out of reach: the source of the floor's largest removal share (removing it alone lowers "
                    "the floor most)"
                    if share_src
                    else "out of reach; the floor was not attributed (attribute=False)"
                )
            src = what["limiting_source"]
            return DesignSolution(
                reachable=False,
                attitude_sigma=None,
                stated_sigma=None,
                sigma_g=floor.sigma_g,
                limiting=comp,
                headroom={},
                knife_edge=None,
                knife_edges=(),
                inside=None,
                outside=None,
                floor=floor,
                **what,
                **common,
                setup=setup,
                runs=counter["runs"],
                seconds=time.perf_counter() - t0,
                note=f"out of reach: even a perfect reference (sigma = {SIGMA_MIN:g} rad) leaves sigma({comp}) = "
                f"{max(floor.sigma_g) / MGAL:.4g} mGal > {target / MGAL:.4g} mGal"
                + (f" with every stated error x{1 + margin:g}" if margin else "")
                + _floor_words(src, what, comp, nominal.sources()),
            )
    elif x0 == hi_x:
        return finish(SIGMA_MAX, SIGMA_MAX, None, None)
    pts, met_at_max = _bracket(F, sig, target, x0, f0, floor is not None, lo_x, hi_x)
    if met_at_max:
        return finish(SIGMA_MAX, SIGMA_MAX, None, None)
    a = max(x for x, f in pts if f <= 0)
    b = min(x for x, f in pts if f > 0)
    brentq(F, a, b, xtol=rtol, rtol=4 * np.finfo(float).eps, maxiter=100)
    # brentq stops with a bracket narrower than xtol: its largest run that meets is the root
    root = max(k for k, g in cache.items() if max(g) <= target)
    inside, outside = check(root * 0.99), check(root * 1.01)
    return finish(root, round_down(root), inside, outside)


def _finish(
    root,
    stated,
    inside,
    outside,
    floor,
    sig,
    nominal,
    solved,
    setup,
    common,
    counter,
    t0,
    attribute,
    headroom,
    mp,
) -> DesignSolution:
    """The answer at a root (``root`` = SIGMA_MAX: no reference needed): what decides it, the
    headroom and the knife edges at the stated answer, the note.
    """
    target = common["target"]
    g = sig(root)
    comp = G_NAMES[int(np.argmax(g))]
    what = _decide(solved.with_reference(root), comp, attribute, mp, counter)
    at_stated = nominal.with_reference(stated)
    room = _headroom(at_stated, target, mp, counter) if headroom else {}
    edges = _knife(at_stated, target, room, mp, counter) if (headroom or attribute) else None
    if what["limiting_source"] is None:  # not the prior's echo: the limit is the smallest headroom
        what["limiting_source"], what["limiting_reason"] = _limit(room)
    setup = {**setup, "sources": at_stated.sources()}  # the reference at the answer, not the guess
    sol = DesignSolution(
        reachable=True,
        attitude_sigma=root,
        stated_sigma=stated,
        sigma_g=g,
        limiting=comp,
        headroom=room,
        knife_edge=None if edges is None else bool(edges),
        knife_edges=() if edges is None else tuple(edges),
        inside=inside,
        outside=outside,
        floor=floor,
        **what,
        **common,
        setup=setup,
        runs=counter["runs"],
        seconds=time.perf_counter() - t0,
    )
    return replace(sol, note=_note(sol))


def _note(sol: DesignSolution) -> str:
    """What a reachable answer means, in words; every number from ``sol``."""
    tgt = f"{sol.target / MGAL:.4g} mGal"
    if sol.attitude_sigma == SIGMA_MAX:
        txt = f"the target {tgt} is met with a reference of sigma 1 rad: no reference is needed"
    else:
        txt = (
            f"largest reference sigma meeting {tgt} on g1, g2, g3: {sol.attitude_sigma / ARCSEC:.4g} arcsec "
            f"(stated {sol.stated_sigma / ARCSEC:.3g}″, rounded down), limited by {sol.limiting}"
            + (
                f" with every stated error x{1 + sol.margin:g} at once"
                if sol.margin
                else "; no margin on the stated errors"
            )
            + f"; x0.99 meets: {sol.inside.meets}, x1.01 meets: {sol.outside.meets}"
        )
    txt += "; " + limit_words(sol) + _prior_words(sol.prior_limited)
    if sol.attitude_sigma == SIGMA_MAX and any(sol.prior_limited.values()):
        txt += " -- so the answer rests on the prior, not on the data"
    return txt


def _limit(room: dict) -> tuple:
    """(limiting_source, reason) of a reachable design from its headroom (module docstring)."""
    cand = {k: v for k, v in room.items() if k != "reference"}
    if not room:
        return None, "the headroom was not found (headroom=True, --headroom): nothing is named as the limit"
    if not cand:
        return "none", "the case has no error source besides the reference"
    k = min(cand, key=cand.get)
    if cand[k] >= HEADROOM_MAX:
        return "none", (
            f"no stated error source limits the design: each may grow x{HEADROOM_MAX:g} alone; only the "
            "reference's own white sigma does"
        )
    return k, f"the smallest headroom: {k} alone may grow x{cand[k]:.3g} before the target is missed"


def _knife(case: Case, target: float, room: dict, mp, counter) -> list:
    """The sources (reference excluded) that, grown alone by KNIFE_EDGE at ``case``, miss ``target``:
    from the headroom where it was found, else one run each.
    """
    srcs = [k for k in case.sources() if k != "reference"]
    if room:
        return [k for k in srcs if room[k] < KNIFE_EDGE]
    out = []
    for k, g in zip(srcs, mp(_at_factor, [(case, k, KNIFE_EDGE) for k in srcs])):
        counter["runs"] += 1
        if max(g) > target:
            out.append(k)
    return out


def _at_factor(args):
    case, src, k = args
    return tuple(float(x) for x in case.scaled({src: k}).run().sigma_g)


def _source_words(src: str, sources: dict) -> str:
    """A source in words, with its stated sigma (``sources``: name -> sigma, SI)."""
    if src == "prior":
        return "the prior (the limiting sigma is its echo, not a result)"
    if src not in ERROR_SOURCES:
        return src
    val = sources.get(src)
    return f"{src} ({ERROR_SOURCES[src][0]}" + (f", {source_value_text(src, val)})" if val else ")")


def _factor(v: float) -> str:
    """A growth factor: four decimals near 1 (x1.0030 is not x1), three digits beyond 1.1."""
    return f"{v:.4f}" if v < KNIFE_EDGE else f"{v:.3g}"


def limit_words(sol: DesignSolution) -> str:
    """The limit of a reachable design in words: the smallest headroom and its source, the
    reference's own headroom, the knife edges and the largest removal share, each from ``sol``.
    """
    src = sol.setup.get("sources", {})
    room = sol.headroom
    tight = sol.tightest
    parts = []
    if sol.limiting_source == "prior":
        parts.append(f"{sol.limiting} is the prior's echo: the prior, not a source, decides it")
    elif tight is None:
        parts.append("no source is named as the limit (the headroom was not found)")
    elif tight[1] >= HEADROOM_MAX:
        parts.append(f"no stated error source limits it: each may grow ×{HEADROOM_MAX:g} alone")
    else:
        k, v = tight
        parts.append(
            f"its limit is {_source_words(k, src)}: with the stated errors it alone may grow ×{_factor(v)} before the "
            "target is missed, the smallest headroom of the stated error sources"
        )
    if "reference" in room:
        parts.append(f"the reference's own white σ may grow ×{_factor(room['reference'])}")
    if sol.knife_edge:
        parts.append(
            f"a knife edge: {', '.join(sol.knife_edges)} grown by {100 * (KNIFE_EDGE - 1):.0f} % alone "
            "misses the target"
        )
    elif sol.knife_edge is False:
        parts.append(f"no knife edge (every source may grow by {100 * (KNIFE_EDGE - 1):.0f} % alone)")
    big = sol.largest_share_source
    if big is not None and sol.removal_share.get(big, 0.0) > 0:
        parts.append(
            f"removing {big} alone would lower σ²({sol.limiting}) by {100 * sol.removal_share[big]:.3g} % "
            "(its removal share, not a limit)"
        )
    return "; ".join(parts)


def _floor_words(src: str, what: dict, comp: str, sources: dict) -> str:
    if src == "prior":
        return "; " + _source_words(src, sources)
    share = what["removal_share"].get(src)
    if share is None:
        return ""
    return (
        f"; the floor's largest removal share is {_source_words(src, sources)}: removing it alone lowers "
        f"σ²({comp}) by {100 * share:.3g} %"
    )


def _prior_words(lim: dict) -> str:
    echo = [k for k, v in lim.items() if v]
    return f"; {', '.join(echo)} prior-limited (the prior's echo, not a result)" if echo else ""


def _without(args):
    case, src = args
    return _at_factor((case, src, REMOVED))


def _decide(case: Case, comp: str, attribute: bool, mp, counter) -> dict:
    """prior_limited marks, the removal shares of ``comp``'s variance, the largest, and the
    prior's echo as the limit where no source carries half of an echoed sigma (module docstring).
    """
    done = case.run()
    marks = case.prior_marks(done)
    counter["runs"] += 2
    i = columns(G_NAMES, (comp,), "comp")[0]
    full = float(done.sigma_g[i]) ** 2
    share = {}
    if attribute:
        srcs = list(case.sources())
        for src, g in zip(srcs, mp(_without, [(case, s) for s in srcs])):
            share[src] = float(max(0.0, 1.0 - g[i] ** 2 / full))
        counter["runs"] += len(srcs)
    cand = {k: v for k, v in share.items() if k != "reference"}
    top = max(cand, key=cand.get) if cand else None
    limiting, reason = None, ""
    if marks[comp] and (top is None or cand[top] < 0.5):
        limiting = "prior"
        reason = f"{comp} is the prior's echo and no error source carries half of its variance"
    return {
        "limiting_source": limiting,
        "limiting_reason": reason,
        "removal_share": share,
        "largest_share_source": top,
        "prior_limited": marks,
    }


def _grow(args):
    """Headroom of one source: the largest factor k in [1, HEADROOM_MAX] evaluated at which max
    sigma(g) <= target (the root in ln k closed to 0.1 %, taken from the side that meets).

    The first run is at KNIFE_EDGE (the knife-edge test); the next guesses come from the variance
    model sigma_i^2 = a_i + b_i k^2 through the two runs nearest the target, pushed 2 % past.
    """
    from scipy.optimize import brentq

    case, src, target = args
    met = [0.0]
    seen: dict = {}

    def sig(x):
        if x not in seen:
            seen[x] = np.array(case.scaled({src: math.exp(x)}).run().sigma_g, dtype=float)
        return seen[x]

    def F(x):
        f = math.log(float(sig(x).max())) - math.log(target)
        if f <= 0:
            met.append(x)
        return f

    top = math.log(HEADROOM_MAX)
    if F(0.0) > 0:
        return 1.0, len(seen)
    lo, hi = 0.0, math.log(KNIFE_EDGE)
    if F(hi) <= 0:
        prev = 0.0
        lo, hi = hi, None
        for _ in range(8):
            k = _factor_guess(sig(prev), sig(lo), math.exp(prev), math.exp(lo), target)
            x = top if k is None else min(math.log(k) + 0.02, top)
            if x <= lo:
                x = min(lo + 0.05, top)
            if F(x) > 0:
                hi = x
                break
            prev, lo = lo, x
            if x >= top:
                return HEADROOM_MAX, len(seen)
        if hi is None:  # the guesses crept: the last bracket to the top
            if F(top) <= 0:
                return HEADROOM_MAX, len(seen)
            hi = top
    brentq(F, lo, hi, xtol=1e-3, maxiter=50)
    return float(math.exp(max(met))), len(seen)


def _factor_guess(ga_, gb_, ka, kb, target):
    """The factor k at which sigma_i^2 = a_i + b_i k^2, fitted through the runs at ka and kb,
    first reaches target (None when no component grows).
    """
    b = (gb_**2 - ga_**2) / (kb**2 - ka**2)
    a = gb_**2 - b * kb**2
    roots = [math.sqrt((target**2 - ai) / bi) for ai, bi in zip(a, b) if bi > 0 and target**2 > ai]
    return min(roots) if roots else None


def _headroom(case: Case, target: float, mp, counter) -> dict:
    srcs = list(case.sources())
    out = {}
    for src, (k, n) in zip(srcs, mp(_grow, [(case, s, target) for s in srcs])):
        out[src] = k
        counter["runs"] += n
    return out


def _variance_guess(sig, target, xa, xb):
    """ln of the root predicted by sigma_i^2 = a_i + b_i s^2 through the runs at e^xa, e^xb
    (None when no component gives a usable fit).
    """
    sa, sb = math.exp(xa), math.exp(xb)
    if sa == sb:
        return None
    ga, gb = np.array(sig(sa)), np.array(sig(sb))
    b = (ga**2 - gb**2) / (sa**2 - sb**2)
    a = ga**2 - b * sa**2
    roots = [math.sqrt((target**2 - ai) / bi) for ai, bi in zip(a, b) if bi > 0 and target**2 > ai]
    if not roots or any(bi > 0 and target**2 <= ai for ai, bi in zip(a, b)):
        return None
    return math.log(min(roots))


@dataclass(frozen=True)
class TradeOff:
    """The largest white sigma of the reference against the sigma of one other source
    (:func:`tradeoff`).

    Attributes
    ----------
    source : str
        The source varied (:data:`~gravalign.case.ERROR_SOURCES`).
    values : tuple of float
        Its sigmas, SI.
    attitude_sigma : tuple of float
        The solver's root at each (NaN where out of reach), rad.
    largest : float
        The largest sigma of the source with which a perfect reference still meets the target, SI
        (the end of the curve; NaN when even zero misses; inf when the largest value its field
        accepts still meets: the curve then spans that range).
    target : float
        m/s^2.
    setup : dict
        The case (:meth:`~gravalign.case.Case.setup`).
    """

    source: str
    values: tuple
    attitude_sigma: tuple
    largest: float
    target: float
    setup: dict = field(default_factory=dict)


def largest_source(case: Case, source: str, target: float = 1e-6, rtol: float = 1e-3) -> float:
    """The largest sigma of ``source`` with which a perfect reference (SIGMA_MIN) still meets
    ``target`` on g1..3: a root in ln sigma by Brent's method (monotone: a larger error never
    lowers a posterior sigma), taken from the side that meets.  NaN when the source removed
    (x :data:`~gravalign.case.REMOVED`) already misses; inf when even the largest value its
    field accepts still meets (no limit).
    """
    from scipy.optimize import brentq

    if source not in ERROR_SOURCES or source == "reference":
        raise ValueError(f"source must be one of {[k for k in ERROR_SOURCES if k != 'reference']}, got {source!r:.40}")
    target = check_range("target", target, 1e-15, 1.0)
    base = case.with_reference(SIGMA_MIN)
    unit = 1.0 if source in ("gyro", "accelerometer", "gnss") else None
    current = base.sources().get(source)
    if current is None:  # put the source in at a small value first
        current = {"tie": ARCSEC, "mount": ARCSEC, "markov": ARCSEC}.get(source, unit)
        if current is None:
            raise ValueError(f"source {source!r} is not in the case; give it a sigma first")
        ref = base.reference
        base = base.replace(aids=(replace_aid(ref, source, current),) + tuple(a for a in base.aids if a is not ref))
    met = []

    def F(x):
        f = math.log(float(max(base.scaled({source: math.exp(x) / current}).run().sigma_g))) - math.log(target)
        if f <= 0:
            met.append(x)
        return f

    from gravalign.case import _UPPER

    lo, hi = math.log(current * REMOVED), math.log(current * HEADROOM_MAX)
    top = math.log(_UPPER[source])
    if F(lo) > 0:
        return float("nan")
    while F(min(hi, top)) <= 0:
        if hi >= top:  # the largest value the field accepts still meets: no limit to state
            return float("inf")
        lo, hi = hi, hi + math.log(HEADROOM_MAX)
    hi = min(hi, top)
    brentq(F, lo, hi, xtol=rtol, maxiter=100)
    return float(math.exp(max(met)))


def replace_aid(aid, source: str, value: float):
    """``aid`` with the field of ``source`` (tie, mount, markov) set to ``value``."""
    attr = {"tie": "bias", "mount": "mount", "markov": "markov"}[source]
    return replace(aid, **{attr: value})


def tradeoff(
    case: Case, source: str = "tie", fractions=(0.0, 0.5, 0.75, 0.9), target: float = 1e-6, executor=None
) -> TradeOff:
    """The design solver's white sigma against ``source`` at ``fractions`` of its largest value
    (:func:`largest_source`): how much white noise a reference may have for a given tie (or mount,
    Gauss-Markov sigma).

    Parameters
    ----------
    case : Case
        The case; it must carry an attitude reference for the aid sources.
    source : str
        ``"tie"``, ``"mount"``, ``"markov"`` or another source of :data:`~gravalign.case.ERROR_SOURCES`.
    fractions : sequence of float
        Fractions of the largest value, each in [0, 1).
    target : float
        m/s^2.
    executor : concurrent.futures.Executor, optional
        Maps the solves.

    Returns
    -------
    TradeOff
    """
    check_instance("case", case, Case, "a Case (gravalign.case.Case)")
    fr = [check_range(f"fractions[{i}]", f, 0.0, 0.999) for i, f in enumerate(fractions)]
    if case.reference is None:
        case = case.with_reference(ARCSEC)
    top = largest_source(case, source, target)
    if np.isnan(top):
        return TradeOff(source, (), (), top, float(target), case.setup())
    largest = top
    if np.isinf(top):  # no limit: the curve over the field's whole range
        from gravalign.case import _UPPER

        top = _UPPER[source]
    vals = [max(f * top, 0.0) for f in fr]
    cases = []
    for v in vals:
        if source in ("tie", "mount", "markov"):
            ref = case.reference
            c = case.replace(aids=(replace_aid(ref, source, v),) + tuple(a for a in case.aids if a is not ref))
        else:
            cur = case.sources().get(source)
            c = case.scaled({source: (v / cur) if cur else 0.0})
        cases.append(c)
    mp = executor.map if executor is not None else map
    sols = list(mp(_solve_plain, [(c, target) for c in cases]))
    roots = tuple(float("nan") if s is None else s for s in sols)
    return TradeOff(source, tuple(vals), roots, largest, float(target), case.setup())


def _solve_plain(args):
    case, target = args
    sol = solve_attitude_sigma(case=case, target=target, attribute=False)
    return sol.attitude_sigma if sol.reachable else None


def answer_sentence(sol: DesignSolution, schedule: str = "") -> str:
    """The plain answer of a design solve, every number from ``sol``: the stated reference sigma
    (rounded down), the margin, the limit (smallest headroom, with the stated errors), the
    reference's own headroom, the knife edges, the largest removal share, the prior.
    """
    s = sol.setup
    sched = schedule or ("a fixed IMU" if s.get("rotation") == "none" else s.get("rotation", ""))
    tgt = f"{sol.target / MGAL:.3g} mGal"
    if not sol.reachable:
        return (
            f"With {sched}, {tgt} on g1, g2, g3 in {s.get('hours', 0):g} h is out of reach even with a "
            f"perfect reference: {sol.limiting} stays at {max(sol.sigma_g) / MGAL:.3g} mGal"
            + _floor_words(
                sol.limiting_source, {"removal_share": sol.removal_share}, sol.limiting, s.get("sources", {})
            )
            + "."
        )
    mg = f"every stated error ×{1 + sol.margin:g} at once" if sol.margin else "no margin on the stated errors"
    if sol.attitude_sigma == SIGMA_MAX:
        head = f"With {sched}, {tgt} on g1, g2, g3 in {s.get('hours', 0):g} h needs no attitude reference ({mg})"
    else:
        head = (
            f"With {sched}, an attitude reference of at most {sol.stated_sigma / ARCSEC:.3g}″ white noise per "
            f"{s.get('h', 0):g}-s sample meets {tgt} on g1, g2, g3 in {s.get('hours', 0):g} h ({mg}); "
            f"{sol.limiting} is the limiting component"
        )
    txt = head + "; " + limit_words(sol)
    if any(sol.prior_limited.values()):
        txt += f"; {', '.join(c for c, v in sol.prior_limited.items() if v)} are the prior's echo"
    return txt + f" (prior: {sol.prior})."


@dataclass(frozen=True)
class RobustDesign:
    """A design that survives its error budget (:func:`robust_design`).

    Attributes
    ----------
    tradeoff : TradeOff
        The white sigma against the frame tie (largest tie first found).
    tie : float
        The tie the design states: ``tie_fraction`` of the largest, rounded down, rad.
    solution : DesignSolution
        The solve with that tie, the margin and the headroom.
    sentence : str
        The plain answer (:func:`answer_sentence`).
    """

    tradeoff: TradeOff
    tie: float
    solution: DesignSolution
    sentence: str


def robust_design(
    case: Case, target: float = 1e-6, margin: float = 0.1, tie_fraction: float = 0.5, executor=None
) -> RobustDesign:
    """The largest tie a perfect reference tolerates, the white sigma against the tie, and the
    design at ``tie_fraction`` of the largest tie solved with ``margin`` and headroom.

    Parameters
    ----------
    case : Case
        Schedule, reference (its mount and Gauss-Markov error kept), errors, prior, horizon.
    target : float
        m/s^2.
    margin : float
        F of :func:`solve_attitude_sigma`.
    tie_fraction : float
        Where on the tie axis the design sits, in (0, 1).
    executor : concurrent.futures.Executor, optional
        Maps the solves.

    Returns
    -------
    RobustDesign
    """
    tie_fraction = check_range("tie_fraction", tie_fraction, 1e-3, 0.999)
    tr = tradeoff(case, "tie", fractions=(0.0, 0.5, 0.9), target=target, executor=executor)
    if np.isnan(tr.largest):
        raise ValueError(f"no frame tie lets this case meet {target / MGAL:g} mGal, even with a perfect reference")
    from gravalign.case import _UPPER

    top = tr.largest if np.isfinite(tr.largest) else _UPPER["tie"]  # inf: no tie limits it
    tie = round_down(tie_fraction * top, 2)
    ref = case.reference or Aid("attitude", ARCSEC)
    c = case.replace(aids=(replace_aid(ref, "tie", tie),) + tuple(a for a in case.aids if a.kind != "attitude"))
    sol = solve_attitude_sigma(case=c, target=target, margin=margin, headroom=True, executor=executor)
    return RobustDesign(tr, tie, sol, answer_sentence(sol))


def design_table(solutions: dict) -> str:
    """Markdown: one line per labelled solution: the stated reference sigma (rounded down), the
    limiting component, the limit (smallest headroom) with its factor, the knife edge, sigma(g3)
    and the +-1 % checks.
    """
    out = []
    for k, d in solutions.items():
        sig = "out of reach" if not d.reachable else f"{d.stated_sigma / ARCSEC:.3g}"
        chk = ("", "") if d.inside is None else (str(d.inside.meets), str(d.outside.meets))
        tight = d.tightest
        lim = "—" if d.limiting_source is None else d.limiting_source
        if d.reachable and tight is not None and d.limiting_source not in ("prior",):
            lim = f"none (all ×{HEADROOM_MAX:g}+)" if tight[1] >= HEADROOM_MAX else f"{tight[0]} (×{_factor(tight[1])})"
        elif not d.reachable:
            lim = f"floor: {lim}"
        knife = (
            "not evaluated" if d.knife_edge is None else ("yes: " + ", ".join(d.knife_edges) if d.knife_edge else "no")
        )
        out.append((f"{k}", sig, f"{d.limiting}", lim, knife, f"{d.sigma_g[2] / MGAL:.3g}", *chk))
    head = (
        "case",
        "reference σ (″, stated)",
        "limiting component",
        "limit (headroom ×)",
        "knife edge",
        "σ(g3) (mGal)",
        "×0.99 meets",
        "×1.01 meets",
    )
    return Table(head, out).markdown()


def headroom_table(sol: DesignSolution) -> str:
    """Markdown: each source's sigma at the stated answer (the reference at the answer), its removal
    share of the limiting variance and its headroom (the limit is the smallest, reference aside).
    """
    src = sol.setup.get("sources", {})
    out = []
    for k, v in src.items():
        room = sol.headroom.get(k)
        rt = "" if room is None else (f"≥ {HEADROOM_MAX:g}" if room >= HEADROOM_MAX else _factor(room))
        if k == sol.limiting_source:
            rt += " (the limit)"
        sh = sol.removal_share.get(k)
        out.append((f"{k} ({ERROR_SOURCES[k][0]})", source_value_text(k, v), "" if sh is None else f"{sh:.2g}", rt))
    head = ("error source", "σ at the answer", "removal share of σ²(" + sol.limiting + ")", "headroom (may grow ×)")
    return Table(head, out).markdown()
