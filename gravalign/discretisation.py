"""Discretisation over one step h: Phi = expm(F h) and Qd by Van Loan's method.

The discrete model of eqs. (7)-(8): ``x(k+1) = Phi x(k) + w(k)``, ``cov w = Qd``,
``Qd = integral_0^h expm(F s) Qc expm(F s)^T ds``.

Van Loan (1978): with ``C = [[-F, Qc], [0, F^T]] h``, ``expm(C) = [[., Phi^-1 Qd], [0, Phi^T]]``.

float64 uses :func:`scipy.linalg.expm`.  Arbitrary precision uses Arb's rigorous matrix
exponential (python-flint) at the model's digits and returns mpmath numbers, so the
same model definition (:func:`gravalign.model.continuous_model`) serves both.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .arb import arb_context, arb_mat_mid, to_arb_mat
from .model import ContinuousModel
from .params import check_positive
from .precision import Precision

__all__ = ["DiscreteModel", "discretise", "expm"]


@dataclass(frozen=True)
class DiscreteModel:
    """Eq. (8): x(k+1) = Phi x(k) + w(k), J(k+1) = H x(k+1) + eps(k+1).

    Attributes
    ----------
    Phi : (n, n) -- fundamental matrix over one step, Phi(t_k) = Phi^k (eq. (7))
    Qd : (n, n)  -- covariance of the integrated disturbance (non-zero in v, f rows only
                    before the coupling spreads it; eq. (7))
    H, R, E : as in :class:`~gravalign.model.ContinuousModel`
    h : float, s
    model : ContinuousModel
    """

    Phi: np.ndarray
    Qd: np.ndarray
    H: np.ndarray
    R: np.ndarray
    E: np.ndarray
    h: float
    model: ContinuousModel

    @property
    def n(self) -> int:
        return self.Phi.shape[0]

    @property
    def state_names(self):
        return self.model.state_names

    @property
    def precision(self) -> Precision:
        return self.model.precision


def expm(A: np.ndarray, precision: Precision) -> np.ndarray:
    """Matrix exponential in the given precision (float64: scipy; else Arb midpoints)."""
    if precision.is_float:
        return scipy.linalg.expm(np.asarray(A, dtype=float))
    with arb_context(precision.dps):
        return arb_mat_mid(to_arb_mat(A).exp())


def discretise(model: ContinuousModel, h: float) -> DiscreteModel:
    """Phi and Qd over a step ``h`` (s, > 0) by Van Loan's method, in the model's precision."""
    h = check_positive("h", h)
    prec = model.precision
    n = model.n
    with prec.context():
        hh = prec.num(h)
        C = prec.zeros(2 * n, 2 * n)
        C[:n, :n] = -model.F * hh
        C[:n, n:] = model.Qc * hh
        C[n:, n:] = model.F.T * hh
        X = expm(C, prec)
        Phi = np.ascontiguousarray(X[n:, n:].T)
        Qd = Phi @ X[:n, n:]
        Qd = (Qd + Qd.T) / 2
    return DiscreteModel(Phi=Phi, Qd=Qd, H=model.H, R=model.R, E=model.E, h=h, model=model)
