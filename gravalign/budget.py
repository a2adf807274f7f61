"""What a run costs and what this machine allows: the limits, the refusal, the estimates.

A run whose estimated time or memory exceeds :data:`TIME_LIMIT_SECONDS` or
:data:`MEMORY_LIMIT_BYTES` is refused before it starts (:func:`check_budget`), with the
estimate in the message.  The estimates of the long computations live here too:
:func:`estimate_run` (a covariance run of :func:`gravalign.kalman.covariance_run`) and
:func:`estimate_cost` (a Fig. 1 curve of :func:`gravalign.conditioning.condition_curve`).
"""
from __future__ import annotations

import math

__all__ = ["MEMORY_LIMIT_BYTES", "TIME_LIMIT_SECONDS", "check_budget", "estimate_run", "estimate_cost"]

#: what one run may ask of this machine (2 cores, 24 GiB): refused above, with the estimate
MEMORY_LIMIT_BYTES = 8 * 2 ** 30
TIME_LIMIT_SECONDS = 3600.0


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
        When ``seconds > TIME_LIMIT_SECONDS`` or ``nbytes > MEMORY_LIMIT_BYTES``.
    """
    if not (seconds <= TIME_LIMIT_SECONDS and nbytes <= MEMORY_LIMIT_BYTES):
        raise ValueError(f"{what}: estimated {_fmt_seconds(seconds)} and {nbytes / 2 ** 30:.3g} GiB of memory; "
                         f"the limits are {_fmt_seconds(TIME_LIMIT_SECONDS)} and "
                         f"{MEMORY_LIMIT_BYTES / 2 ** 30:g} GiB" + (f"; {hint}" if hint else ""))
    return seconds, nbytes




def _fmt_seconds(s: float) -> str:
    if not math.isfinite(s) or s > 1e12:
        return "more than 1e12 s"
    return f"{s:.3g} s" if s < 120 else (f"{s / 60:.3g} min" if s < 7200 else f"{s / 3600:.3g} h")


def estimate_run(n: int, m: int, steps: int, form: str, keep: bool) -> tuple[float, float]:
    """Estimated time (s) and peak memory (bytes) of :func:`~gravalign.kalman.covariance_run`.

    Measured on this 2-core machine (18 states): float64 forms 40-100 us per step (keep: up to
    150 us), Arb reference 2.7 ms per step at 50 digits, 5.7 ms at 200 (scaled as
    (1 + digits/100) (n/18)^3).  Memory: sigma (K+1, n) doubles and the schedule index, plus
    with ``keep`` two (n, n) covariances and an (n, m) gain per step.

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
    per = (n / 18.0) ** 3
    if form.startswith("mp"):
        digits = int(form[2:]) if form[2:].isdecimal() else 50
        t = steps * 2.2e-3 * (1 + digits / 100.0) * per
    else:
        t = steps * (150e-6 if keep else 100e-6) * max(per, 0.3)
    b = 8.0 * (steps + 1) * n + 16.0 * steps
    if keep:
        b += steps * (8.0 * (2 * n * n + n * m) + 3 * 112)
    return t, b


def estimate_cost(Ns, dps: int) -> float:
    """Estimated time, s, of :func:`~gravalign.conditioning.condition_curve` (measured on 2 cores: one Arb step of the
    18-state update takes ~6 microseconds per working digit, one evaluation ~3 ms + 20 us/digit;
    beyond N = 2000 a restart with the digits the balls are measured to lose is included).

    Parameters
    ----------
    Ns : list of int
    dps : int

    Returns
    -------
    float
        Seconds.
    """
    from gravalign.precision import working_digits   # late import: precision -> params -> validation -> here

    def at(work):
        return 2e-7 * work ** 2 + max(Ns) * 6e-6 * work + len(Ns) * (3e-3 + 2e-5 * work)
    work = working_digits(dps)
    t = at(work)
    if max(Ns) > 2000:       # the balls may widen past the digits (~3 per 1000 cycles): one restart
        t += at(work + int(1.5 * 3e-3 * max(Ns)) + 20)
    return t
