"""The square-root covariance form of eq. (8): QR array form, float64 (the library's default form).

The factor S of P = S S^T is propagated by QR of ``[Phi S, Lq]`` (time update) and of the pre-array
``[[Rh, H S], [0, S]]`` (measurement update), so P stays symmetric and positive semidefinite by
construction and the innovation covariance is tested on its factor.  Where the prior covariances
are not kept, both updates are one QR of ``[[Rh, H Phi S, H Lq], [0, Phi S, Lq]]`` (the same
factors, one LAPACK call a step: measured 0.71x the time of the two; sigma equal to 1e-11, 1.4e-10 at 80 deg in
the derived variant).

The conditioning test of the innovation covariance (:func:`~gravalign.kalman._linalg.factor_rcond`
above :data:`~gravalign.kalman._linalg.S_RCOND_MIN`) is made for blocks of :data:`_CHECK_EVERY`
steps in one stacked eigensolve (a step that fails ends the run exactly where a per-step test
would; what the block computed after it is discarded): measured 1.4-2x fewer seconds a step
(``bench/filter_step.py``), the same bits.  Runs that keep gains or count health test every step.
"""

from __future__ import annotations

import numpy as np

from gravalign.kalman._linalg import (
    S_RCOND_MIN,
    FilterBreakdown,
    _float64_cost,
    _health,
    _qr_r,
    _singular_S_message,
    _sqrt_gain,
    factor_rcond,
    first_singular_factor,
    psd_factor,
)
from gravalign.kalman._result import FilterRun

_CHECK_EVERY = 64  #: steps whose innovation conditioning is tested together (one stacked eigensolve)


def _sqrt_cost(n: int, m: int, steps: int, keep: bool, digits=None) -> tuple[float, float]:
    """Estimated time (s) and memory (bytes) of :func:`_run_sqrt`: the float64 forms' cost model
    (:func:`~gravalign.kalman._linalg._float64_cost`) at the per-step cost measured for ``sqrt``.
    """
    return _float64_cost("sqrt", n, m, steps, keep)


def _run_sqrt(sch, segs, seq, P0, steps: int, keep: bool, health: bool, on_failure: str, progress) -> FilterRun:
    """Square-root covariance run over ``steps`` cycles (arguments validated by ``covariance_run``).

    Parameters
    ----------
    sch : ModelSchedule
        The float64 schedule.
    segs : list of FloatSegment
        Its segments' float64 matrices and factors.
    seq : sequence of int
        Segment index of each step.
    P0 : (n, n) array
        Prior covariance, SI.
    steps : int
        Cycles K.
    keep, health : bool
        Keep gains and P-/P+; count unhealthy steps.
    on_failure : {"raise", "stop"}
        What a breakdown does.
    progress : callable or None
        ``progress(k, K)`` every 10 %.

    Returns
    -------
    FilterRun
    """
    form = "sqrt"
    n = sch.n
    sig = np.empty((steps + 1, n))
    sig[0] = np.sqrt(np.diag(P0))
    gains, Ppri, Ppost = [], [], []
    bad = [0, 0]
    tick = max(1, steps // 10)
    failed = None
    S = _qr_r(psd_factor(P0).T).T
    pre = []  # pre-array of each segment (see the loop)
    for g in segs:
        m, r = g.H.shape[0], g.Rh.shape[1]
        if keep:
            A = np.zeros((m + n, r + n))
        else:
            A = np.zeros((m + n, r + n + g.Lq.shape[1]))
            A[:m, r + n :] = g.H @ g.Lq
            A[m:, r + n :] = g.Lq
        A[:m, :r] = g.Rh
        pre.append(A)
    # the conditioning test of S is made for a block of steps at once (one stacked eigensolve);
    # a step that fails ends the run as if tested alone: what follows it is discarded.  Runs
    # that keep gains or count health test every step (a gain or a health count of a lost S
    # would raise before the test)
    block = 1 if keep or health else _CHECK_EVERY
    pending = []  # Se of the steps not yet tested
    k = 0
    while k < steps:
        k += 1
        g, A = segs[seq[k - 1]], pre[seq[k - 1]]
        m, r = g.H.shape[0], g.Rh.shape[1]
        if keep:
            # time update: S- S-^T = Phi S S^T Phi^T + Qd
            S = _qr_r(np.hstack([g.Phi @ S, g.Lq]).T).T
            Ppri.append(S @ S.T)
            # measurement update, array form:  [[Rh, H S-], [0, S-]] Theta = [[Se, 0], [Kb, S+]]
            A[:m, r:] = g.H @ S
            A[m:, r:] = S
            L = _qr_r(A.T).T
        else:
            # both updates in one triangularisation (S- S-^T = Phi S S^T Phi^T + Lq Lq^T is never
            # formed): [[Rh, H Phi S, H Lq], [0, Phi S, Lq]] Theta = [[Se, 0, 0], [Kb, S+, 0]]
            PS = g.Phi @ S
            A[:m, r : r + n] = g.H @ PS
            A[m:, r : r + n] = PS
            L = _qr_r(A.T).T
        Se, Kb, S = L[:m, :m], L[m:, :m], L[m:, m : m + n]
        pending.append(Se)
        if len(pending) == block or k == steps:
            if block == 1:
                rc = factor_rcond(Se)
                hit = None if rc > S_RCOND_MIN else (0, rc)
            else:
                hit = first_singular_factor(pending)
            if hit is not None:
                i, rc = hit
                k = k - len(pending) + 1 + i
                if on_failure == "raise":
                    raise FilterBreakdown(_singular_S_message(form, k, sch.h, rc))
                failed = k
                sig[k:] = np.nan
                break
            pending = []
        if keep:
            gains.append(_sqrt_gain(Se, Kb))
            Ppost.append(S @ S.T)
        sig[k] = np.sqrt(np.add.reduce(S * S, axis=1))  # = np.sum(..., axis=1), without its wrapper
        if health:
            bad = [b + f for b, f in zip(bad, _health(S @ S.T))]
        if progress and (k % tick == 0 or k == steps):
            progress(k, steps)

    return FilterRun(
        t=sch.h * np.arange(steps + 1),
        sigma=sig,
        state_names=sch.state_names,
        form=form,
        gains=tuple(gains),
        P_prior=tuple(Ppri),
        P_post=tuple(Ppost),
        failed_at=failed,
        asym_steps=int(bad[0]),
        indef_steps=int(bad[1]),
    )
