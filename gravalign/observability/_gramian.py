"""Observability of the aided and the turned (time-varying) model, in high precision.

A piecewise-constant model (an indexing schedule, :mod:`gravalign.rotation`) holds
``(F_i, H_i)`` on segment i of duration d.  An initial error x0 leaves no trace in the
noise-free residuals of segment i iff ``K_i Phi_i x0 = 0``, where ``K_i`` is the Krylov
operator [H_i; H_i F_i tau; ...; H_i (F_i tau)^(n-1)/(n-1)!] of the segment
(:func:`gravalign.observability.krylov_operator`) and ``Phi_i = expm(F_(i-1) d) ... expm(F_0 d)``
the transition to its start.  The stacked operator over ``periods`` periods, its Gram matrix
(the observability Gramian of the period up to a positive weighting within segments, with the
same null space), its rank and its null space named in state terms follow
:func:`gravalign.observability.observability`: column normalisation, the Gram formed at
2 dps + 20 digits (Arb), eigenvalues by mpmath, rank at 10^-(dps-5) of the largest.

:func:`exact_aided_rank` proves the rank of a constant aided model in exact rational
arithmetic (the same model definition with :class:`~gravalign.ExactPrecision`).
"""

from __future__ import annotations

from dataclasses import dataclass

import flint
import mpmath
import numpy as np

from gravalign._arb import arb_context, arb_to_mpf, to_arb_mat
from gravalign._discretisation import expm
from gravalign._model import continuous_model
from gravalign._params import Experiment
from gravalign._precision import ExactPrecision, Precision, working_digits
from gravalign.aids import check_aids
from gravalign.budget import ARB_SPEED_FLOOR, arb_speed, check_budget, current_time_limit
from gravalign.observability._exact import ExactRank
from gravalign.rotation import parse_rotation
from gravalign.validation import LOOP_RANGES, check_count, check_digits


@dataclass(frozen=True)
class GramianResult:
    """Rank and unobservable directions of a (possibly time-varying) aided model.

    Attributes
    ----------
    rank, n : int
        Rank of the stacked operator; number of states.
    singular_values : list of float
        Of the column-normalised stacked operator, descending.
    null_space : list of dict
        {state: coefficient} (SI, largest = 1).
    g_estimable : dict
        {"g1": bool, ...}: e_gi orthogonal to the null space.
    state_names : tuple of str
        The (n,) states, aid bias states included.
    rotation : str
        Label of the rotation schedule.
    aids : tuple of str
        Labels of the aids.
    variant : str
        Model variant.
    latitude : float
        deg.
    dps : int
        Decimal digits of the computation.
    periods : int
        Rotation periods stacked.
    """

    rank: int
    n: int
    singular_values: list
    null_space: list
    g_estimable: dict
    state_names: tuple
    rotation: str
    aids: tuple
    variant: str
    latitude: float
    dps: int
    periods: int

    def as_dict(self) -> dict:
        """JSON-ready fields.

        Returns
        -------
        dict
            Every attribute, tuples as lists.
        """
        return {
            "rank": self.rank,
            "n": self.n,
            "singular_values": self.singular_values,
            "null_space": self.null_space,
            "g_estimable": self.g_estimable,
            "state_names": list(self.state_names),
            "rotation": self.rotation,
            "aids": list(self.aids),
            "variant": self.variant,
            "latitude": self.latitude,
            "dps": self.dps,
            "periods": self.periods,
        }


def estimate_gramian(orientations: int, periods: int, work: int) -> tuple[float, float]:
    """Estimated time (s) and memory (bytes) of :func:`~gravalign.observability.gramian_observability`.

    The reference cost (the idle 2-core machine of :func:`gravalign.budget.arb_speed` at speed 1;
    18 states, measured at 120 and 320 working digits): one orientation of one period (two Arb
    products of the 108 x 18 Krylov block, one 18 x 18 step) 20 ms x (work/120)^0.7, plus
    1.45 s x (work/120)^0.4 for the set-up and the 18 x 18 mpmath eigen-decomposition; times this
    machine's measured Arb speed (a run over the limit even at the fastest speed seen,
    :data:`~gravalign.budget.ARB_SPEED_FLOOR`, is estimated at that, without calibrating).  A
    constant model runs one block whatever ``periods`` says.  Memory: 4 x 2 x 108 x 18 Arb balls
    of (64 + work/2) bytes per orientation (its Krylov blocks).

    Parameters
    ----------
    orientations : int
        Positions of the indexing schedule (1: constant model).
    periods : int
        Periods stacked.
    work : int
        Working digits.

    Returns
    -------
    (seconds, nbytes) : tuple of float
    """
    orientations = check_count("orientations", orientations, minimum=1, maximum=10**3)
    periods = check_count("periods", periods, *LOOP_RANGES["periods"])
    work = check_count("work", work, minimum=1, maximum=10**6)
    loops = orientations * (periods if orientations > 1 else 1)
    ref = 1.45 * (work / 120.0) ** 0.4 + loops * 20e-3 * (work / 120.0) ** 0.7
    t = ref * ARB_SPEED_FLOOR
    if t <= current_time_limit():
        t = ref * arb_speed()
    return t, 4 * 2 * 108 * 18 * (64 + work / 2.0) * orientations


def _arb_krylov(F, H, tau) -> flint.arb_mat:
    """:func:`~gravalign.observability.krylov_operator`'s rows H (F tau)^k / k!, k = 0..n-1, in Arb
    at the current context's precision: one (m n, n) ball matrix (mpmath's object-array products
    of the same rows were most of an aided table's time).

    Parameters
    ----------
    F : (n, n) array of mpf or float
    H : (m, n) array of mpf or float
    tau : mpf
        Time scale, s.

    Returns
    -------
    flint.arb_mat, (m n, n)
    """
    Ft = to_arb_mat(F) * flint.arb(tau)
    B = to_arb_mat(H)
    m, n = B.nrows(), B.ncols()
    out = flint.arb_mat(m * n, n)
    for k in range(n):
        if k:
            B = (B * Ft) / k
        for i in range(m):
            for j in range(n):
                out[k * m + i, j] = B[i, j]
    return out


def gramian_observability(
    exp: Experiment, rotation=None, aids=(), variant=None, dps: int = 50, periods: int = 1
) -> GramianResult:
    """Rank, null space and estimability of g of the aided, possibly turned, model.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, variant (the dims must be 3 or 2 as usual).
    rotation : RotationSchedule, spec or None
        Indexing schedule (:func:`gravalign.rotation.parse_rotation`); None: constant model.
    aids : sequence of Aid or specs
    variant : str, optional
        Overrides ``exp.variant``.
    dps : int
        Significant digits (>= 30).
    periods : int
        Periods stacked (>= 1).

    Returns
    -------
    GramianResult
    """
    dps = check_digits("dps", dps, minimum=30)
    periods = check_count("periods", periods, *LOOP_RANGES["periods"])
    rot = parse_rotation(rotation, "rotation")
    aids = check_aids(aids)
    work = working_digits(dps)
    check_budget(
        f"periods = {periods} at dps = {dps}",
        *estimate_gramian(len(rot.matrices), periods, work),
        "ask for fewer periods or fewer digits",
    )
    prec = Precision(work)
    models = [
        continuous_model(exp, prec, variant=variant, aids=aids, orientation=None if rot.kind == "none" else M)
        for M in rot.matrices
    ]
    n = models[0].n
    with mpmath.workdps(work), arb_context(work):
        tau = mpmath.mpf(1) / prec.num(exp.site.earth_rate)
        d = prec.num(rot.dwell)
        blocks, babs = [], []
        for m in models:
            blocks.append(_arb_krylov(m.F, m.H, tau))
            babs.append(_arb_krylov(np.abs(m.F), np.abs(m.H), tau))
        steps = [to_arb_mat(expm(m.F * d, prec)) for m in models] if len(models) > 1 else []
        Phi = flint.arb_mat(n, n)
        for i in range(n):
            Phi[i, i] = 1
        G = flint.arb_mat(n, n)
        Gabs = flint.arb_mat(n, n)
        for _ in range(periods if len(models) > 1 else 1):
            for i, (B, Ba) in enumerate(zip(blocks, babs)):
                O = B * Phi
                G += O.transpose() * O
                Oa = Ba * Phi
                Gabs += Oa.transpose() * Oa
                if steps:
                    Phi = steps[i] * Phi
        Gm = [[arb_to_mpf(G[i, j]) for j in range(n)] for i in range(n)]
        Ga = [arb_to_mpf(Gabs[i, i]) for i in range(n)]
        # a column zero in exact arithmetic comes out as round-off: compare with the |F|, |H| operator
        cn = [mpmath.sqrt(abs(Gm[j][j])) for j in range(n)]
        zero = [cn[j] <= mpmath.mpf(10) ** (-dps) * mpmath.sqrt(abs(Ga[j])) for j in range(n)]
        D = [mpmath.mpf(1) if (zero[j] or cn[j] == 0) else 1 / cn[j] for j in range(n)]
        A = mpmath.matrix(n, n)
        for i in range(n):
            for j in range(n):
                A[i, j] = 0 if (zero[i] or zero[j]) else Gm[i][j] * D[i] * D[j]
        ev, V = mpmath.eigsy(A)
        order = sorted(range(n), key=lambda i: -ev[i])
        sv = [mpmath.sqrt(max(ev[i], 0)) for i in order]
        tol = mpmath.mpf(10) ** (-(dps - 5))
        rank = sum(1 for s in sv if s > tol * sv[0])
        null = [order[i] for i in range(rank, n)]
        names = models[0].state_names
        null_space = []
        for j in null:
            z = [V[i, j] for i in range(n)]
            vec = [z[i] * D[i] for i in range(n)]
            big = max(abs(x) for x in vec)
            # a component is kept unless it is round-off of this computation: |z_i| at the rank's own
            # tolerance relative to the largest of the unit vector z (a fixed 1e-12 dropped the aid
            # bias states, whose columns are small beside g's: z(ba2) ~ 2e-15 with round-off ~ 1e-56)
            zbig = max(abs(x) for x in z)
            null_space.append({names[i]: float(vec[i] / big) for i in range(n) if abs(z[i]) > tol * zbig})
        g_est = {
            nm: bool((mpmath.sqrt(sum(V[i, j] ** 2 for j in null)) if null else 0) < mpmath.mpf(10) ** -10)
            for i, nm in enumerate(names)
            if nm in ("g1", "g2", "g3")
        }
    return GramianResult(
        rank=rank,
        n=n,
        singular_values=[float(s) for s in sv],
        null_space=null_space,
        g_estimable=g_est,
        state_names=names,
        rotation=rot.label,
        aids=tuple(a.label for a in aids),
        variant=models[0].variant.name,
        latitude=exp.site.latitude,
        dps=dps,
        periods=periods,
    )


def exact_aided_rank(exp: Experiment, aids=(), variant=None):
    """Rank and null space of a constant aided model in exact rational arithmetic.

    The latitude must have a rational cosine and sine (0, +-90 or a Pythagorean angle, see
    :class:`~gravalign.ExactPrecision`).

    Parameters
    ----------
    exp : Experiment
        Site (latitude with rational cosine and sine), sensors, variant.
    aids : sequence of Aid or str
        Attitude / azimuth aids.
    variant : str or Variant, optional
        Model variant (default ``exp.variant``).

    Returns
    -------
    ExactRank
        Rank, n and the null space ({state: exact coefficient as str}).
    """
    import sympy as sp

    m = continuous_model(exp, ExactPrecision(), variant=variant, aids=aids)
    F, H = sp.Matrix(m.F.tolist()), sp.Matrix(m.H.tolist())
    blocks, B = [], H
    for _ in range(m.n):
        blocks.append(B)
        B = B * F
    null = sp.Matrix.vstack(*blocks).nullspace()
    out = [{m.state_names[i]: str(v[i]) for i in range(m.n) if v[i] != 0} for v in null]
    return ExactRank(rank=m.n - len(null), n=m.n, null_space=out)
