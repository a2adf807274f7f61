"""What this machine allows and how a run is refused: the limits, the refusal, the calibrations.

A run whose estimated time or memory exceeds :data:`TIME_LIMIT_SECONDS` or
:data:`MEMORY_LIMIT_BYTES` is refused before it starts (:func:`check_budget`), with the
estimate in the message.  A caller may set another time limit for a block (:func:`time_limit`:
the command line refuses beyond 10 min unless ``--force``, which lifts the time limit).

Each estimate lives beside the work it estimates (the room that owns it declares its cost as
a function of its sizes): a filter form's in its row of :data:`gravalign.kalman.FORMS`
(:func:`gravalign.kalman.estimate_run`), Fig. 1's in :mod:`gravalign.conditioning`
(:func:`~gravalign.conditioning.estimate_cost`), the Gramian's in :mod:`gravalign.observability`
(:func:`~gravalign.observability.estimate_gramian`), the simulator's beside it, a study's in its
row of :data:`gravalign.studies.STUDIES`, the ``figures`` command's in :mod:`gravalign.cli`
(:func:`~gravalign.cli.estimate_figures`, made before matplotlib is imported).  This module keeps
what they share: the probes those rooms register (:func:`register_probe`) and the calibrations
made with them once per process (:func:`step_calibration`: seconds per filter step;
:func:`arb_speed`: this machine's Arb speed), and the step counting of a horizon
(:func:`steps_for_hours`, :func:`horizon_note`).  It imports none of those rooms (they import it).
"""

from __future__ import annotations

import contextlib
import math

from gravalign.validation import check_count, check_positive

__all__ = [
    "ARB_SPEED_FLOOR",
    "MEMORY_LIMIT_BYTES",
    "TIME_LIMIT_SECONDS",
    "arb_speed",
    "check_budget",
    "current_time_limit",
    "horizon_note",
    "register_probe",
    "step_calibration",
    "steps_for_hours",
    "time_limit",
    "time_limit_hint",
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


def _fmt_seconds(s: float) -> str:
    if not math.isfinite(s) or s > 1e12:
        return "more than 1e12 s"
    return f"{s:.3g} s" if s < 120 else (f"{s / 60:.3g} min" if s < 7200 else f"{s / 3600:.3g} h")


#: what the calibrations measured, once per process (keys: ``(form, keep)`` of a float64 filter
#: form and ``("mp", False)`` of the Arb reference, by :func:`step_calibration`; ``"gram"``, the
#: Arb speed of this machine, by :func:`arb_speed`)
_CALIBRATION: dict = {}
_calibrating = False
#: name -> the short real run a calibration times, registered by the module that owns the work
#: (``"filter"``: :mod:`gravalign.kalman`; ``"gram"``: :mod:`gravalign.conditioning`), so that this
#: module needs neither (they import it)
_PROBES: dict = {}
#: this machine's Arb time over the idle 2-core reference of the cost models: the fastest ever seen
#: (an estimate at this speed over the limit is refused at once, without calibrating)
ARB_SPEED_FLOOR = 0.5
#: the speed :func:`arb_speed` answers when no ``"gram"`` probe is registered (conservative)
_ARB_SPEED_UNMEASURED = 2.0


def register_probe(name: str, fn) -> None:
    """Register the short real run that calibrates the estimates of ``name``.

    Parameters
    ----------
    name : {"filter", "gram"}
        ``"filter"``: ``fn(form, steps, keep, progress)`` runs the filter on the paper's 18-state
        model, calling ``progress(k, K)`` as it goes (timed by :func:`step_calibration`);
        ``"gram"``: ``fn() -> float``, the time of a short Fig. 1 update over its reference cost
        model (dimensionless; :func:`arb_speed`).
    fn : callable
    """
    if name not in ("filter", "gram"):
        raise ValueError(f"name must be 'filter' or 'gram', got {name!r:.40}")
    if not callable(fn):
        raise ValueError(f"fn must be callable, got {fn!r:.40}")
    _PROBES[name] = fn


def step_calibration(key, form: str, steps: int, keep: bool) -> tuple[float, float] | None:
    """(seconds per step, seconds of set-up) of a filter form on this machine, now, or None.

    One short run of the registered ``"filter"`` probe (``form``, ``steps`` cycles, ``keep``),
    timed between its progress calls from the first tick to the last so that the set-up does
    not count (it is returned apart).  Cached per process under ``key``; 0.1-0.5 s the first
    time (more on a loaded machine).  A form's cost (:attr:`gravalign.kalman.Form.cost`) calls
    this and falls back on its floor model when it answers None.

    Parameters
    ----------
    key : hashable
        What the measurement is cached under (e.g. ``("sqrt", False)``).
    form : str
        The form the probe runs.
    steps : int
        Cycles of the probe run.
    keep : bool
        Whether the probe run keeps gains and covariances.

    Returns
    -------
    (float, float) or None
        Seconds per step and seconds of set-up; None when no ``"filter"`` probe is registered,
        or while a calibration is under way (the probe's own budget check then uses the floor).
    """
    if key in _CALIBRATION:
        return _CALIBRATION[key]
    if _calibrating or "filter" not in _PROBES:
        return None
    return _measure_steps(key, form, steps, keep)


def _measure_steps(key, form: str, steps: int, keep: bool) -> tuple[float, float]:
    global _calibrating
    import time

    ticks = []
    _calibrating = True
    start = time.perf_counter()
    try:
        _PROBES["filter"](form, steps, keep, lambda k, K: ticks.append((k, time.perf_counter())))
    finally:
        _calibrating = False
    (k0, t0), (k1, t1) = ticks[0], ticks[-1]
    per = max(t1 - t0, 1e-9) / max(k1 - k0, 1)
    _CALIBRATION[key] = (per, max(t0 - start - k0 * per, 0.0))
    return _CALIBRATION[key]


def arb_speed() -> float:
    """The time of Arb work on this machine over the idle 2-core reference of the cost models, now.

    The registered ``"gram"`` probe (:mod:`gravalign.conditioning`: one short Fig. 1 pass at 120
    working digits) measured once per process (~0.3 s idle, more on a loaded machine), at
    least :data:`ARB_SPEED_FLOOR`; 2 (conservatively) when no probe is registered.

    Returns
    -------
    float
        Dimensionless (1: the reference machine; 2: twice as slow).
    """
    if "gram" in _CALIBRATION:
        return _CALIBRATION["gram"]
    if "gram" not in _PROBES:  # nothing registered: the reference machine, conservatively
        return _ARB_SPEED_UNMEASURED
    _CALIBRATION["gram"] = max(_PROBES["gram"](), ARB_SPEED_FLOOR)
    return _CALIBRATION["gram"]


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
