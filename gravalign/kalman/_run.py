"""Kalman filtering of eq. (8), in several numerical forms behind one interface.

Forms
-----
``conventional``  P+ = (I - K H) P-                       (float64)
``joseph``        P+ = (I - K H) P- (I - K H)^T + K R K^T  (float64)
``sqrt``          square-root covariance filter, QR array form (float64)
``mp50`` / ``mpNN``  Joseph form in Arb ball arithmetic at 50 (NN) digits: the reference

Every form takes a :class:`~gravalign.DiscreteModel` (constant model) or a
:class:`~gravalign.ModelSchedule` (a periodic sequence of models, e.g. an IMU
turned from dwell to dwell).  The mp forms rebuild each model from its own definition at
their precision (:meth:`~gravalign.DiscreteModel.at_precision`).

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
:func:`filter_data` applies them to residuals and :func:`~gravalign.kalman.monte_carlo` to any
number of seeded realisations at once.

Parts: the forms' table in ``_forms`` (each form one module: ``_sqrt``, ``_covariance``, ``_arb``),
the float64 building blocks (factors, QR, gain, the test of S, :class:`FilterBreakdown`) in
``_linalg``, the result in ``_result``; the time and memory estimate is the form's own (its row's
``cost``, :func:`~gravalign.kalman.estimate_run`), checked by :func:`gravalign.budget.check_budget`.
"""

from __future__ import annotations

import numpy as np

from gravalign._discretisation import AnyModel, as_schedule, discrete_model
from gravalign._params import Experiment
from gravalign._prior import Prior
from gravalign.budget import check_budget, register_probe
from gravalign.kalman._forms import estimate_run, parse_form
from gravalign.kalman._linalg import _check_P0, float_segments
from gravalign.kalman._result import FilterRun
from gravalign.validation import check_choice, check_count, check_real_array


def covariance_run(
    model: AnyModel,
    P0,
    steps: int,
    form: str = "sqrt",
    keep: bool = False,
    health: bool = False,
    on_failure: str = "raise",
    progress=None,
) -> FilterRun:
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
        A name of :data:`~gravalign.kalman.FORMS` (``sqrt``, ``joseph``, ``conventional``), or ``mpNN``
        for the Arb reference at NN digits.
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
    >>> run = ga.kalman.covariance_run(dm, ga.Prior().covariance(exp, dm.state_names), 180)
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
    row, digits = parse_form(form)
    check_budget(
        f"steps = {steps} with form {form!r}" + (" and keep=True" if keep and row.float64 else ""),
        *estimate_run(n, sch.models[0].H.shape[0], steps, form, keep and row.float64),
        "ask for fewer steps",
    )
    if not row.float64:
        return row.run(sch, P0, steps, form, progress, on_failure=on_failure)
    segs, sch = float_segments(sch)
    seq = sch.segments(steps)
    return row.run(sch, segs, seq, P0, steps, keep, health, on_failure, progress)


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
    J = check_real_array("J", J)
    single = J.ndim == 2
    if single:
        J = J[None]
    K = len(run.gains)
    if K == 0:
        raise ValueError("the covariance run has no stored gains: call covariance_run(..., keep=True)")
    segs, sch = float_segments(model)
    m = segs[0].H.shape[0]
    if tuple(run.state_names) != tuple(sch.state_names) or run.gains[0].shape != (sch.n, m):
        raise ValueError(
            f"model and run do not match: the model has {sch.n} states and {m} residuals, the run "
            f"{len(run.state_names)} states and gains of shape {run.gains[0].shape} (a run of "
            "another model?)"
        )
    if J.ndim != 3 or J.shape[1] != K + 1 or J.shape[2] != m:
        raise ValueError(
            f"J must have shape ({K + 1}, {m}) or (runs, {K + 1}, {m}) (K + 1 = {K + 1} epochs of the "
            f"run, {m} residuals), got {J.shape[1:] if single else J.shape}"
        )
    seq = sch.segments(K)
    xh = np.zeros((J.shape[0], K + 1, sch.n))
    for k in range(1, K + 1):
        g = segs[seq[k - 1]]
        xp = xh[:, k - 1] @ g.Phi.T
        xh[:, k] = xp + (J[:, k] - xp @ g.H.T) @ run.gains[k - 1].T
    return xh[0] if single else xh


def _filter_probe(form: str, steps: int, keep: bool, progress) -> None:
    """The short real run that calibrates the forms' costs (:func:`gravalign.budget.step_calibration`):
    the paper's 18-state model.
    """
    exp = Experiment.paper()
    dm = discrete_model(exp)
    covariance_run(dm, Prior().covariance(exp, dm.state_names), steps, form=form, keep=keep, progress=progress)


register_probe("filter", _filter_probe)
