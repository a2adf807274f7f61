"""The numerical building blocks of the float64 filter forms of :mod:`gravalign.kalman`.

Factors of positive semidefinite matrices (:func:`psd_factor`, of whatever rank: the GNSS
noise R of eq. (8) has rank 3 of 6), the float64 matrices of a model's segments with their
factors (:func:`float_segments`), the Householder R factor of the square-root array form, its
gain, the conditioning test of the innovation covariance S (:func:`innovation_rcond`,
:data:`S_RCOND_MIN`) and the health counters of a covariance.  :class:`FilterBreakdown` is
what every form raises when S is lost.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache, partial

import numpy as np
from scipy.linalg.lapack import dgeqrf, dtrtrs

from gravalign._discretisation import AnyModel, as_schedule
from gravalign._lapack import sym_eigvals
from gravalign._precision import to_float
from gravalign.budget import current_time_limit, step_calibration
from gravalign.kalman._result import _run_memory
from gravalign.validation import check_real_array


class FilterBreakdown(ArithmeticError):
    """A form lost positive definiteness of S = H P H^T + R, or S became singular to its
    precision (cannot continue); the message names the cycle.
    """


def _check_P0(P0, n):
    try:
        cplx = np.iscomplexobj(P0)
    except (TypeError, ValueError):  # ragged nesting: check_real_array says so
        cplx = False
    if cplx:
        raise ValueError("P0 must be real (a covariance), got complex entries")
    P0 = check_real_array("P0", P0, shape=(n, n), labels=f"(n, n) = ({n}, {n})")
    if np.abs(P0).max(initial=0.0) > 1e200:
        raise ValueError("P0 entries must lie in [-1e200, 1e200] (SI squared): beyond, products overflow float64")
    if not np.allclose(P0, P0.T, rtol=1e-12, atol=0):
        raise ValueError("P0 must be symmetric")
    if np.any(np.diag(P0) < 0):
        raise ValueError("P0 must be positive semidefinite (negative diagonal)")
    d = np.sqrt(np.diag(P0))
    s = np.where(d > 0, d, 1.0)
    if np.linalg.eigvalsh(P0 / np.outer(s, s)).min() < -1e-12:
        raise ValueError("P0 must be positive semidefinite")
    return P0


def psd_factor(Q) -> np.ndarray:
    """A factor L with L L^T = Q for a symmetric positive semidefinite Q of rank r.

    Eigen-decomposition of the diagonally scaled Q; eigenvalues below 1e-15 of the largest
    are dropped.  Q = 0 gives an (n, 0) factor.

    Parameters
    ----------
    Q : (n, n) array

    Returns
    -------
    (n, r) array
    """
    Q = check_real_array("Q", Q)
    if Q.ndim != 2 or Q.shape[0] != Q.shape[1]:
        raise ValueError(f"Q must be a square (n, n) array, got shape {Q.shape}")
    d = np.sqrt(np.where(np.diag(Q) > 0, np.diag(Q), 1.0))
    w, V = np.linalg.eigh(Q / np.outer(d, d))
    keep = w > 1e-15 * max(w.max(), 0.0) if w.max() > 0 else np.zeros(len(w), bool)
    return (d[:, None] * V[:, keep]) * np.sqrt(w[keep])


@dataclass(frozen=True)
class FloatSegment:
    """float64 matrices of one segment of a schedule, with their factors."""

    Phi: np.ndarray
    Qd: np.ndarray
    H: np.ndarray
    R: np.ndarray
    Lq: np.ndarray  # Qd = Lq Lq^T
    Rh: np.ndarray  # R = Rh Rh^T


def float_segments(model: AnyModel):
    """The float64 matrices of every segment of a model, with their factors.

    Parameters
    ----------
    model : DiscreteModel or ModelSchedule

    Returns
    -------
    (segments, schedule) : (list of FloatSegment, ModelSchedule)
    """
    sch = as_schedule(model)
    segs = []
    for dm in sch.models:
        Phi, Qd, H, R = (to_float(a) for a in (dm.Phi, dm.Qd, dm.H, dm.R))
        # the discretisation's own factor of Qd where it has one (see discretisation.noise_factor)
        Lq = dm.Lq if dm.Lq is not None else psd_factor(Qd)  # None for mp models only
        segs.append(FloatSegment(Phi, Qd, H, R, Lq, psd_factor(R)))
    return segs, sch


def _qr_r(X: np.ndarray) -> np.ndarray:
    """R factor of X = Q R (Householder, LAPACK dgeqrf), shape (n, n) for X of n columns.

    A wide X (fewer rows than columns, a rank-deficient factor) is padded with zero rows.
    """
    m, n = X.shape
    if m < n:
        X = np.vstack([X, np.zeros((n - m, n))])
    qr, _tau, _work, info = dgeqrf(X)
    if info != 0:
        raise FilterBreakdown(f"QR factorisation failed (LAPACK info {info})")
    r = qr[:n]
    r[_below_diagonal(n)] = 0.0  # as np.triu, without its per-call mask (a step's hot path)
    return r


@cache
def _below_diagonal(n: int) -> tuple:
    """Indices of the strictly lower triangle of an (n, n) array."""
    return np.tril_indices(n, -1)


def _singular_S_message(form: str, k: int, h: float, rc: float) -> str:
    return (
        f"{form} form: innovation covariance S singular to float64 precision at cycle {k} (t = {k * h:g} s; "
        f"scaled reciprocal condition {rc:.2g} <= {S_RCOND_MIN:g}): a noise-free residual combination is "
        f"already known (a deterministic model, lam_v = lam_f = 0: eq. (8) has no unique gain), or the "
        f"step h = {h:g} s is so short that consecutive residuals repeat each other to float64 precision "
        f"(use form='mp50'); an mpNN form tells how far the exact filter goes"
    )


def _sqrt_gain(Se: np.ndarray, Kb: np.ndarray) -> np.ndarray:
    """K = Kb Se^-1 (Se lower triangular, S = Se Se^T).

    A zero pivot of Se is an innovation of zero variance: a noise-free residual combination
    whose value the filter already knows (a deterministic model, ``lam_v = lam_f = 0``, after
    P has collapsed).  Its column of Kb is zero as well, and the gain is the minimum-norm one,
    Kb Se^+ (pseudo-inverse), which gives those residuals no weight.
    """
    d = np.abs(np.diag(Se))
    if d.size and d.min() > 1e-12 * d.max():
        # LAPACK's triangular solve directly: scipy.linalg.solve_triangular (1.17) costs ~30x
        # more a call on these 9 x 9 systems for the same routine and the same bits
        x, info = dtrtrs(Se.T, Kb.T, lower=0)
        if info != 0:
            raise FilterBreakdown(f"triangular solve of the gain failed (LAPACK info {info})")
        return x.T
    return Kb @ np.linalg.pinv(Se, rcond=1e-12)


def _health(P):
    """(asymmetric, indefinite) flags of a covariance, on its diagonally scaled form."""
    d = np.sqrt(np.abs(np.diag(P)))
    s = np.where(d > 0, d, 1.0)
    Ps = P / np.outer(s, s)
    return (np.abs(Ps - Ps.T).max() > 1e-12, np.linalg.eigvalsh((Ps + Ps.T) / 2).min() < -1e-12)


#: smallest reciprocal condition of the diagonally scaled innovation covariance S a float64
#: form accepts.  Measured: >= 1.4e-9 over the paper's runs (24 h, 2D/3D, pole, derived,
#: sigma_q = 1e-4, strategic sensors, h = 1 s); the deterministic model (lam_v = lam_f = 0),
#: whose S is exactly singular at cycle 4 (zero to 400 and 600 digits), gives 1.3e-13 there.
S_RCOND_MIN = 1e-11


def innovation_rcond(S: np.ndarray) -> float:
    """Reciprocal condition of D S D, D = diag(S)^-1/2 (S symmetric, float64): lambda_min / lambda_max.

    Parameters
    ----------
    S : (m, m) array
        Innovation covariance, m^2 and m^2/s^2.

    Returns
    -------
    float
        In [-1, 1]; <= 0 for an indefinite or singular S.
    """
    S = check_real_array("S", S)
    if S.ndim != 2 or S.shape[0] != S.shape[1] or S.shape[0] == 0:
        raise ValueError(f"S must be a non-empty square (m, m) array, got shape {S.shape}")
    return _rcond(S)


def _rcond(S: np.ndarray) -> float:
    """:func:`innovation_rcond` of a checked float64 S (the filters' per-step test)."""
    d = np.sqrt(np.abs(np.diag(S)))
    if not np.all(d > 0):
        return 0.0
    w = sym_eigvals((S + S.T) / (2 * np.outer(d, d)))
    return float(w[0] / w[-1]) if w[-1] > 0 else 0.0


def factor_rcond(Se: np.ndarray) -> float:
    """:func:`innovation_rcond` of S = Se Se^T, from the factor (the square-root form's test).

    Parameters
    ----------
    Se : (m, m) array
        A factor of the innovation covariance, m and m/s.

    Returns
    -------
    float
        In [0, 1]; 0 for a singular S.
    """
    d = np.sqrt(np.einsum("ij,ij->i", Se, Se))  # sqrt(diag S): the rows' norms
    if not np.all(d > 0):
        return 0.0
    T = Se / d[:, None]
    w = sym_eigvals(T @ T.T)
    return float(w[0] / w[-1]) if w[-1] > 0 else 0.0


def first_singular_factor(factors, floor: float = S_RCOND_MIN):
    """The first of a sequence of innovation factors whose :func:`factor_rcond` is not above
    ``floor``, tested together (the square-root form checks its steps in blocks: one stacked
    eigensolve for many steps instead of one call a step).

    Parameters
    ----------
    factors : sequence of (m, m) arrays
        Factors Se of S = Se Se^T, in step order (m may differ between entries).
    floor : float
        The reciprocal condition a step must exceed.

    Returns
    -------
    (int, float) or None
        Position in ``factors`` and its reciprocal condition, or None when every one passes.
    """
    by_shape = {}
    for i, Se in enumerate(factors):
        by_shape.setdefault(Se.shape, []).append(i)
    first = None
    for idx in by_shape.values():
        A = np.stack([factors[i] for i in idx])
        d = np.sqrt(np.einsum("kij,kij->ki", A, A))
        ok = np.all(d > 0, axis=1)
        T = A / np.where(ok[:, None], d, 1.0)[:, :, None]
        w = np.linalg.eigvalsh(T @ np.swapaxes(T, 1, 2))
        rc = np.where(ok & (w[:, -1] > 0), w[:, 0] / np.where(w[:, -1] > 0, w[:, -1], 1.0), 0.0)
        bad = np.flatnonzero(~(rc > floor))
        if bad.size and (first is None or idx[bad[0]] < first[0]):
            first = (idx[bad[0]], float(rc[bad[0]]))
    return first


#: seconds per cycle of a float64 form at 18 states: the fastest seen on any machine (a run over
#: the limit even at this cost is refused at once, without calibrating)
FLOAT64_STEP_FLOOR = 20e-6


def _float64_cost(form: str, n: int, m: int, steps: int, keep: bool) -> tuple[float, float]:
    """Estimated time (s) and peak memory (bytes) of a float64 form's covariance run.

    Time: the form's per-step cost measured on this machine once per process
    (:func:`gravalign.budget.step_calibration`: 200 steps of the paper's 18-state model, with
    ``keep`` as asked) plus its set-up, times 1.3 with ``keep`` (long runs store 3K arrays),
    scaled as (n/18)^3 but at least 0.3 (the per-step overhead).  A run over 10 times the time
    limit even at :data:`FLOAT64_STEP_FLOOR` a step, or one estimated while a calibration runs,
    is estimated at 15 times that floor (~300 us a step), without calibrating.  Memory:
    :func:`~gravalign.kalman._result._run_memory`.
    """
    scale = max((n / 18.0) ** 3, 0.3)
    calibrate = partial(step_calibration, (form, bool(keep)), form, 200, bool(keep))
    return _calibrated_cost(n, m, steps, keep, scale, FLOAT64_STEP_FLOOR, 15.0, calibrate)


def _calibrated_cost(n, m, steps, keep, scale, step_floor, uncalibrated, calibrate) -> tuple[float, float]:
    """(seconds, bytes) of a covariance run from its measured per-step cost, as every form's cost
    estimates it: ``calibrate()`` -> (seconds a step, set-up seconds) or None, times 1.3 with
    ``keep``, times ``scale``; a run over 10 times the time limit even at ``step_floor`` a step
    (or one whose calibration is not to be had) is ``uncalibrated`` times that floor, without
    calibrating.  Memory: :func:`~gravalign.kalman._result._run_memory`.
    """
    floor = steps * step_floor * scale
    cal = None if floor > 10 * current_time_limit() else calibrate()
    if cal is None:
        return floor * uncalibrated, _run_memory(n, m, steps, keep)
    per_step, setup = cal
    return (steps * per_step * (1.3 if keep else 1.0) + setup) * scale, _run_memory(n, m, steps, keep)
