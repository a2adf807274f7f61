"""Kalman filtering of eq. (8), in several numerical forms behind one interface.

Forms
-----
``conventional``  P+ = (I - K H) P-                      (float64)
``joseph``        P+ = (I - K H) P- (I - K H)^T + K R K^T (float64)
``sqrt``          square-root covariance filter, QR array form (float64)
``mp50`` / ``mpNN``  Joseph form in Arb ball arithmetic at 50 (NN) digits: the reference

Singular measurement noise.  eps^p = +-Omega eps^q: R = E Sq E^T has rank 3 of 6.  The
innovation covariance S = H P- H^T + R stays positive definite while P- is, so the gain is
well defined; three combinations of the residuals are *noise-free* and each update makes
P+ exactly singular in three directions (rank n - 3).  The square-root form uses the
rectangular factor R^(1/2) = E diag(sigma_q) (6 x 3) in its pre-array, never a Cholesky
factor of the singular R, and carries a rank-(n-3) factor of P+ exactly.

The gains do not depend on the data: :func:`covariance_run` computes them once and
:func:`monte_carlo` runs any number of seeded realisations as one vectorised batch.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import flint
import numpy as np
from scipy.linalg import solve_triangular
from scipy.linalg.lapack import dgeqrf

from .arb import arb_context, arb_to_mpf, to_arb_mat
from .discretisation import DiscreteModel, discretise
from .model import continuous_model
from .params import Experiment, check_nonnegative, check_positive
from .precision import to_float

__all__ = ["FORMS", "FilterBreakdown", "Prior", "setup", "FilterRun", "covariance_run", "monte_carlo", "filter_data",
           "simulate_linear", "rts_smoother"]

FORMS = ("conventional", "joseph", "sqrt", "mp50")


@dataclass(frozen=True)
class Prior:
    """Initial standard deviations of the state groups (the paper gives none).

    Defaults: dq = 10 m, dp = 0.1 m/s, beta = 1e-3 rad, g = 1e-3 m/s^2 (the anomaly size in
    the paper's motivation); v, f = None means their stationary sigma of eq. (6).
    """

    dq: float = 10.0
    dp: float = 0.1
    beta: float = 1e-3
    g: float = 1e-3
    v: float | None = None
    f: float | None = None

    def __post_init__(self) -> None:
        for k in ("dq", "dp", "beta", "g", "v", "f"):
            val = getattr(self, k)
            if val is not None:
                object.__setattr__(self, k, check_nonnegative(f"sigma0[{k}]", val))

    @classmethod
    def parse(cls, spec: str) -> "Prior":
        """``"dq=10,dp=0.1,beta=1e-3,g=1e-3,v=5e-9,f=1e-6"`` -> Prior."""
        kw = {}
        for part in filter(None, (p.strip() for p in spec.split(","))):
            if "=" not in part:
                raise ValueError(f"sigma0 entries must be name=value, got {part!r}")
            k, v = part.split("=", 1)
            if k not in ("dq", "dp", "beta", "g", "v", "f"):
                raise ValueError(f"sigma0 names must be among dq, dp, beta, g, v, f; got {k!r}")
            kw[k] = float(v)
        return cls(**kw)

    def covariance(self, exp: Experiment, names) -> np.ndarray:
        s = exp.sensors
        out = []
        for nm in names:
            grp, i = nm.rstrip("123"), int(nm[-1]) - 1
            val = getattr(self, grp)
            if val is None:
                val = s.sig_v[i] if grp == "v" else s.sig_f[i]
            out.append(val ** 2)
        return np.diag(out)


@dataclass
class FilterRun:
    """Result of a covariance run: times, sigmas, and (for float64 forms) the gains."""

    t: np.ndarray                 # (K+1,) s
    sigma: np.ndarray             # (K+1, n) standard deviations, SI
    state_names: tuple
    form: str
    gains: list = field(default_factory=list)      # K_k, k = 1..K (float64)
    P_prior: list = field(default_factory=list)    # P-(k) if kept (for the smoother)
    P_post: list = field(default_factory=list)
    failed_at: int | None = None  # cycle at which the form broke down (singular S), if it did
    asym_steps: int = 0           # steps where P lost symmetry beyond 1e-12 (relative)
    indef_steps: int = 0          # steps where the scaled P had an eigenvalue < -1e-12

    def at_hours(self, hours) -> np.ndarray:
        idx = [int(np.argmin(np.abs(self.t - 3600.0 * h))) for h in hours]
        return self.sigma[idx]


def _check_P0(P0, n):
    P0 = np.asarray(P0, dtype=float)
    if P0.shape != (n, n):
        raise ValueError(f"P0 must have shape ({n}, {n}), got {P0.shape}")
    if not np.all(np.isfinite(P0)):
        raise ValueError("P0 must be finite")
    if not np.allclose(P0, P0.T, rtol=1e-12, atol=0):
        raise ValueError("P0 must be symmetric")
    if np.any(np.diag(P0) < 0):
        raise ValueError("P0 must be positive semidefinite (negative diagonal)")
    d = np.sqrt(np.diag(P0))
    s = np.where(d > 0, d, 1.0)
    if np.linalg.eigvalsh(P0 / np.outer(s, s)).min() < -1e-12:
        raise ValueError("P0 must be positive semidefinite")
    return P0


def _psd_factor(Q):
    """A factor L with L L^T = Q for symmetric PSD Q (eigen-decomposition, tiny negatives clipped)."""
    d = np.sqrt(np.where(np.diag(Q) > 0, np.diag(Q), 1.0))
    w, V = np.linalg.eigh(Q / np.outer(d, d))
    keep = w > 1e-15 * w.max()
    return (d[:, None] * V[:, keep]) * np.sqrt(w[keep])


def _qr_r(X: np.ndarray) -> np.ndarray:
    """R factor of X = Q R (Householder, LAPACK dgeqrf), shape (min(m, n), n)."""
    qr, _tau, _work, info = dgeqrf(X)
    if info != 0:
        raise FilterBreakdown(f"QR factorisation failed (LAPACK info {info})")
    return np.triu(qr[: min(X.shape)])


def _health(P, run):
    d = np.sqrt(np.abs(np.diag(P)))
    s = np.where(d > 0, d, 1.0)
    Ps = P / np.outer(s, s)
    if np.abs(Ps - Ps.T).max() > 1e-12:
        run.asym_steps += 1
    if np.linalg.eigvalsh((Ps + Ps.T) / 2).min() < -1e-12:
        run.indef_steps += 1


class FilterBreakdown(ArithmeticError):
    """A float64 form lost positive definiteness of S = H P H^T + R (cannot continue)."""


def covariance_run(dm: DiscreteModel, P0, steps: int, form: str = "sqrt", keep: bool = False,
                   health: bool = False, on_failure: str = "raise") -> FilterRun:
    """Run the covariance (and gain) recursion of eq. (8) for ``steps`` cycles.

    Parameters
    ----------
    dm : DiscreteModel          -- float64 (for mp forms the model is rebuilt at that precision)
    P0 : (n, n) array           -- prior covariance, SI
    steps : int                 -- number of measurement cycles K (t_K = K h)
    form : str                  -- one of FORMS (``mpNN`` for NN digits)
    keep : bool                 -- keep gains and P-/P+ (needed by data runs and the smoother)
    health : bool               -- count steps with asymmetric / indefinite P (float64 forms)
    on_failure : str            -- "raise" (FilterBreakdown) or "stop": sigmas after the failing
                                   cycle are NaN and ``run.failed_at`` says where (precision study)
    """
    n = dm.n
    P0 = _check_P0(P0, n)
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    t = dm.h * np.arange(steps + 1)
    if form.startswith("mp"):
        return _mp_run(dm, P0, steps, form)
    if form not in ("conventional", "joseph", "sqrt"):
        raise ValueError(f"form must be one of {FORMS} (or mpNN), got {form!r}")
    Phi, Qd, H, R = (to_float(a) for a in (dm.Phi, dm.Qd, dm.H, dm.R))
    # rectangular factor of the singular R: R = Rh Rh^T with Rh of rank 3 (m x 3)
    Rh = _psd_factor(R)
    Lq = _psd_factor(Qd)
    sig = np.empty((steps + 1, n))
    sig[0] = np.sqrt(np.diag(P0))
    run = FilterRun(t=t, sigma=sig, state_names=dm.state_names, form=form)
    I = np.eye(n)
    m = H.shape[0]
    if form == "sqrt":
        S = _psd_factor(P0)
        r = Rh.shape[1]
        A = np.zeros((m + n, r + n))          # measurement pre-array [[Rh, H S], [0, S]]
        A[:m, :r] = Rh
        for k in range(1, steps + 1):
            # time update: S- S-^T = Phi S S^T Phi^T + Qd
            S = _qr_r(np.hstack([Phi @ S, Lq]).T).T
            if keep:
                run.P_prior.append(S @ S.T)
            # measurement update, array form:  [[Rh, H S], [0, S]] Theta = [[Se, 0], [Kb, S+]]
            A[:m, r:] = H @ S
            A[m:, r:] = S
            L = _qr_r(A.T).T
            Se, Kb, S = L[:m, :m], L[m:, :m], L[m:, m:]
            if keep:
                # K = Kb Se^-1 (Se lower triangular)
                run.gains.append(solve_triangular(Se.T, Kb.T, lower=False, check_finite=False).T)
                run.P_post.append(S @ S.T)
            sig[k] = np.sqrt(np.sum(S * S, axis=1))
            if health:
                _health(S @ S.T, run)
        return run
    P = P0.copy()
    for k in range(1, steps + 1):
        P = Phi @ P @ Phi.T + Qd
        if keep:
            run.P_prior.append(P.copy())
        Sinn = H @ P @ H.T + R
        try:
            np.linalg.cholesky((Sinn + Sinn.T) / 2)
            K = np.linalg.solve(Sinn, H @ P).T
        except np.linalg.LinAlgError:
            if on_failure == "raise":
                raise FilterBreakdown(f"{form} form: innovation covariance not positive definite at "
                                      f"cycle {k} (t = {k * dm.h:g} s); use form='sqrt' or 'mp50'") from None
            run.failed_at = k
            sig[k:] = np.nan
            return run
        if form == "conventional":
            P = (I - K @ H) @ P
        else:
            A = I - K @ H
            P = A @ P @ A.T + K @ R @ K.T
        if keep:
            run.gains.append(K)
            run.P_post.append(P.copy())
        if health:
            _health(P, run)
        sig[k] = np.sqrt(np.abs(np.diag(P)))
    return run


def _mp_run(dm: DiscreteModel, P0, steps, form):
    digits = int(form[2:]) if len(form) > 2 else 50
    cm = dm.model
    # rebuild Phi, Qd, H, R at the reference precision from the same model definition
    m = continuous_model(_exp_of(dm), digits, variant=cm.variant, dims=cm.dims)
    d = discretise(m, dm.h)
    n = dm.n
    sig = np.empty((steps + 1, n))
    sig[0] = np.sqrt(np.diag(P0))
    with arb_context(digits):
        Phi, Qd, H, R = (to_arb_mat(a) for a in (d.Phi, d.Qd, d.H, d.R))
        P = to_arb_mat(P0)
        I = flint.arb_mat(n, n)
        for i in range(n):
            I[i, i] = 1
        PhiT, HT = Phi.transpose(), H.transpose()
        for k in range(1, steps + 1):
            P = Phi * P * PhiT + Qd
            S = H * P * HT + R
            K = (S.solve(H * P)).transpose()
            A = I - K * H
            P = A * P * A.transpose() + K * R * K.transpose()
            # collapse the balls to midpoints: a floating-point reference at `digits` digits
            P = P.mid()
            P = (P + P.transpose()) * flint.arb(0.5)
            sig[k] = [math.sqrt(abs(float(arb_to_mpf(P[i, i])))) for i in range(n)]
    return FilterRun(t=dm.h * np.arange(steps + 1), sigma=sig, state_names=dm.state_names, form=form)


_EXP_OF: dict = {}


def _exp_of(dm: DiscreteModel) -> Experiment:
    entry = _EXP_OF.get(id(dm))
    if entry is None or entry[0] is not dm:      # the model is kept, so its id is never reused
        raise ValueError("mp forms need a model made by gravalign.filters.setup()")
    return entry[1]


def setup(exp: Experiment) -> DiscreteModel:
    """float64 discrete model of an experiment, remembered so mp forms can rebuild it exactly."""
    dm = discretise(continuous_model(exp), exp.h)
    _EXP_OF[id(dm)] = (dm, exp)
    return dm


def simulate_linear(dm: DiscreteModel, P0, steps: int, runs: int = 1, seed: int = 0):
    """Truth and residuals from the linear model (8), vectorised over runs.

    Returns ``x`` (runs, K+1, n) and ``J`` (runs, K+1, m) (J[:, 0] is the residual at t=0,
    not used by the filter, which starts from the prior at t=0 and updates at k=1..K).
    """
    rng = np.random.default_rng(seed)
    Phi, Qd, H, E = (to_float(a) for a in (dm.Phi, dm.Qd, dm.H, dm.E))
    R = to_float(dm.R)
    n = dm.n
    L0, Lq, Lr = _psd_factor(P0), _psd_factor(Qd), _psd_factor(R)
    x = np.empty((runs, steps + 1, n))
    x[:, 0] = rng.standard_normal((runs, L0.shape[1])) @ L0.T
    for k in range(1, steps + 1):
        x[:, k] = x[:, k - 1] @ Phi.T + rng.standard_normal((runs, Lq.shape[1])) @ Lq.T
    J = x @ H.T + rng.standard_normal((runs, steps + 1, Lr.shape[1])) @ Lr.T
    return x, J


def filter_data(dm: DiscreteModel, run: FilterRun, J) -> np.ndarray:
    """Apply the stored gains of a covariance run to residuals J, shape (runs, K+1, m) or (K+1, m).

    Returns the estimates x_hat, same leading shape, (..., K+1, n); x_hat[..., 0] = 0 (prior mean).
    """
    J = np.asarray(J, dtype=float)
    if not np.all(np.isfinite(J)):
        raise ValueError("residuals J must be finite (NaN or inf found)")
    single = J.ndim == 2
    if single:
        J = J[None]
    K = len(run.gains)
    if K == 0:
        raise ValueError("the covariance run has no stored gains: call covariance_run(..., keep=True)")
    if J.shape[1] < K + 1 or J.shape[2] != dm.H.shape[0]:
        raise ValueError(f"J must have shape (runs, >= {K + 1}, {dm.H.shape[0]}), got {J.shape}")
    Phi, H = to_float(dm.Phi), to_float(dm.H)
    xh = np.zeros((J.shape[0], K + 1, dm.n))
    for k in range(1, K + 1):
        xp = xh[:, k - 1] @ Phi.T
        xh[:, k] = xp + (J[:, k] - xp @ H.T) @ run.gains[k - 1].T
    return xh[0] if single else xh


def monte_carlo(dm: DiscreteModel, P0, steps: int, runs: int = 500, seed: int = 0, form: str = "sqrt",
                progress=None):
    """Seeded Monte Carlo of eq. (8): truth, residuals and filter for ``runs`` realisations as one
    vectorised batch, with the gains computed once (they do not depend on the data).

    Returns a dict with ``t`` (K+1,), ``sigma`` (K+1, n) filter sigma, ``rms`` (K+1, n) sample
    RMS of the estimation errors over the runs, ``err_last`` (runs, n) the errors at T,
    ``nees`` (runs, K), ``nis`` (runs, K), their degrees of freedom and the FilterRun.
    NEES uses the pseudo-inverse of P+ (rank n - 3 after an update, see the module
    docstring) with n - 3 degrees of freedom; NIS has m.  ``progress(k, K)`` is called every
    10 % of the steps.
    """
    run = covariance_run(dm, P0, steps, form=form, keep=True)
    rng = np.random.default_rng(seed)
    Phi, H, R, Qd = (to_float(a) for a in (dm.Phi, dm.H, dm.R, dm.Qd))
    n = dm.n
    L0, Lq, Lr = _psd_factor(np.asarray(P0, dtype=float)), _psd_factor(Qd), _psd_factor(R)
    x = rng.standard_normal((runs, L0.shape[1])) @ L0.T
    xh = np.zeros((runs, n))
    rms = np.empty((steps + 1, n))
    rms[0] = np.sqrt(np.mean(x ** 2, axis=0))
    nees, nis = np.empty((runs, steps)), np.empty((runs, steps))
    PhiT, HT = Phi.T, H.T
    for k in range(1, steps + 1):
        x = x @ PhiT + rng.standard_normal((runs, Lq.shape[1])) @ Lq.T
        J = x @ HT + rng.standard_normal((runs, Lr.shape[1])) @ Lr.T
        xp = xh @ PhiT
        nu = J - xp @ HT
        xh = xp + nu @ run.gains[k - 1].T
        e = xh - x
        rms[k] = np.sqrt(np.mean(e ** 2, axis=0))
        P = run.P_post[k - 1]
        d = np.sqrt(np.diag(P))
        Pi = np.linalg.pinv(P / np.outer(d, d), rcond=1e-10, hermitian=True) / np.outer(d, d)
        nees[:, k - 1] = np.einsum("ri,ij,rj->r", e, Pi, e)
        S = H @ run.P_prior[k - 1] @ HT + R
        nis[:, k - 1] = np.einsum("ri,ij,rj->r", nu, np.linalg.inv(S), nu)
        if progress and (k % max(1, steps // 10) == 0 or k == steps):
            progress(k, steps)
    return {"t": run.t, "sigma": run.sigma, "rms": rms, "err_last": e, "nees": nees, "nis": nis,
            "run": run, "nees_dof": n - 3, "nis_dof": H.shape[0]}


def rts_smoother(dm: DiscreteModel, run: FilterRun) -> np.ndarray:
    """Fixed-interval Rauch-Tung-Striebel smoothed sigmas, shape (K+1, n) (covariance only)."""
    if not run.P_post:
        raise ValueError("the covariance run must be made with keep=True")
    Phi = to_float(dm.Phi)
    K = len(run.P_post)
    Ps = run.P_post[-1].copy()
    out = np.empty((K + 1, dm.n))
    out[K] = np.sqrt(np.abs(np.diag(Ps)))
    for k in range(K - 1, 0, -1):
        Pf, Pp = run.P_post[k - 1], run.P_prior[k]
        C = np.linalg.lstsq(Pp.T, (Pf @ Phi.T).T, rcond=None)[0].T   # C = Pf Phi^T Pp^-1
        Ps = Pf + C @ (Ps - Pp) @ C.T
        out[k] = np.sqrt(np.abs(np.diag(Ps)))
    out[0] = run.sigma[0]
    return out


def _cfg(p):
    p.add_argument("--h", type=float, default=20.0, help="step h, s")
    p.add_argument("--hours", type=float, default=24.0, help="horizon T, hours")
    p.add_argument("--form", default="sqrt", help="sqrt | joseph | conventional | mp50")
    p.add_argument("--sigma0", default="", help="prior sigmas, e.g. dq=10,dp=0.1,beta=1e-3,g=1e-3")
    p.add_argument("--every", type=int, default=0, help="output every n-th step (default: ~200 rows)")


def _register():
    from .cli import experiment_from_args, subcommand

    @subcommand("filter", _cfg)
    def _filter(args):
        hours = check_positive("hours", args.hours)
        exp = experiment_from_args(args, h=args.h)
        steps = int(round(hours * 3600.0 / exp.h))
        if steps < 1:
            raise ValueError(f"hours must cover at least one step h = {exp.h} s")
        dm = setup(exp)
        prior = Prior.parse(args.sigma0) if args.sigma0 else Prior()
        run = covariance_run(dm, prior.covariance(exp, dm.state_names), steps, form=args.form)
        every = args.every or max(1, steps // 200)
        idx = list(range(0, steps + 1, every))
        if idx[-1] != steps:
            idx.append(steps)
        return {"t": run.t[idx].tolist(), "state_names": list(dm.state_names),
                "sigma": run.sigma[idx].tolist(), "form": args.form, "variant": exp.variant}


_register()
