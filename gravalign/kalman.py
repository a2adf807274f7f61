"""Kalman filtering of eq. (8), in several numerical forms behind one interface.

Forms
-----
``conventional``  P+ = (I - K H) P-                       (float64)
``joseph``        P+ = (I - K H) P- (I - K H)^T + K R K^T  (float64)
``sqrt``          square-root covariance filter, QR array form (float64)
``mp50`` / ``mpNN``  Joseph form in Arb ball arithmetic at 50 (NN) digits: the reference

Every form takes a :class:`~gravalign.discretisation.DiscreteModel` (constant model) or a
:class:`~gravalign.discretisation.ModelSchedule` (a periodic sequence of models, e.g. an IMU
turned from dwell to dwell).  The mp forms rebuild each model from its own definition at
their precision (:meth:`~gravalign.discretisation.DiscreteModel.at_precision`).

Singular measurement noise.  eps^p = +-Omega eps^q: R = E Sq E^T has rank 3 of 6.  The
innovation covariance S = H P- H^T + R stays positive definite while P- is, so the gain is
well defined; three combinations of the residuals are *noise-free* and each update makes
P+ exactly singular in three directions (rank n - 3).  The square-root form uses the
rectangular factor R^(1/2) = E diag(sigma_q) (6 x 3) in its pre-array, never a Cholesky
factor of the singular R, and carries a factor of P+ of whatever rank it has (rank-deficient
priors and process noise included).

Singular innovation covariance.  Without process noise (``lam_v = lam_f = 0``) the noise-free
residual combinations of a cycle can be already known from the earlier ones: for the paper's
experiment S is exactly singular at cycle 4 (checked at 200, 400 and 600 digits), and eq. (8)
has no unique gain.  Every form then stops with :class:`FilterBreakdown` naming the cycle
(float64: scaled reciprocal condition of S <= :data:`S_RCOND_MIN`; Arb: below 10^-(digits/2))
instead of treating round-off as information (the square-root form once collapsed P to 0).
The covariance forms (``conventional``, ``joseph``) are kept for the precision study of the
book: before S becomes singular they can already have lost digits without any sign (in the
deterministic case Joseph is 37 % off at cycle 3, the conventional form worse); ``sqrt`` (the
default) and ``mpNN`` are the forms to trust, and the book measures the others against them.

The gains do not depend on the data: :func:`covariance_run` computes them once,
:func:`filter_data` applies them to residuals and :mod:`gravalign.montecarlo` to any number
of seeded realisations at once.

Modules: the float64 building blocks (factors, QR, gain, the test of S, :class:`FilterBreakdown`)
are in :mod:`gravalign.kalman_linalg`, the smoother in :mod:`gravalign.smoother`, the time and
memory estimate in :mod:`gravalign.budget`; their public names are importable from here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gravalign.budget import check_budget, estimate_run
from gravalign.discretisation import AnyModel, as_schedule
from gravalign.kalman_linalg import (S_RCOND_MIN, FilterBreakdown, _check_P0, _health, _qr_r, _singular_S_message,
                            _sqrt_gain, float_segments, innovation_rcond, psd_factor)
from gravalign.smoother import rts_smoother
from gravalign.validation import check_choice, check_count

__all__ = ["FORMS", "FilterBreakdown", "FilterRun", "covariance_run", "estimate_run", "innovation_rcond",
           "S_RCOND_MIN", "filter_data", "rts_smoother",
           "psd_factor", "float_segments"]

FORMS = ("conventional", "joseph", "sqrt", "mp50")


@dataclass(frozen=True)
class FilterRun:
    """Result of a covariance run of eq. (8).

    Attributes
    ----------
    t : (K+1,) array
        Times t_k = k h, s.
    sigma : (K+1, n) array
        Standard deviations of the state estimates, SI.
    state_names : tuple of str
    form : str
    gains : tuple of (n, m) arrays
        K_k for k = 1..K (``keep=True`` only).
    P_prior, P_post : tuple of (n, n) arrays
        P-(k) and P+(k), k = 1..K (``keep=True`` only; the smoother and NEES need them).
    failed_at : int or None
        Cycle at which a float64 form broke down (``on_failure="stop"``).
    asym_steps, indef_steps : int
        Steps where the scaled P lost symmetry beyond 1e-12, or had an eigenvalue < -1e-12
        (``health=True``).
    """

    t: np.ndarray
    sigma: np.ndarray
    state_names: tuple
    form: str
    gains: tuple = ()
    P_prior: tuple = ()
    P_post: tuple = ()
    failed_at: int | None = None
    asym_steps: int = 0
    indef_steps: int = 0

    def at_hours(self, hours) -> np.ndarray:
        """sigma at the steps nearest to the given times (h), shape (len(hours), n)."""
        idx = [int(np.argmin(np.abs(self.t - 3600.0 * h))) for h in hours]
        return self.sigma[idx]

    def as_dict(self) -> dict:
        """t, sigma, state names, form and health counters (JSON-ready lists)."""
        return {"t": self.t.tolist(), "sigma": self.sigma.tolist(), "state_names": list(self.state_names),
                "form": self.form, "failed_at": self.failed_at, "asym_steps": self.asym_steps,
                "indef_steps": self.indef_steps}


def covariance_run(model: AnyModel, P0, steps: int, form: str = "sqrt", keep: bool = False,
                   health: bool = False, on_failure: str = "raise", progress=None) -> FilterRun:
    """Run the covariance (and gain) recursion of eq. (8) for ``steps`` cycles.

    Parameters
    ----------
    model : DiscreteModel or ModelSchedule
        float64 model (the mp forms rebuild it at their precision from its definition).
    P0 : (n, n) array
        Prior covariance, SI; positive semidefinite (rank-deficient allowed).
    steps : int
        Number of measurement cycles K >= 1 (t_K = K h).
    form : str
        One of :data:`FORMS`, or ``mpNN`` for NN digits.
    keep : bool
        Keep gains and P-/P+ (data runs, the smoother and Monte Carlo need them).
    health : bool
        Count steps with an asymmetric / indefinite P (float64 forms).
    on_failure : {"raise", "stop"}
        "raise" raises :class:`FilterBreakdown`; "stop" returns NaN sigmas after the failing
        cycle with ``failed_at`` set (the precision study).
    progress : callable, optional
        ``progress(k, K)`` every 10 % of the steps.

    Returns
    -------
    FilterRun

    Examples
    --------
    >>> import gravalign as ga
    >>> exp = ga.Experiment.paper()
    >>> dm = ga.discrete_model(exp)
    >>> run = ga.covariance_run(dm, ga.Prior().covariance(exp, dm.state_names), 180)
    >>> run.sigma.shape
    (181, 18)
    """
    sch = as_schedule(model)
    n = sch.n
    P0 = _check_P0(P0, n)
    steps = check_count("steps", steps, minimum=1)
    on_failure = check_choice("on_failure", on_failure, ("raise", "stop"))
    for name, flag in (("keep", keep), ("health", health)):
        if not isinstance(flag, (bool, np.bool_)):
            raise ValueError(f"{name} must be True or False, got {flag!r}")
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be callable or None, got {progress!r}")
    if not isinstance(form, str):
        raise ValueError(f"form must be one of {FORMS} (or mpNN), got {form!r}")
    if form.startswith("mp"):
        from gravalign.kalman_arb import arb_run, parse_mp_form
        parse_mp_form(form)
        check_budget(f"steps = {steps} with form {form!r}", *estimate_run(n, sch.models[0].H.shape[0], steps,
                                                                           form, False), "ask for fewer steps")
        return arb_run(sch, P0, steps, form, progress, on_failure=on_failure)
    form = check_choice("form", form, ("conventional", "joseph", "sqrt"), also="or mpNN")
    check_budget(f"steps = {steps} with form {form!r}" + (" and keep=True" if keep else ""),
                 *estimate_run(n, sch.models[0].H.shape[0], steps, form, keep), "ask for fewer steps")
    segs, sch = float_segments(sch)
    seq = sch.segments(steps)
    sig = np.empty((steps + 1, n))
    sig[0] = np.sqrt(np.diag(P0))
    gains, Ppri, Ppost = [], [], []
    bad = [0, 0]
    tick = max(1, steps // 10)
    failed = None
    if form == "sqrt":
        S = _qr_r(psd_factor(P0).T).T
        pre = []                                   # measurement pre-array of each segment
        for g in segs:
            m, r = g.H.shape[0], g.Rh.shape[1]
            A = np.zeros((m + n, r + n))
            A[:m, :r] = g.Rh
            pre.append(A)
        for k in range(1, steps + 1):
            g, A = segs[seq[k - 1]], pre[seq[k - 1]]
            m, r = g.H.shape[0], g.Rh.shape[1]
            # time update: S- S-^T = Phi S S^T Phi^T + Qd
            S = _qr_r(np.hstack([g.Phi @ S, g.Lq]).T).T
            if keep:
                Ppri.append(S @ S.T)
            # measurement update, array form:  [[Rh, H S], [0, S]] Theta = [[Se, 0], [Kb, S+]]
            A[:m, r:] = g.H @ S
            A[m:, r:] = S
            L = _qr_r(A.T).T
            Se, Kb, S = L[:m, :m], L[m:, :m], L[m:, m:]
            rc = innovation_rcond(Se @ Se.T)
            if not rc > S_RCOND_MIN:
                if on_failure == "raise":
                    raise FilterBreakdown(_singular_S_message(form, k, sch.h, rc))
                failed = k
                sig[k:] = np.nan
                break
            if keep:
                gains.append(_sqrt_gain(Se, Kb))
                Ppost.append(S @ S.T)
            sig[k] = np.sqrt(np.sum(S * S, axis=1))
            if health:
                bad = [b + f for b, f in zip(bad, _health(S @ S.T))]
            if progress and (k % tick == 0 or k == steps):
                progress(k, steps)
    else:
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
                rc = innovation_rcond(Sinn)
                if not rc > S_RCOND_MIN:
                    if on_failure == "raise":
                        raise FilterBreakdown(_singular_S_message(form, k, sch.h, rc))
                    raise np.linalg.LinAlgError
                K = np.linalg.solve(Sinn, g.H @ P).T
            except np.linalg.LinAlgError:
                if on_failure == "raise":
                    raise FilterBreakdown(f"{form} form: innovation covariance not positive definite at "
                                          f"cycle {k} (t = {k * sch.h:g} s); use form='sqrt' or 'mp50'") from None
                failed = k
                sig[k:] = np.nan
                break
            if form == "conventional":
                P = (I - K @ g.H) @ P
            else:
                A = I - K @ g.H
                P = A @ P @ A.T + K @ g.R @ K.T
            if keep:
                gains.append(K)
                Ppost.append(P.copy())
            if health:
                bad = [b + f for b, f in zip(bad, _health(P))]
            sig[k] = np.sqrt(np.abs(np.diag(P)))
            if progress and (k % tick == 0 or k == steps):
                progress(k, steps)
    return FilterRun(t=sch.h * np.arange(steps + 1), sigma=sig, state_names=sch.state_names, form=form,
                     gains=tuple(gains), P_prior=tuple(Ppri), P_post=tuple(Ppost), failed_at=failed,
                     asym_steps=int(bad[0]), indef_steps=int(bad[1]))


def filter_data(model: AnyModel, run: FilterRun, J) -> np.ndarray:
    """Apply the stored gains of a covariance run to residuals.

    Parameters
    ----------
    model : DiscreteModel or ModelSchedule
        The model of ``run``.
    run : FilterRun
        Made with ``keep=True``.
    J : (runs, K+1, m) or (K+1, m) array
        Residuals J^q, J^p (m, m/s); J[..., 0] is not used (the filter starts from the prior).

    Returns
    -------
    (..., K+1, n) array
        Estimates x_hat, same leading shape; x_hat[..., 0] = 0 (prior mean).
    """
    if not isinstance(run, FilterRun):
        raise ValueError(f"run must be a FilterRun (covariance_run(..., keep=True)), got {type(run).__name__}")
    try:
        J = np.asarray(J, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("residuals J must be an array of real numbers") from None
    if not np.all(np.isfinite(J)):
        raise ValueError("residuals J must be finite (NaN or inf found)")
    single = J.ndim == 2
    if single:
        J = J[None]
    K = len(run.gains)
    if K == 0:
        raise ValueError("the covariance run has no stored gains: call covariance_run(..., keep=True)")
    segs, sch = float_segments(model)
    m = segs[0].H.shape[0]
    if J.ndim != 3 or J.shape[1] < K + 1 or J.shape[2] != m:
        raise ValueError(f"J must have shape (runs, >= {K + 1}, {m}), got {J.shape}")
    seq = sch.segments(K)
    xh = np.zeros((J.shape[0], K + 1, sch.n))
    for k in range(1, K + 1):
        g = segs[seq[k - 1]]
        xp = xh[:, k - 1] @ g.Phi.T
        xh[:, k] = xp + (J[:, k] - xp @ g.H.T) @ run.gains[k - 1].T
    return xh[0] if single else xh
