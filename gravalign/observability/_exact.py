"""Observability in exact rational arithmetic: the proofs behind :mod:`gravalign.observability`.

:func:`exact_rank` forms the Krylov matrix [H; HF; ...; HF^(n-1)] of the model built with
:class:`~gravalign.ExactPrecision` and computes its rank and null space exactly (python-flint's
rational matrices; sympy where an entry is not rational);
:func:`latitude_minor` recovers a maximal minor as an exact function of the latitude, which
proves where (everywhere but the poles) the rank holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gravalign._frames import state_names
from gravalign._model import continuous_model
from gravalign._params import Experiment
from gravalign._precision import ExactPrecision


@dataclass(frozen=True)
class ExactRank:
    """Rank and null space of the observability operator in exact rational arithmetic.

    Attributes
    ----------
    rank, n : int
    null_space : list of dict
        A basis of the unobservable subspace, {state: coefficient as an exact rational string}.
    """

    rank: int
    n: int
    null_space: list

    def as_dict(self) -> dict:
        """rank, n and null space by name."""
        return {"rank": self.rank, "n": self.n, "null_space": self.null_space}


def exact_rank(exp: Experiment) -> ExactRank:
    """Rank and null space of the observability operator in exact rational arithmetic.

    An independent proof of what :func:`observability` estimates: the model is built by the
    same definition with :class:`~gravalign.ExactPrecision` (every parameter an exact
    rational; the latitude must have a rational cosine and sine, e.g. 0, +-90 or
    :func:`~gravalign.pythagorean_latitude`), the Krylov matrix [H; HF; ...; HF^(n-1)]
    is formed exactly and sympy computes its rank and a basis of its null space.

    Parameters
    ----------
    exp : Experiment
        Its latitude must have a rational cosine and sine.

    Returns
    -------
    ExactRank
    """
    O, _, m = _exact_krylov(exp)
    Q = _fmpq_mat(O)
    if Q is None:  # an entry that is not rational: sympy's own elimination
        null = [[v[i] for i in range(m.n)] for v in O.nullspace()]
    else:
        null = _rref_null_space(Q)
    out = [{m.state_names[i]: str(v[i]) for i in range(m.n) if v[i] != 0} for v in null]
    return ExactRank(rank=m.n - len(null), n=m.n, null_space=out)


def _fmpq_mat(M):
    """A sympy matrix of rationals as python-flint's exact ``fmpq_mat``; None when an entry is
    not a rational number.
    """
    import flint
    import sympy as sp

    vals = []
    for v in M:
        if not isinstance(v, sp.Rational):
            return None
        vals.append(flint.fmpq(int(v.p), int(v.q)))
    return flint.fmpq_mat(M.rows, M.cols, vals)


def _rref_null_space(Q) -> list:
    """A basis of the null space of an ``fmpq_mat`` from its reduced row echelon form, built as
    sympy's ``Matrix.nullspace`` builds it (one vector per free column, in column order, that
    column 1 and the pivot columns -RREF[row, free]): the RREF is unique, so the basis is the
    same; entries as sympy Rationals.
    """
    import sympy as sp

    R, rank = Q.rref()
    n = Q.ncols()
    pivots = [next(j for j in range(n) if R[i, j] != 0) for i in range(rank)]
    basis = []
    for free in (j for j in range(n) if j not in pivots):
        vec = [sp.Integer(0)] * n
        vec[free] = sp.Integer(1)
        for row, col in enumerate(pivots):
            x = R[row, free]
            vec[col] = -sp.Rational(int(x.p), int(x.q))
        basis.append(vec)
    return basis


def _exact_krylov(exp: Experiment, t=None):
    """Exact Krylov matrix [H; HF; ...; HF^(n-1)] (sympy), the number of residuals, the model.

    ``t`` replaces the latitude by cos = (1-t^2)/(1+t^2), sin = 2t/(1+t^2) (t = tan(phi/2)).
    """
    import sympy as sp

    m = continuous_model(exp, ExactPrecision(t))
    F, H = sp.Matrix(m.F.tolist()), sp.Matrix(m.H.tolist())
    blocks, B = [], H
    for _ in range(m.n):
        blocks.append(B)
        B = B * F
    return sp.Matrix.vstack(*blocks), H.rows, m


def _exact_det(M):
    """det of a square sympy matrix of rationals, exactly, by python-flint (sympy's Bareiss on
    these 16 x 16 rational minors was most of what remained of the minor's time).
    """
    import flint
    import sympy as sp

    entries = [sp.Rational(v) for v in M]
    d = flint.fmpq_mat(M.rows, M.cols, [flint.fmpq(int(v.p), int(v.q)) for v in entries]).det()
    return sp.Rational(int(d.p), int(d.q))


def _rank(rows) -> int:
    """Exact rank of a list of rows of rationals (0 for no rows), by python-flint."""
    import sympy as sp

    if not rows:
        return 0
    return _fmpq_mat(sp.Matrix(rows)).rank()


def _interpolate_exactly(pts) -> list:
    """Coefficients c_0..c_{n-1} (sympy Rationals, ascending powers) of the polynomial of degree
    < n through n rational points (x, y): the Vandermonde system solved exactly in python-flint's
    rational matrices (sympy's symbolic Lagrange form, expanded, took ~27 s a minor; the
    polynomial is unique, so the coefficients are the same).
    """
    import flint
    import sympy as sp

    def q(v):
        v = sp.Rational(v)
        return flint.fmpq(int(v.p), int(v.q))

    xs, ys = [q(x) for x, _ in pts], [q(y) for _, y in pts]
    n = len(pts)
    V = flint.fmpq_mat(n, n, [x**j for x in xs for j in range(n)])
    c = V.solve(flint.fmpq_mat(n, 1, ys))
    return [sp.Rational(int(c[j, 0].p), int(c[j, 0].q)) for j in range(n)]


def latitude_minor(exp: Experiment) -> dict:
    """A maximal non-zero minor of the exact observability matrix as a function of latitude.

    With t = tan(phi/2), every entry of the block H F^k is a polynomial of degree <= 2k over
    (1 + t^2)^k, so for a minor made of rows from blocks k_1..k_r the product
    det(t) (1 + t^2)^(sum k_i) is a polynomial of degree <= 2 sum k_i.  It is recovered exactly
    by interpolation through that many + 1 rational points (each an exact rational
    determinant) and factored by sympy.  Rows and columns are chosen greedily at t = 1/3 to
    give the generic rank r.  A minor equal to K cos^m(phi) proves: rank r wherever
    cos(phi) != 0, i.e. everywhere except at the geographic poles.

    Where the minor vanishes (``zeros_deg``, the real zeros in [-90, 90]) the rank may still be
    r through another minor: :func:`exact_rank` settles those latitudes when they have a
    rational cosine and sine (0 and +-90 deg in every case of this model).

    Returns ``{"rank": r, "rows": [...], "cols": [state names], "factors": [(str, multiplicity)],
    "trig": {"sin_power", "cos_power", "constant"} or None, "zeros_deg": [...]}``; ``trig`` is
    set when the minor is exactly K sin^a(phi) cos^m(phi).  The latitude of ``exp`` is not used.

    Parameters
    ----------
    exp : Experiment
        Variant, dims, sensors (the latitude is the variable).

    Returns
    -------
    dict
        As above.
    """
    import sympy as sp

    t = sp.Symbol("t")
    # every entry is rational at a rational t: ranks and determinants in python-flint's exact
    # rational matrices (sympy's rank of each greedy trial was most of the minor's time)
    O0, nrow, _ = _exact_krylov(exp, sp.Rational(1, 3))
    rows_q = [[x for x in O0.row(i)] for i in range(O0.rows)]
    r = _rank(rows_q)
    rows, cur = [], []
    for i in range(O0.rows):
        if _rank(cur + [rows_q[i]]) > len(cur):
            rows.append(i)
            cur = cur + [rows_q[i]]
        if len(rows) == r:
            break
    cols, curc = [], []
    for j in range(O0.cols):
        trial = curc + [[row[j] for row in cur]]
        if _rank(trial) > len(curc):
            cols.append(j)
            curc = trial
        if len(cols) == r:
            break
    ksum = sum(i // nrow for i in rows)
    deg = 2 * ksum
    pts = []
    for j in range(deg + 1):
        tv = sp.Rational(j + 1, 2 * deg + 7)
        Oj = _exact_krylov(exp, tv)[0]
        pts.append((tv, _exact_det(Oj.extract(rows, cols)) * (1 + tv**2) ** ksum))
    poly = sp.Poly(list(reversed(_interpolate_exactly(pts))), t, domain="QQ")
    const, facs = sp.factor_list(poly.as_expr())
    factors = [(str(f), int(e)) for f, e in facs]
    # t = tan(phi/2): cos = (1 - t^2)/(1 + t^2), sin = 2t/(1 + t^2).  If the polynomial is
    # K' t^a (t - 1)^m (t + 1)^m (t^2 + 1)^b, the minor is K sin^a cos^m (a monomial in trig).
    mult = {str(f): e for f, e in facs}
    a, m_ = mult.get("t", 0), mult.get("t - 1", 0)
    trig = None
    if (
        set(mult) <= {"t", "t - 1", "t + 1", "t**2 + 1"}
        and mult.get("t + 1", 0) == m_
        and mult.get("t**2 + 1", 0) == ksum - m_ - a
    ):
        K = const * (-1) ** m_ / sp.Integer(2) ** a
        trig = {"sin_power": int(a), "cos_power": int(m_), "constant": f"{float(K):.6e}"}
    zeros = set()
    for f, _ in facs:
        for root in sp.Poly(f, t).real_roots():
            if -1 <= root <= 1:
                zeros.add(round(2 * math.degrees(math.atan(float(root))), 9))
    return {
        "rank": int(r),
        "rows": rows,
        "cols": [state_names(exp.dims)[j] for j in cols],
        "factors": factors,
        "trig": trig,
        "zeros_deg": sorted(zeros),
    }
