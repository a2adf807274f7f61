"""What a run costs and what this machine allows: the limits, the refusal, the estimates.

A run whose estimated time or memory exceeds :data:`TIME_LIMIT_SECONDS` or
:data:`MEMORY_LIMIT_BYTES` is refused before it starts (:func:`check_budget`), with the
estimate in the message.  A caller may set another time limit for a block (:func:`time_limit`:
the command line refuses beyond 10 min unless ``--force``, which lifts the time limit).  The estimates of the
long computations live here too:
:func:`estimate_run` (a covariance run of :func:`gravalign.kalman.covariance_run`) and
:func:`estimate_cost` (a Fig. 1 curve of :func:`gravalign.conditioning.condition_curve`).
"""

from __future__ import annotations

import contextlib
import math

from gravalign._precision import working_digits
from gravalign.validation import LOOP_RANGES, check_count, check_counts, check_digits, check_flag, check_positive

__all__ = [
    "MEMORY_LIMIT_BYTES",
    "TIME_LIMIT_SECONDS",
    "check_budget",
    "estimate_run",
    "estimate_cost",
    "steps_for_hours",
    "horizon_note",
    "estimate_gramian",
    "estimate_pass",
    "register_probe",
    "time_limit",
    "current_time_limit",
    "time_limit_hint",
    "estimate_figures",
]

#: what one run may ask of this machine (2 cores, 24 GiB): refused above, with the estimate
MEMORY_LIMIT_BYTES = 8 * 2**30
#: the time one run may take on this machine, s: refused above, with the estimate
TIME_LIMIT_SECONDS = 3600.0

#: the time limit in force (None: :data:`TIME_LIMIT_SECONDS`) and the sentence a refusal by time
#: ends with, set by :func:`time_limit` (the command line: 10 min, or none with ``--force``)
_LIMIT: dict = {"seconds": None, "hint": ""}


@contextlib.contextmanager
def time_limit(seconds, hint: str = ""):
    """Within the block, :func:`check_budget` refuses runs estimated beyond ``seconds`` (instead
    of :data:`TIME_LIMIT_SECONDS`) and ends a refusal by time with ``hint``.

    Parameters
    ----------
    seconds : float
        The limit, s, > 0; ``inf`` lifts the time limit (the command line's ``--force``; the
        memory limit stays: a run past the memory of the machine swaps or is killed).
    hint : str
        Appended to a refusal by time (e.g. ``"pass --force to run it anyway"``).

    Examples
    --------
    >>> with time_limit(600.0):
    ...     current_time_limit()
    600.0
    """
    if isinstance(seconds, (bool, str, bytes)) or seconds is None:
        raise ValueError(f"seconds must be a real number > 0 (inf: no limit), got {seconds!r:.40}")
    try:
        v = float(seconds)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"seconds must be a real number > 0 (inf: no limit), got {seconds!r:.40}") from None
    if not v > 0:
        raise ValueError(f"seconds must be a real number > 0 (inf: no limit), got {seconds!r:.40}")
    if not isinstance(hint, str):
        raise ValueError(f"hint must be a string, got {hint!r:.40}")
    saved = dict(_LIMIT)
    _LIMIT.update(seconds=v, hint=hint)
    try:
        yield v
    finally:
        _LIMIT.update(saved)


def time_limit_hint() -> str:
    """The sentence :func:`time_limit` asked a refusal by time to end with ('' outside it)."""
    return _LIMIT["hint"]


def current_time_limit(default: float | None = None) -> float:
    """The time limit in force, s: the one :func:`time_limit` set, else ``default`` (else
    :data:`TIME_LIMIT_SECONDS`).
    """
    if _LIMIT["seconds"] is not None:
        return _LIMIT["seconds"]
    return TIME_LIMIT_SECONDS if default is None else float(default)


def check_budget(what: str, seconds: float, nbytes: float, hint: str = "") -> tuple[float, float]:
    """Refuse a run whose estimated time or memory exceeds the limits of this machine.

    Parameters
    ----------
    what : str
        The parameters that set the size, as the user gave them (quoted by the message).
    seconds : float
        Estimated run time, s.
    nbytes : float
        Estimated peak memory, bytes.
    hint : str
        What to change, appended to the message.

    Returns
    -------
    (seconds, nbytes) : tuple of float
        The estimate, for a progress line.

    Raises
    ------
    ValueError
        When ``seconds`` exceeds the time limit in force (:func:`current_time_limit`:
        :data:`TIME_LIMIT_SECONDS` unless :func:`time_limit` set another) or
        ``nbytes > MEMORY_LIMIT_BYTES``.
    """
    if not isinstance(what, str):
        raise ValueError(f"what must be a string (the parameters that set the size), got {what!r:.40}")
    if not isinstance(hint, str):
        raise ValueError(f"hint must be a string, got {hint!r:.40}")
    seconds, nbytes = _estimate("seconds", seconds), _estimate("nbytes", nbytes)
    limit = current_time_limit()
    if not (seconds <= limit and nbytes <= MEMORY_LIMIT_BYTES):
        by_time = not seconds <= limit
        more = "; ".join(x for x in (hint, _LIMIT["hint"] if by_time else "") if x)
        limits = (
            f"the memory limit is {MEMORY_LIMIT_BYTES / 2**30:g} GiB (no time limit)"
            if math.isinf(limit)
            else f"the limits are {_fmt_seconds(limit)} and {MEMORY_LIMIT_BYTES / 2**30:g} GiB"
        )
        raise ValueError(
            f"{what}: estimated {_fmt_seconds(seconds)} and {nbytes / 2**30:.3g} GiB of memory; "
            f"{limits}" + (f"; {more}" if more else "")
        )
    return seconds, nbytes


def _estimate(name: str, x) -> float:
    """An estimate as a float >= 0 (inf allowed: an estimate beyond any limit); booleans,
    strings, complex numbers, None and NaN are refused naming ``name``.
    """
    if isinstance(x, (bool, str, bytes)) or x is None:
        raise ValueError(f"{name} must be a real number >= 0 (inf allowed), got {x!r:.40}")
    try:
        v = float(x)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be a real number >= 0 (inf allowed), got {x!r:.40}") from None
    if math.isnan(v) or v < 0:
        raise ValueError(f"{name} must be a real number >= 0 (inf allowed), got {x!r:.40}")
    return v


def _sorted_counts(name: str, Ns, minimum: int = 1):
    """Cycle counts as a sorted sequence: a range with positive step (its ends checked) or any
    ordered sequence of integers (each checked).
    """
    if isinstance(Ns, range):
        if Ns.step <= 0 or not len(Ns):
            raise ValueError(f"{name} must be a non-empty increasing range, got {Ns!r}")
        check_count(f"{name}[0]", Ns[0], minimum=minimum)
        return Ns
    if isinstance(Ns, (list, tuple)) and Ns and set(map(type, Ns)) == {int}:
        if min(Ns) < minimum:  # plain ints (not bool): one bound check, no per-item call
            raise ValueError(f"{name} must hold integers >= {minimum}, got {min(Ns)}")
        return sorted(Ns)
    out = sorted(check_counts(name, Ns, minimum=minimum))
    if not out:
        raise ValueError(f"{name} must hold at least one cycle count, got none")
    return out


def _fmt_seconds(s: float) -> str:
    if not math.isfinite(s) or s > 1e12:
        return "more than 1e12 s"
    return f"{s:.3g} s" if s < 120 else (f"{s / 60:.3g} min" if s < 7200 else f"{s / 3600:.3g} h")


#: seconds per step of an 18-state covariance run, measured once per process by :func:`_calibrate`
#: (keys: ``(form, keep)`` for float64 forms, ``("mp", False)`` for the Arb reference at 50 digits)
_CALIBRATION: dict = {}
#: per-step floors, s (the fastest seen on any machine): below these no calibration is needed to refuse
_FLOOR = {"float": 20e-6, "mp": 0.5e-3}
_calibrating = False
#: name -> the short real run a calibration times, registered by the module that owns the work
#: (``"filter"``: :mod:`gravalign.kalman`; ``"gram"``: :mod:`gravalign.conditioning`), so that this
#: module needs neither (they import it)
_PROBES: dict = {}


def register_probe(name: str, fn) -> None:
    """Register the short real run that calibrates the estimates of ``name``.

    Parameters
    ----------
    name : {"filter", "gram"}
        ``"filter"``: ``fn(form, steps, keep, progress)`` runs the filter on the paper's 18-state
        model; ``"gram"``: ``fn(work, Ns) -> seconds`` times the Fig. 1 update at ``work`` digits.
    fn : callable
    """
    if name not in ("filter", "gram"):
        raise ValueError(f"name must be 'filter' or 'gram', got {name!r:.40}")
    if not callable(fn):
        raise ValueError(f"fn must be callable, got {fn!r:.40}")
    _PROBES[name] = fn


def _calibrate(form: str, keep: bool) -> float:
    """(seconds per step, seconds of set-up) of ``form`` on this machine, now: one short run of the real filter on
    the paper's 18-state model (float64 forms: 200 steps; Arb at 50 digits: 10 steps), timed
    between its progress calls from the first tick to the last so that the set-up does not
    count (it is returned apart).  Cached per process; 0.1-0.5 s the first time (more on a loaded machine).
    """
    global _calibrating
    key = ("mp", False) if form.startswith("mp") else (form, bool(keep))
    if key in _CALIBRATION:
        return _CALIBRATION[key]
    import time

    run_form = "mp50" if key[0] == "mp" else form
    steps = 10 if key[0] == "mp" else 200
    ticks = []
    _calibrating = True
    start = time.perf_counter()
    try:
        _PROBES["filter"](run_form, steps, key[1], lambda k, K: ticks.append((k, time.perf_counter())))
    finally:
        _calibrating = False
    (k0, t0), (k1, t1) = ticks[0], ticks[-1]
    per = max(t1 - t0, 1e-9) / max(k1 - k0, 1)
    _CALIBRATION[key] = (per, max(t0 - start - k0 * per, 0.0))
    return _CALIBRATION[key]


def estimate_run(n: int, m: int, steps: int, form: str, keep: bool) -> tuple[float, float]:
    """Estimated time (s) and peak memory (bytes) of :func:`~gravalign.kalman.covariance_run`.

    Time: the per-step cost of the form measured on this machine once per process
    (:func:`!_calibrate`, the paper's 18-state model) plus its set-up, scaled as (n/18)^3 (float64 forms: at
    least 0.3 of it, the per-step overhead) and for the Arb reference as (1 + digits/100) /
    1.5 from the 50 digits measured.  A run that would exceed the time limit even at the
    fastest per-step cost ever seen is estimated from that floor, without calibrating, so a
    refusal answers at once.  Memory: sigma (K+1, n) doubles and the schedule index (K int64),
    plus with ``keep`` two (n, n) covariances and an (n, m) gain per step.

    Parameters
    ----------
    n, m : int
        States, residuals.
    steps : int
        Cycles K.
    form : str
        Filter form (``mpNN`` for the reference).
    keep : bool
        Whether P-/P+ and the gains are stored.

    Returns
    -------
    (seconds, nbytes) : tuple of float
    """
    n = check_count("n", n, minimum=1, maximum=10**5)
    m = check_count("m", m, minimum=1, maximum=10**5)
    steps = check_count("steps", steps, minimum=0)
    if not isinstance(form, str) or not (
        form in ("sqrt", "joseph", "conventional")
        or (form.startswith("mp") and (form[2:] == "" or form[2:].isdecimal()))
    ):
        raise ValueError(
            f"form must be a filter form name: 'sqrt', 'joseph', 'conventional' or 'mpNN', got {form!r:.40}"
        )
    keep = check_flag("keep", keep)
    per = (n / 18.0) ** 3
    mp = isinstance(form, str) and form.startswith("mp")
    if mp:
        digits = int(form[2:]) if form[2:].isdecimal() else 50
        scale = (1 + digits / 100.0) / 1.5 * per
    else:
        scale = max(per, 0.3)
    floor = steps * _FLOOR["mp" if mp else "float"] * scale
    if (
        _calibrating
        or floor > 10 * current_time_limit()
        or "filter" not in _PROBES
        or (not mp and form not in ("sqrt", "joseph", "conventional"))
    ):
        t = floor * (5.0 if mp else 15.0)  # the constants of the previous estimate, ~100 us / step
    else:
        per_step, setup = _calibrate(form, keep)
        t = (steps * per_step * (1.3 if keep else 1.0) + setup) * scale  # keep: long runs store 3K arrays
    b = 8.0 * (steps + 1) * n + 16.0 * steps
    if keep:
        b += steps * (8.0 * (2 * n * n + n * m) + 3 * 112)
    return t, b


#: digits the Arb balls of the Gram update lose per cycle (h = 100 s: 2.3 per 1000 measured at
#: N = 6502; 3 per 1000 is the bound the estimate uses)
_GRAM_LOSS_PER_CYCLE = 3e-3
#: speed of this machine against the idle 2-core reference of the cost model below: 0.5 is
#: the fastest ever seen (used only to refuse at once what no machine would finish in time)
_GRAM_FLOOR = 0.5


def _calibrate_gram() -> float:
    """The machine's time for the Fig. 1 update, now, over the reference cost model of
    :func:`estimate_pass` (idle 2 cores: ~6 us per cycle per working digit, ~3 ms + 20 us per
    digit per evaluation): one short real pass at 120 working digits, 200 cycles with 10
    evaluations.  Cached per process (~0.3 s idle, more on a loaded machine).
    """
    if "gram" in _CALIBRATION:
        return _CALIBRATION["gram"]

    work = 120
    probe = list(range(20, 201, 20))
    if "gram" not in _PROBES:  # nothing registered: the reference machine, conservatively
        return 2.0
    measured = _PROBES["gram"](work, probe)
    _CALIBRATION["gram"] = max(measured / estimate_pass(probe, work, speed=1.0), _GRAM_FLOOR)
    return _CALIBRATION["gram"]


def estimate_pass(Ns, work: int, upto: int | None = None, speed: float | None = None) -> float:
    """Estimated time, s, of one pass of the Fig. 1 Gram update at ``work`` digits over the
    cycles 1..``upto`` (default ``max(Ns)``), evaluating every N of ``Ns`` on the way.

    The reference cost model (idle 2-core machine): 2e-7 work^2 set-up, 6 us per cycle per
    working digit, 3 ms + 20 us per digit per evaluation; times ``speed``.

    Parameters
    ----------
    Ns : list of int
        Ascending cycle counts.
    work : int
        Working digits.
    upto : int, optional
        Last cycle run (a pass that stops early at a loss of precision).
    speed : float, optional
        This machine's time over the reference; default: measured now (:func:`!_calibrate_gram`).

    Returns
    -------
    float
    """
    import bisect

    Ns = _sorted_counts("Ns", Ns, minimum=0)
    work = check_count("work", work, minimum=1, maximum=10**6)
    if upto is not None:
        upto = check_count("upto", upto, minimum=0)
    speed = _calibrate_gram() if speed is None else check_positive("speed", speed)
    upto = Ns[-1] if upto is None else min(upto, Ns[-1])
    evals = bisect.bisect_right(Ns, upto)
    return speed * (2e-7 * work**2 + upto * 6e-6 * work + evals * (3e-3 + 2e-5 * work))


def estimate_cost(Ns, dps: int) -> float:
    """Estimated time, s, of :func:`~gravalign.conditioning.condition_curve`: the Arb update's
    cost model scaled to this machine by a short measured pass (:func:`!_calibrate_gram`), a
    first pass at ``2 dps + 20`` digits and, when the largest N is beyond the cycles those
    digits reach (the balls lose up to 3 digits per 1000 cycles), the first pass up to there
    plus the restart at the digits the run will ask for (1.5 x the loss + 20).  A run over the
    time limit even on the fastest machine seen is estimated for that, without calibrating.

    Parameters
    ----------
    Ns : list of int
        Ascending.
    dps : int

    Returns
    -------
    float
        Seconds.
    """
    Ns = _sorted_counts("Ns", Ns, minimum=0)
    dps = check_digits("dps", dps)

    def total(speed):
        work = working_digits(dps)
        reach = int((work - 2 * dps - 5) / _GRAM_LOSS_PER_CYCLE)
        if Ns[-1] <= reach:
            return estimate_pass(Ns, work, speed=speed)
        need = int(math.ceil(1.5 * _GRAM_LOSS_PER_CYCLE * Ns[-1])) + 20
        if work + need > 10**6:  # digits no pass can carry: beyond any limit
            return math.inf
        return estimate_pass(Ns, work, upto=reach, speed=speed) + estimate_pass(Ns, work + need, speed=speed)

    floor = total(_GRAM_FLOOR)
    return floor if floor > current_time_limit() else total(None)


#: counts above this are returned capped by :func:`steps_for_hours` (no such run passes the budget)
_STEPS_CAP = 10**18


def steps_for_hours(hours, h, name: str = "hours") -> int:
    """Whole measurement steps for a horizon in hours: ``hours * 3600 / h`` rounded UP.

    A horizon that is a whole number of steps to a relative 1e-9 (24 h at h = 20 s: exactly
    4320) gives that number; any other is rounded up to the next step (10 s at h = 20 s: one
    step, 20 s), so the run covers at least the horizon asked for; :func:`horizon_note` says
    so.  A horizon shorter than 1e-9 of a step is zero steps and refused.

    Parameters
    ----------
    hours : float
        Horizon T, h; finite and > 0.
    h : float
        Measurement step, s; finite and > 0.
    name : str
        The user's name of ``hours``, quoted by the messages.

    Returns
    -------
    int
        Steps K >= 1 (K h >= 3600 hours); counts beyond 1e18 are returned as 1e18, which no
        run's budget admits.

    Raises
    ------
    ValueError
        When ``hours`` or ``h`` is not a finite positive real number, or the horizon is zero steps.

    Examples
    --------
    >>> steps_for_hours(24, 20.0), steps_for_hours(10 / 3600, 20.0), steps_for_hours(0.01, 30.0)
    (4320, 1, 2)
    """
    hours = check_positive(name, hours)
    h = check_positive("h", h)
    k = hours * 3600.0 / h
    if not k < _STEPS_CAP:
        return _STEPS_CAP
    r = round(k)
    steps = int(r) if abs(k - r) <= 1e-9 * max(1.0, r) else int(math.ceil(k))
    if steps < 1:
        raise ValueError(f"{name} must cover at least one step h = {h:g} s, got {hours:g}")
    return steps


def horizon_note(hours, h, steps: int, name: str = "hours") -> str:
    """The sentence a caller shows when :func:`steps_for_hours` rounded a horizon up ('' if not).

    Parameters
    ----------
    hours : float
        The horizon asked for, h.
    h : float
        Measurement step, s.
    steps : int
        What :func:`steps_for_hours` returned.
    name : str
        The user's name of ``hours``.

    Returns
    -------
    str
        ``''`` when ``steps * h`` is the horizon to a relative 1e-9, else e.g. ``"horizon
        rounded up to 1 steps = 20 s (hours = 0.0028 is 10.08 s, not a whole number of steps
        of h = 20 s)"``.
    """
    hours = check_positive(name, hours)
    h = check_positive("h", h)
    steps = check_count("steps", steps, minimum=1)
    T = float(hours) * 3600.0
    if steps >= _STEPS_CAP or abs(steps * float(h) - T) <= 1e-9 * max(T, float(h)):
        return ""
    return (
        f"horizon rounded up to {steps} steps = {steps * float(h):.10g} s ({name} = {float(hours):g} is "
        f"{T:.10g} s, not a whole number of steps of h = {float(h):g} s)"
    )


def estimate_gramian(orientations: int, periods: int, work: int) -> tuple[float, float]:
    """Estimated time (s) and memory (bytes) of :func:`~gravalign.observability.gramian_observability`.

    The reference cost (the machine of :func:`!_calibrate_gram` at speed 1; 18 states, measured
    at 120 and 320 working digits): one orientation of one period (two Arb products of the
    108 x 18 Krylov block, one 18 x 18 step) 20 ms x (work/120)^0.7, plus 1.45 s x
    (work/120)^0.4 for the set-up and the 18 x 18 mpmath eigen-decomposition; times this
    machine's measured Arb speed (a run over the limit even at the fastest speed seen is
    estimated at that, without calibrating).  A constant model runs one block whatever
    ``periods`` says.

    Parameters
    ----------
    orientations : int
        Positions of the indexing schedule (1: constant model).
    periods : int
        Periods stacked.
    work : int
        Working digits.

    Returns
    -------
    (seconds, nbytes) : tuple of float
    """
    orientations = check_count("orientations", orientations, minimum=1, maximum=10**3)
    periods = check_count("periods", periods, *LOOP_RANGES["periods"])
    work = check_count("work", work, minimum=1, maximum=10**6)
    loops = orientations * (periods if orientations > 1 else 1)
    ref = 1.45 * (work / 120.0) ** 0.4 + loops * 20e-3 * (work / 120.0) ** 0.7
    t = ref * _GRAM_FLOOR
    if t <= current_time_limit():
        t = ref * _calibrate_gram()
    return t, 4 * 2 * 108 * 18 * (64 + work / 2.0) * orientations


def estimate_figures(hours, N: int, h: float = 20.0, dims: int = 3, extras: bool = True) -> tuple[float, float]:
    """Estimated time (s) and peak memory (bytes) of :func:`gravalign.figures.write_figures`.

    Made without importing it (matplotlib): the Fig. 1 curve N = 2..``N`` at 50 digits
    (:func:`estimate_cost`), two kept covariance runs of ``hours`` (:func:`estimate_run`), and
    what does not depend on them, measured on the reference machine of :func:`estimate_pass`
    and scaled by this machine's measured speed: 8 s of imports, 3 s to draw and write each
    figure (PNG and PDF; 7, or 10 with the extras), 100 s for the extra figures' studies
    (observability near the pole, linearisation check, Schuler loop).  Memory: the kept run and
    ~4 (K+1, n) arrays of its realisation.  (Measured against the whole command:
    ``bench/estimates.py --cli``; ``write_figures`` checks a cruder sum against the library's
    limit itself.)

    Parameters
    ----------
    hours : float
        Kalman horizon, h, > 0.
    N : int
        Largest N of Fig. 1, in [2, 100000].
    h : float
        Measurement step, s.
    dims : {2, 3}
    extras : bool
        The extra figures too.

    Returns
    -------
    (seconds, nbytes) : tuple of float
    """
    steps = steps_for_hours(hours, h)
    N = check_count("N", N, minimum=2, maximum=100_000)
    if not isinstance(dims, int) or isinstance(dims, bool) or dims not in (2, 3):
        raise ValueError(f"dims must be 2 or 3, got {dims!r:.40}")
    extras = check_flag("extras", extras)
    n = 18 if dims == 3 else 14
    t_k, b_k = estimate_run(n, 6, steps, "sqrt", True)
    t = estimate_cost(range(2, N + 1), 50) + 2 * t_k
    fixed = 8.0 + 3.0 * (10 if extras else 7) + (100.0 if extras else 0.0)
    nbytes = b_k + 32.0 * (steps + 1) * n
    floor = t + fixed * _GRAM_FLOOR
    if floor > current_time_limit():
        return floor, nbytes
    return t + fixed * _calibrate_gram(), nbytes
