"""What Fig. 1 costs: the reference cost model of the Arb Gram update and the estimate of a curve.

:func:`estimate_pass` is one pass of the update at a number of working digits (the idle 2-core
reference machine's cost, times this machine's measured Arb speed,
:func:`gravalign.budget.arb_speed`, which the probe of ``_arb`` calibrates against it);
:func:`estimate_cost` is :func:`~gravalign.conditioning.condition_curve`, restart included.
"""

from __future__ import annotations

import math

from gravalign._precision import working_digits
from gravalign.budget import ARB_SPEED_FLOOR, arb_speed, current_time_limit
from gravalign.validation import check_count, check_counts, check_digits, check_positive

#: digits the Arb balls of the Gram update lose per cycle (h = 100 s: 2.3 per 1000 measured at
#: N = 6502; 3 per 1000 is the bound the estimate uses)
_GRAM_LOSS_PER_CYCLE = 3e-3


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
        This machine's time over the reference; default: measured now
        (:func:`gravalign.budget.arb_speed`).

    Returns
    -------
    float
    """
    import bisect

    Ns = _sorted_counts("Ns", Ns, minimum=0)
    work = check_count("work", work, minimum=1, maximum=10**6)
    if upto is not None:
        upto = check_count("upto", upto, minimum=0)
    speed = arb_speed() if speed is None else check_positive("speed", speed)
    upto = Ns[-1] if upto is None else min(upto, Ns[-1])
    evals = bisect.bisect_right(Ns, upto)
    return speed * (2e-7 * work**2 + upto * 6e-6 * work + evals * (3e-3 + 2e-5 * work))


def estimate_cost(Ns, dps: int) -> float:
    """Estimated time, s, of :func:`~gravalign.conditioning.condition_curve`: the Arb update's
    cost model scaled to this machine by a short measured pass (:func:`gravalign.budget.arb_speed`), a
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

    floor = total(ARB_SPEED_FLOOR)
    return floor if floor > current_time_limit() else total(None)
