"""The reference filter of eq. (8): Joseph form in Arb ball arithmetic (python-flint).

Every model of the schedule is rebuilt from its own definition at the reference precision
(Phi and Qd by Arb's matrix exponential, :func:`~gravalign.discretise`), so the
reference shares no float64 rounding with the forms it judges.  After each cycle the balls
are collapsed to their midpoints: this is a floating-point reference at ``digits`` digits
(50 by default), not an enclosure.
"""

from __future__ import annotations

import math
import re
from functools import partial

import flint
import numpy as np

from gravalign._arb import arb_context, arb_to_mpf, to_arb_mat
from gravalign._discretisation import as_schedule
from gravalign.budget import check_budget, step_calibration
from gravalign.kalman._linalg import FilterBreakdown, _calibrated_cost, _check_P0
from gravalign.kalman._result import FilterRun
from gravalign.validation import check_choice, check_count, check_digits


def _mp_tail(form) -> str | None:
    """The digits after ``mp`` of a name of the family ``mpNN`` (``''`` for ``mp``), or None when
    ``form`` is not of the family (the one place that reads the shape of the name).
    """
    tail = form[2:] if isinstance(form, str) and form.startswith("mp") else None
    if tail is None or (tail and not re.fullmatch(r"[0-9]{1,6}", tail)):
        return None
    return tail


def parse_mp_form(form: str) -> int:
    """Digits of an ``mpNN`` form name (``mp`` alone: 50).

    Parameters
    ----------
    form : str
        ``"mp"`` or ``"mp"`` followed by ASCII digits, NN in [16, 1000].

    Returns
    -------
    int
        Decimal digits.

    Examples
    --------
    >>> parse_mp_form("mp80")
    80
    """
    tail = _mp_tail(form)
    if tail is None:
        raise ValueError(f"form must be 'mp' or mpNN (the Arb reference at NN digits, 16..1000), got {form!r}")
    return check_digits("form digits (mpNN)", int(tail) if tail else 50, minimum=16, maximum=1000)


#: seconds per cycle of the Arb reference at 50 digits, 18 states: the fastest seen on any machine
#: (a run over the limit even at this cost is refused at once, without calibrating)
MP_STEP_FLOOR = 0.5e-3


def _arb_cost(n: int, m: int, steps: int, keep: bool, digits: int) -> tuple[float, float]:
    """Estimated time (s) and peak memory (bytes) of :func:`arb_run` at ``digits`` digits.

    Time: the per-step cost at 50 digits measured on this machine once per process
    (:func:`gravalign.budget.step_calibration`: 10 steps of ``mp50`` on the paper's 18-state
    model) plus its set-up, times 1.3 with ``keep``, scaled as (n/18)^3 (1 + digits/100) / 1.5.
    A run over 10 times the time limit even at :data:`MP_STEP_FLOOR` a step, or one estimated
    while a calibration runs, is estimated at 5 times that floor, without calibrating.  Memory:
    :func:`~gravalign.kalman._result._run_memory`.
    """
    scale = (1 + digits / 100.0) / 1.5 * (n / 18.0) ** 3
    calibrate = partial(step_calibration, ("mp", False), "mp50", 10, False)
    return _calibrated_cost(n, m, steps, keep, scale, MP_STEP_FLOOR, 5.0, calibrate)


def _scaled_rcond_lg(S, m: int) -> float:
    """log10 of 1 / (||D S D||_F ||(D S D)^-1||_F), D = diag(S)^-1/2 (within a factor m of the
    2-norm reciprocal condition); -inf if D S D cannot be inverted at the working precision.
    """
    D = flint.arb_mat(m, m)
    for i in range(m):
        if not S[i, i] > 0:
            return -math.inf
        D[i, i] = 1 / S[i, i].sqrt()
    # midpoints, as everywhere in this reference (a floating-point computation at `digits`): the
    # radii that ball elimination accumulates for an ill-conditioned but regular S would
    # otherwise swallow the estimate (an attitude reference made every aided run 'singular')
    Ss = (D * S * D).mid()
    try:
        Si = Ss.inv().mid()
    except ZeroDivisionError:  # singular at the working precision
        return -math.inf
    f = lambda M: sum(M[i, j] ** 2 for i in range(m) for j in range(m)).sqrt()  # noqa: E731
    r = (1 / (f(Ss) * f(Si))).mid()
    return float(r.log().mid()) / math.log(10) if r > 0 else -math.inf


def arb_run(schedule, P0, steps: int, form: str = "mp50", progress=None, on_failure: str = "raise"):
    """Covariance run of a schedule at the digits of ``form``.

    Parameters
    ----------
    schedule : ModelSchedule
        Rebuilt at the form's digits from each model's definition.
    P0 : (n, n) array
        Prior covariance, SI (validated by :func:`~gravalign.kalman.covariance_run`).
    steps : int
        Cycles K >= 1.
    form : str
        ``mpNN``.
    progress : callable, optional
        ``progress(k, K)`` every 10 % of the steps.
    on_failure : {"raise", "stop"}
        As in :func:`~gravalign.kalman.covariance_run`.

    Returns
    -------
    FilterRun

    Raises
    ------
    FilterBreakdown
        When the scaled innovation covariance S is singular to half the working digits
        (reciprocal condition below 10^-(digits/2)): the gain would keep fewer than half its
        digits, as in the deterministic model, whose exact S is singular at cycle 4.
    """
    digits = parse_mp_form(form)
    try:
        schedule = as_schedule(schedule)
    except ValueError:
        raise ValueError(
            f"schedule must be a DiscreteModel or a ModelSchedule, got {type(schedule).__name__}"
        ) from None
    steps = check_count("steps", steps, minimum=1)
    on_failure = check_choice("on_failure", on_failure, ("raise", "stop"))
    P0 = _check_P0(P0, schedule.n)
    check_budget(
        f"steps = {steps} with form {form!r}",
        *_arb_cost(schedule.n, schedule.models[0].H.shape[0], steps, False, digits),
        "ask for fewer steps",
    )
    sch = schedule.at_precision(digits)
    n = sch.n
    seq = sch.segments(steps)
    sig = np.empty((steps + 1, n))
    sig[0] = np.sqrt(np.diag(P0))
    tick = max(1, steps // 10)
    failed = None
    with arb_context(digits):
        segs = []
        for d in sch.models:
            Phi, Qd, H, R = (to_arb_mat(a) for a in (d.Phi, d.Qd, d.H, d.R))
            segs.append((Phi, Phi.transpose(), Qd, H, H.transpose(), R))
        P = to_arb_mat(P0)
        I = flint.arb_mat(n, n)
        for i in range(n):
            I[i, i] = 1
        for k in range(1, steps + 1):
            Phi, PhiT, Qd, H, HT, R = segs[seq[k - 1]]
            P = Phi * P * PhiT + Qd
            S = H * P * HT + R
            lg_rc = _scaled_rcond_lg(S, S.nrows())
            if not lg_rc > -digits / 2:
                if on_failure == "raise":
                    raise FilterBreakdown(
                        f"{form} form: innovation covariance S singular to {digits // 2} of {digits} digits at "
                        f"cycle {k} (t = {k * sch.h:g} s; scaled reciprocal condition "
                        + (f"1e{lg_rc:.0f}" if math.isfinite(lg_rc) else "0")
                        + "): a "
                        "noise-free residual combination is already known (e.g. a deterministic model, "
                        "lam_v = lam_f = 0), so eq. (8) has no unique gain"
                    )
                failed = k
                sig[k:] = np.nan
                break
            K = (S.solve(H * P)).transpose()
            A = I - K * H
            P = A * P * A.transpose() + K * R * K.transpose()
            # collapse the balls to midpoints: a floating-point reference at `digits` digits
            P = P.mid()
            P = (P + P.transpose()) * flint.arb(0.5)
            sig[k] = [math.sqrt(abs(float(arb_to_mpf(P[i, i])))) for i in range(n)]
            if progress and (k % tick == 0 or k == steps):
                progress(k, steps)
    return FilterRun(
        t=sch.h * np.arange(steps + 1), sigma=sig, state_names=sch.state_names, form=f"mp{digits}", failed_at=failed
    )
