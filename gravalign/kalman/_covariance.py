"""The covariance-matrix forms of eq. (8), float64: ``conventional`` P+ = (I - K H) P-, and
``joseph`` P+ = (I - K H) P- (I - K H)^T + K R K^T.

Both lose digits silently on this problem's ill-conditioned P (the precision study of the Kalman
chapter); the square-root form (:mod:`gravalign.kalman._sqrt`) and the Arb reference do not.
"""

from __future__ import annotations

import numpy as np

from gravalign.kalman._linalg import (
    S_RCOND_MIN,
    FilterBreakdown,
    _float64_cost,
    _health,
    _rcond,
    _singular_S_message,
)
from gravalign.kalman._result import FilterRun


def _covariance_cost(n: int, m: int, steps: int, keep: bool, digits=None, form: str = "joseph") -> tuple[float, float]:
    """Estimated time (s) and memory (bytes) of :func:`_run_covariance`: the float64 forms' cost
    model (:func:`~gravalign.kalman._linalg._float64_cost`) at the per-step cost measured for ``form``.
    """
    return _float64_cost(form, n, m, steps, keep)


def _conventional_update(P, K, H, R, I):
    """P+ = (I - K H) P- (n x n arrays)."""
    return (I - K @ H) @ P


def _joseph_update(P, K, H, R, I):
    """P+ = (I - K H) P- (I - K H)^T + K R K^T (n x n arrays)."""
    A = I - K @ H
    return A @ P @ A.T + K @ R @ K.T


def _run_covariance(
    sch, segs, seq, P0, steps: int, keep: bool, health: bool, on_failure: str, progress, form: str = "joseph"
) -> FilterRun:
    """Covariance-matrix run over ``steps`` cycles (arguments validated by ``covariance_run``).

    Parameters
    ----------
    sch, segs, seq, P0, steps, keep, health, on_failure, progress
        As :func:`gravalign.kalman._sqrt._run_sqrt`.
    form : {"conventional", "joseph"}
        The measurement update.

    Returns
    -------
    FilterRun
    """
    update = {"conventional": _conventional_update, "joseph": _joseph_update}[form]
    n = sch.n
    sig = np.empty((steps + 1, n))
    sig[0] = np.sqrt(np.diag(P0))
    gains, Ppri, Ppost = [], [], []
    bad = [0, 0]
    tick = max(1, steps // 10)
    failed = None
    P = P0.copy()
    I = np.eye(n)
    for k in range(1, steps + 1):
        g = segs[seq[k - 1]]
        P = g.Phi @ P @ g.Phi.T + g.Qd
        if keep:
            Ppri.append(P.copy())
        Sinn = g.H @ P @ g.H.T + g.R
        try:
            if not np.all(np.isfinite(Sinn)):
                raise np.linalg.LinAlgError
            np.linalg.cholesky((Sinn + Sinn.T) / 2)
            rc = _rcond(Sinn)
            if not rc > S_RCOND_MIN:
                if on_failure == "raise":
                    raise FilterBreakdown(_singular_S_message(form, k, sch.h, rc))
                raise np.linalg.LinAlgError
            K = np.linalg.solve(Sinn, g.H @ P).T
        except np.linalg.LinAlgError:
            if on_failure == "raise":
                raise FilterBreakdown(
                    f"{form} form: innovation covariance not positive definite at "
                    f"cycle {k} (t = {k * sch.h:g} s); use form='sqrt' or 'mp50'"
                ) from None
            failed = k
            sig[k:] = np.nan
            break
        P = update(P, K, g.H, g.R, I)
        if keep:
            gains.append(K)
            Ppost.append(P.copy())
        if health:
            bad = [b + f for b, f in zip(bad, _health(P))]
        sig[k] = np.sqrt(np.abs(np.diag(P)))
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
