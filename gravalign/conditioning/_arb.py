"""The Arb machinery of Fig. 1: the Gram update of eq. (7) and the certification of its values.

:func:`gram_blocks` accumulates ``G_N = sum_k (H Phi^k)^T (H Phi^k)`` in ball arithmetic
(python-flint); :func:`_lg_mu_pair` turns one G_N into lg mu of the operator and of its
unit-column form; :func:`_curve_at` runs one pass at a given number of working digits and
raises :class:`PrecisionLost` as soon as the ball radii no longer certify a value (the
caller, :func:`gravalign.conditioning.condition_curve`, restarts with more digits or refuses).
"""

from __future__ import annotations

import math

import flint
import numpy as np

from gravalign._arb import arb_context, arb_mat_lg_rel_width_bound, to_arb_mat
from gravalign._discretisation import discretise
from gravalign._lapack import sym_eigvals
from gravalign._model import continuous_model
from gravalign._params import Experiment
from gravalign._precision import WORK_DIGITS_MAX, Precision
from gravalign.budget import register_probe
from gravalign.conditioning._cost import estimate_pass
from gravalign.validation import check_count, check_digits

#: largest N of Fig. 1 (and of a Gram update) this library accepts (time is estimated and
#: refused well before)
N_MAX = 1_000_000


def gram_blocks(Phi, H, N: int, work_dps: int, every: int | None = None):
    """Accumulate G_N = sum_{k=0..N} (H Phi^k)^T (H Phi^k) in Arb.

    This is the block-by-block update of the normal-equation operator of eq. (7): each new
    block H Phi^k costs one 6x18 by 18x18 product, never a re-factorisation.

    Parameters
    ----------
    Phi : (n, n) array
        Transition matrix over one step (mpf entries at ``work_dps`` digits).
    H : (m, n) array
    N : int
        Last cycle.
    work_dps : int
        Working digits of the Arb arithmetic.
    every : int, optional
        Yield every ``every``-th k only (and the last).

    Yields
    ------
    (k, G_k) : (int, flint.arb_mat (n, n))

    Raises
    ------
    ValueError
        At the call (not at the first step): Phi not square, H not (m, n), N, work_dps or
        every out of range.
    """
    Phi_a, H_a = np.asarray(Phi, dtype=object), np.asarray(H, dtype=object)
    if Phi_a.ndim != 2 or Phi_a.shape[0] != Phi_a.shape[1] or Phi_a.shape[0] == 0:
        raise ValueError(f"Phi must be a square (n, n) array, got shape {Phi_a.shape}")
    if H_a.ndim != 2 or H_a.shape[1] != Phi_a.shape[0] or H_a.shape[0] == 0:
        raise ValueError(f"H must be an (m, n) array with n = {Phi_a.shape[0]}, got shape {H_a.shape}")
    N = check_count("N", N, minimum=0, maximum=N_MAX)
    work_dps = check_digits("work_dps", work_dps, minimum=16, maximum=WORK_DIGITS_MAX)
    if every is not None:
        every = check_count("every", every, minimum=1)
    return _gram_steps(Phi, H, N, work_dps, every)


def _gram_steps(Phi, H, N, work_dps, every):
    """The generator of :func:`gram_blocks` (arguments checked)."""
    with arb_context(work_dps):
        P = to_arb_mat(Phi)
        B = to_arb_mat(H)
        G = B.transpose() * B
        for k in range(N + 1):
            if k > 0:
                B = B * P
                G = G + B.transpose() * B
            if every is None or k % every == 0 or k == N:
                yield k, G


def _normalise(G, n):
    """D G D with D = diag(G)^-1/2: the Gram matrix of the column-normalised operator."""
    d = [G[i, i] for i in range(n)]
    D = flint.arb_mat(n, n)
    for i in range(n):
        D[i, i] = 1 / d[i].sqrt() if d[i] > 0 else flint.arb(1)
    return D * G * D, d


def _mid_float(M, n) -> np.ndarray:
    """Midpoints of an arb_mat as float64 (each entry rounded once)."""
    return np.array(M.entries(), dtype=float).reshape(n, n)  # float(ball) rounds its midpoint


def _scaled_mid_float(M, n, e: int) -> np.ndarray:
    """Midpoints of ``M * 2^-e`` as float64 (the scaling is exact in Arb)."""
    return _mid_float(M * flint.arb(2) ** (-e), n)


def _lg_abs_max(M) -> int:
    """The binary exponent of the largest entry midpoint of an arb_mat (0 for a zero matrix)."""
    big = max((abs(x.mid()) for x in M.entries()), key=lambda a: float(a.log()) if a > 0 else -math.inf)
    return int(math.floor(float(big.log()) / math.log(2))) if big > 0 else 0


def _lg_mu_pair(G, n, dps, Gi=None) -> tuple[float, float]:
    """lg mu of A (G = A^T A) and of A with unit columns, from two largest eigenvalues.

    mu(A)^2 = ||G||_2 ||G^-1||_2 = lambda_max(G) lambda_max(G^-1).  Only the inverse needs
    the high precision (it is formed in Arb at the working precision, 2 dps + 20 digits);
    both largest eigenvalues are well conditioned (relative error ~1e-16 even after rounding
    the matrices to float64), so they are taken by LAPACK.  Column normalisation
    D = diag(G)^-1/2 gives D G D and its inverse D^-1 G^-1 D^-1 at no extra cost.  A matrix
    whose entries leave float64's range is scaled by a power of two first (mu does not change),
    and normalised in Arb when its diagonal would not survive the rounding.

    Returns the value, also where it exceeds ``dps`` (the caller says so); ``inf`` only where
    Arb cannot invert G at this precision (singular, or its condition beyond ~10^(working
    digits)).
    """
    if Gi is None:
        try:
            Gi = G.inv()
        except ZeroDivisionError:
            return math.inf, math.inf
    Gf, Gif = _mid_float(G, n), _mid_float(Gi, n)
    pairs = None
    if np.all(np.isfinite(Gf)) and np.all(np.isfinite(Gif)) and np.all(np.diag(Gf) > 0):
        d = np.sqrt(np.diag(Gf))
        pairs = ((Gf, Gif), (Gf / np.outer(d, d), Gif * np.outer(d, d)))
        if not all(np.all(np.isfinite(x)) for pair in pairs for x in pair):
            pairs = None
    if pairs is None:  # beyond float64's range: scaled, normalised in Arb
        e = _lg_abs_max(G)
        Gn, diag = _normalise(G, n)
        if not all(x > 0 for x in diag):
            return math.inf, math.inf
        Dinv = flint.arb_mat(n, n)
        for i in range(n):
            Dinv[i, i] = diag[i].sqrt()
        Gin = Dinv * Gi * Dinv
        ei = _lg_abs_max(Gin)
        pairs = (
            (_scaled_mid_float(G, n, e), _scaled_mid_float(Gi, n, -e)),
            (_mid_float(Gn, n), _scaled_mid_float(Gin, n, ei)),
        )
        shift = (0.0, ei * math.log10(2))  # lg of the scale taken out of the normalised inverse
    else:
        shift = (0.0, 0.0)
    out = []
    for (A, B), s in zip(pairs, shift):
        lam, lam_inv = sym_eigvals(A)[-1], sym_eigvals(B)[-1]
        out.append(0.5 * (math.log10(lam) + math.log10(lam_inv) + s) if lam > 0 and lam_inv > 0 else math.inf)
    return out[0], out[1]


class PrecisionLost(ArithmeticError):
    """The Arb balls of the Gram matrix grew too wide for the digits asked (see
    :func:`condition_curve`).
    """


def _lg_rel_radius(M) -> float:
    """An upper bound of log10 of the largest entry radius of a Gram matrix (or its inverse)
    relative to its largest midpoint, computed in C (:func:`~gravalign._arb.arb_mat_lg_rel_width_bound`:
    at most 3.8 digits above the per-entry reading of :func:`~gravalign._arb.arb_mat_lg_radius`,
    so the certification only gets stricter).
    """
    return arb_mat_lg_rel_width_bound(M)


def _curve_at(d_Phi, d_H, n, Ns, dps, work, progress, notes=None):
    """One pass of the Gram update at ``work`` digits; raises PrecisionLost(N, lg relrad, last N
    certified).  ``notes``, a dict, receives ``"singular"``: the N where Arb cannot invert G_N
    (lg mu = inf) and ``"beyond"``: (N, lg mu) where the certified value exceeds ``dps``.
    """
    want = set(Ns)
    orig, norm = [], []
    singular, beyond = [], []
    last_ok = None
    for k, G in _gram_steps(d_Phi, d_H, Ns[-1], work, None):
        if k in want:
            with arb_context(work):
                lg_r = max(_lg_rel_radius(G), -work)
                # the balls must stay narrow beside 10^-(2 dps): below that, an inversion that
                # fails means a condition beyond ~10^(2 dps) (mu = inf at these digits)
                if not lg_r < -(2 * dps + 5):
                    raise PrecisionLost(k, lg_r, last_ok)
                try:
                    Gi = G.inv()
                except ZeroDivisionError:
                    a = b = math.inf
                else:
                    a, b = _lg_mu_pair(G, n, dps, Gi)
                    # the inverse must be certified to 12 digits for the value to be (else: more digits)
                    if math.isfinite(a) and not _lg_rel_radius(Gi) < -12:
                        raise PrecisionLost(k, lg_r, last_ok)
            if math.isinf(a) or math.isinf(b):
                singular.append(k)
            elif max(a, b) > dps:
                beyond.append((k, max(a, b)))
            orig.append(a)
            norm.append(b)
            last_ok = k
            if progress:
                progress(len(orig), len(Ns))
    if notes is not None:
        notes["singular"], notes["beyond"] = singular, beyond
    return orig, norm


def _gram_probe() -> float:
    """The short real pass that calibrates the Arb cost models (:func:`gravalign.budget.arb_speed`):
    the time of the Fig. 1 update of the paper's model at 120 working digits, 200 cycles with 10
    evaluations, over the reference cost of that pass (:func:`~gravalign.conditioning.estimate_pass`
    at speed 1).
    """
    import time

    work = 120
    probe = list(range(20, 201, 20))
    m = continuous_model(Experiment.paper(), Precision(work))
    d = discretise(m, 100.0)
    t0 = time.perf_counter()
    _curve_at(d.Phi, d.H, m.n, probe, 50, work, None)
    return (time.perf_counter() - t0) / estimate_pass(probe, work, speed=1.0)


register_probe("gram", _gram_probe)
