"""The fixed-interval Rauch-Tung-Striebel smoother of a covariance run of eq. (8).

It runs backwards over the P-(k), P+(k) that :func:`~gravalign.kalman.covariance_run` keeps
(``keep=True``) and gives the smoothed standard deviations: what the whole record, not only
its past, tells about the state at each cycle.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gravalign.discretisation import AnyModel
from gravalign.kalman_linalg import float_segments

if TYPE_CHECKING:
    from gravalign.kalman import FilterRun

__all__ = ["rts_smoother"]


def rts_smoother(model: AnyModel, run: FilterRun) -> np.ndarray:
    """Fixed-interval Rauch-Tung-Striebel smoothed sigmas (covariance only).

    Parameters
    ----------
    model : DiscreteModel or ModelSchedule
        The model of ``run``.
    run : FilterRun
        Made with ``keep=True``.

    Returns
    -------
    (K+1, n) array
        Smoothed standard deviations, SI.
    """
    from gravalign.kalman import FilterRun     # late import: kalman imports this module

    if not isinstance(run, FilterRun):
        raise ValueError(f"run must be a FilterRun (covariance_run(..., keep=True)), got {type(run).__name__}")
    if not run.P_post:
        raise ValueError("the covariance run must be made with keep=True")
    segs, sch = float_segments(model)
    K = len(run.P_post)
    seq = sch.segments(K)
    Ps = run.P_post[-1].copy()
    out = np.empty((K + 1, sch.n))
    out[K] = np.sqrt(np.abs(np.diag(Ps)))
    for k in range(K - 1, 0, -1):
        Phi = segs[seq[k]].Phi                  # propagates from t_k to t_(k+1)
        Pf, Pp = run.P_post[k - 1], run.P_prior[k]
        C = np.linalg.lstsq(Pp.T, (Pf @ Phi.T).T, rcond=None)[0].T   # C = Pf Phi^T Pp^-1
        Ps = Pf + C @ (Ps - Pp) @ C.T
        out[k] = np.sqrt(np.abs(np.diag(Ps)))
    out[0] = run.sigma[0]
    return out
