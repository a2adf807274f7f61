"""Naive reference implementations: slow, direct, independent of the fast algorithms.

The tests check the fast code against them (a different algorithm is an independent means)
and the benchmarks (``bench/``) time them as the baseline of their ratios.

* :func:`direct_svd_lg_mu` -- lg mu(N) of eq. (7) from one mpmath SVD of the whole stacked
  operator (Fig. 1 without the block update);
* :func:`mpmath_joseph_filter` -- the Joseph-form covariance recursion of eq. (8) in mpmath
  matrices (the 50-digit reference without Arb).
"""
from __future__ import annotations

import mpmath

from gravalign.discretisation import discretise
from gravalign.model import continuous_model
from gravalign.precision import to_mp_matrix
from gravalign.prior import Prior

__all__ = ["direct_svd_lg_mu", "mpmath_joseph_filter"]


def direct_svd_lg_mu(exp, N: int, h: float, dps: int, normalised: bool = False) -> float:
    """lg mu of the stack [H; H Phi; ...; H Phi^N] (6(N+1) x n) by one mpmath SVD at dps + 10 digits.

    ``normalised`` scales every column to unit length first (curve 2 of Fig. 1).
    """
    m = continuous_model(exp, dps + 10)
    d = discretise(m, h)
    with mpmath.workdps(dps + 10):
        Phi, H = to_mp_matrix(d.Phi), to_mp_matrix(d.H)
        rows, B = [], H
        for _ in range(N + 1):
            rows += [[B[i, j] for j in range(B.cols)] for i in range(B.rows)]
            B = B * Phi
        A = mpmath.matrix(rows)
        if normalised:
            for j in range(A.cols):
                c = mpmath.sqrt(sum(A[i, j] ** 2 for i in range(A.rows)))
                for i in range(A.rows):
                    A[i, j] /= c
        s = sorted(mpmath.svd_r(A, compute_uv=False))
        return float(mpmath.log10(s[-1] / s[0]))


def mpmath_joseph_filter(exp, steps: int, dps: int = 50, prior: Prior | None = None):
    """P+ after ``steps`` Joseph-form cycles of eq. (8) in mpmath matrices at ``dps`` digits."""
    m = continuous_model(exp, dps)
    d = discretise(m, exp.h)
    with mpmath.workdps(dps):
        Phi, Qd, H, R = (to_mp_matrix(a) for a in (d.Phi, d.Qd, d.H, d.R))
        P = to_mp_matrix((prior or Prior()).covariance(exp, m.state_names))
        I = mpmath.eye(m.n)
        for _ in range(steps):
            P = Phi * P * Phi.T + Qd
            K = P * H.T * mpmath.inverse(H * P * H.T + R)
            A = I - K * H
            P = A * P * A.T + K * R * K.T
    return P
