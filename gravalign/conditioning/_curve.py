"""Fig. 1: the condition number mu(N) of the least-squares operator of eq. (7).

The operator of (7) for cycles k = 0..N is the stack ``A_N = [H; H Phi; ...; H Phi^N]``
(6(N+1) x 18; the paper uses h = 100 s).  Curve 1 of Fig. 1 is lg mu(A_N), curve 2 the same
for A_N with unit columns ("practically the limit of what a change of state variables can
gain").

Algorithm.  The normal-equation (information) matrix ``G_N = A_N^T A_N`` is updated block
by block, ``G_N = G_{N-1} + (H Phi^N)^T (H Phi^N)``, in Arb ball arithmetic (python-flint)
at ``2 dps + 20`` digits, so that squaring the condition number costs none of the ``dps``
digits asked for, and ``mu(A_N)^2 = lambda_max(G_N) lambda_max(G_N^-1)``: G_N is inverted in
Arb, the two largest eigenvalues (well conditioned) are taken in float64 (column
normalisation: ``D G_N D`` with ``D = diag(G_N)^-1/2``, inverse ``D^-1 G_N^-1 D^-1``).  No
stacked matrix is ever re-factored.  (G_N = R_N^T R_N for the triangular factor R_N of a QR
update: this is that update carried in its squared, information form, which Arb can do at C
speed; the extreme eigenvalues of G_N are the squared extreme singular values of R_N.)
:func:`mu_enclosure` gives a rigorous interval for mu(N) from certified eigenvalue balls.

Precision over long spans.  The Arb balls of G_N widen with N (about 3 digits per 1000 cycles
at h = 100 s, 50 digits: the values silently broke down near N = 28 900 before this was
checked).  Every value is certified by the radii (G narrow beside 10^-(2 dps), G^-1 to 12
digits); when they would not be, the run restarts once with the digits the measured loss
extrapolates to, or refuses, naming the largest N the chosen digits reached.

N = 0 and 1 give 6 and 12 rows for 18 unknowns: A_N is rank-deficient, mu = infinity.
N = 2 is square (18 x 18) but two of its directions (g vs f, which enter eq. (3) in the same
place and differ only through exp(-lambda^f t)) are separated by lambda^f h ~ 1e-4 only.

Modules: the Arb Gram update and its certification are ``_arb``, the float64 study
(:func:`float64_condition`, :func:`stacked_operator`) ``_float64``, the time estimate
(:func:`estimate_cost`, beside the work it estimates) ``_cost``; their public names are importable
from :mod:`gravalign.conditioning`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from dataclasses import dataclass

import flint
import numpy as np

from gravalign._arb import arb_context, to_arb_mat
from gravalign._discretisation import discretise
from gravalign._model import continuous_model
from gravalign._params import Experiment, check_experiment
from gravalign._precision import WORK_DIGITS_MAX, Precision, working_digits
from gravalign.budget import TIME_LIMIT_SECONDS, check_budget, current_time_limit, time_limit_hint
from gravalign.conditioning._arb import N_MAX, PrecisionLost, _curve_at, _normalise
from gravalign.conditioning._cost import estimate_cost, estimate_pass
from gravalign.validation import DPS_MAX, RANGES, check_count, check_digits, check_flag, check_range


@dataclass(frozen=True)
class ConditioningResult:
    """lg mu(N) of eq. (7), original and column-normalised (Fig. 1 curves 1 and 2).

    Attributes
    ----------
    N : list of int
        Cycle counts, ascending.
    original, normalised : list of float
        lg mu (dimensionless) of the operator and of its unit-column form, each certified by the
        Arb radii; ``inf`` (JSON: null) only where Arb cannot invert G_N at the working digits
        (2 dps + 20): singular, or mu beyond ~10^dps; :attr:`notes` names those N.
    h : float
        Step, s.
    latitude : float
        deg.
    variant : str
    dims : int
    dps : int
        Digits asked for (the working digits may have been raised, see :func:`condition_curve`).
    notes : tuple of str
        One sentence per kind of value that needs a word: the N where lg mu is ``inf`` (and what
        ``dps`` might resolve them), the N where the certified lg mu exceeds ``dps`` (a solve in
        ``dps``-digit arithmetic loses every digit there).  Empty when every value is finite and
        below ``dps``.
    """

    N: list
    original: list
    normalised: list
    h: float
    latitude: float
    variant: str
    dims: int
    dps: int
    notes: tuple = ()

    def as_dict(self) -> dict:
        return {
            "N": self.N,
            "original": self.original,
            "normalised": self.normalised,
            "h": self.h,
            "latitude": self.latitude,
            "variant": self.variant,
            "dims": self.dims,
            "dps": self.dps,
            "notes": list(self.notes),
        }


def parse_N(spec: str) -> list[int]:
    """``"2:2000"`` (inclusive range), ``"2:2000:10"`` or ``"2,5,10"`` -> sorted list of N.

    Parameters
    ----------
    spec : str
        Range or comma list of integers, each in [2, :data:`N_MAX`].

    Returns
    -------
    list of int
        Ascending, without repetitions.

    Examples
    --------
    >>> parse_N("2:10:4")
    [2, 6, 10]
    """
    spec = str(spec).strip()
    form = f"N must be 'a:b', 'a:b:step' (step >= 1) or a comma list of integers in [2, {N_MAX}]"
    try:
        if ":" in spec:
            parts = [int(x) for x in spec.split(":")]
            if len(parts) not in (2, 3):
                raise ValueError
            lo, hi = parts[0], parts[1]
            step = parts[2] if len(parts) == 3 else 1
            if step < 1:
                raise ValueError
            if lo < 2 or hi > N_MAX or hi < lo:
                raise ValueError(
                    f"N must lie in [2, {N_MAX}] with a <= b (N = 0, 1 give fewer rows than "
                    f"states: mu = inf), got {spec!r}"
                )
            Ns = list(range(lo, hi + 1, step))
        else:
            Ns = sorted({int(x) for x in spec.split(",") if x.strip()})
    except ValueError as exc:
        if str(exc).startswith("N must"):
            raise
        raise ValueError(f"{form}, got {spec!r}") from None
    if not Ns or min(Ns) < 2 or max(Ns) > N_MAX:
        raise ValueError(f"N must lie in [2, {N_MAX}] (N = 0, 1 give fewer rows than states: mu = inf), got {spec!r}")
    return Ns


def _as_N_list(N) -> list[int]:
    """Any accepted form of N (spec string, one int, an iterable of ints) -> sorted list."""
    if isinstance(N, str):
        return parse_N(N)
    if isinstance(N, numbers.Real) and not isinstance(N, (bool, np.bool_)):
        return [check_count("N", N, minimum=2, maximum=N_MAX)]
    if isinstance(N, (bool, np.bool_, bytes, dict)) or not isinstance(N, Iterable):
        raise ValueError(
            f"N must be an integer, an iterable of integers or a spec string "
            f"('a:b', 'a:b:step', 'a,b,c'), each in [2, {N_MAX}], got {N!r}"
        )
    if isinstance(N, range) and len(N) and (N[0] < 2 or N[-1] > N_MAX) and N.step > 0:
        raise ValueError(f"N must lie in [2, {N_MAX}], got {N!r}")
    if isinstance(N, range) and N.step > 0 and len(N):
        return list(N)  # ascending, distinct, bounds checked above
    N = list(N)
    if set(map(type, N)) <= {int}:  # plain ints (not bool): one bounds check, fast
        if N and (min(N) < 2 or max(N) > N_MAX):
            bad = min(N) if min(N) < 2 else max(N)
            raise ValueError(f"N must lie in [2, {N_MAX}], got {bad}")
        Ns = sorted(set(N))
    else:
        Ns = sorted({check_count("N", k, minimum=2, maximum=N_MAX) for k in N})
    if not Ns:
        raise ValueError(f"N must contain at least one integer in [2, {N_MAX}], got {N!r}")
    return Ns


def condition_curve(
    exp: Experiment, N=range(2, 2001), h: float = 100.0, dps: int = 50, progress=None
) -> ConditioningResult:
    """lg mu(N) of the operator of eq. (7) for every N asked (Fig. 1).

    The Gram update runs in Arb ball arithmetic at ``2 dps + 20`` digits; the ball radii
    certify every value.  Over many cycles the radii grow (about 3 digits per 1000 cycles at
    h = 100 s): when they would cost the result its digits the run restarts once with enough
    digits for the largest N (extrapolated from the loss measured), and refuses with
    :class:`ValueError` if the time limit does not allow that.

    Parameters
    ----------
    exp : Experiment
        Latitude, sensors, variant, dims (``exp.h`` is not used).
    N : int, iterable of int or str
        Cycle counts, each in [2, :data:`N_MAX`] (a spec string for :func:`parse_N`); the
        result is sorted ascending without repetitions.
    h : float
        Step, s, in [1e-3, 86400] (paper: 100 s).
    dps : int
        Significant digits, in [16, :data:`~gravalign.validation.DPS_MAX`] (paper: 50).
    progress : callable, optional
        ``progress(done, total)`` after each N.

    Returns
    -------
    ConditioningResult
        lg mu (dimensionless), every value certified by the Arb radii (G_N narrow beside
        10^-(2 dps), G_N^-1 to 12 digits), also where it exceeds ``dps`` (then a solve in
        ``dps``-digit arithmetic would lose every digit; :attr:`~ConditioningResult.notes` says
        at which N).  ``inf`` only where Arb cannot invert G_N at the 2 dps + 20 working digits:
        the operator is singular there, or its mu is beyond ~10^dps (at the pole, at
        N = 2, in 2D and for the derived variants it is singular at any digits); the notes name
        those N and the ``dps`` that would look further.  No value is ever left ``inf`` or
        rounded without its note.

    Raises
    ------
    ValueError
        A parameter out of range, a run estimated beyond the time limit, or precision that
        cannot be recovered.
    """
    check_experiment(exp)
    Ns = _as_N_list(N)
    h = check_range("h", h, *RANGES["h"])
    dps = check_digits("dps", dps, minimum=16)
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be callable or None, got {progress!r}")
    check_budget(
        f"N up to {Ns[-1]} ({len(Ns)} values) at dps = {dps}",
        estimate_cost(Ns, dps),
        0.0,
        "ask for fewer or smaller N, or fewer digits",
    )
    extra = 0
    info: dict = {}
    for attempt in range(2):
        work = working_digits(dps, extra)
        if work > WORK_DIGITS_MAX:
            raise ValueError(
                f"N up to {Ns[-1]} at dps = {dps} would need {work} working digits "
                f"(limit {WORK_DIGITS_MAX}); ask for smaller N or fewer digits"
            )
        m = continuous_model(exp, Precision(work))
        d = discretise(m, h)
        try:
            orig, norm = _curve_at(d.Phi, d.H, m.n, Ns, dps, work, progress, info)
            break
        except PrecisionLost as exc:
            k, lg_r, last_ok = exc.args
            lost = max(lg_r + work, 1.0)  # digits the balls lost over k cycles
            need = int(math.ceil(1.5 * lost * Ns[-1] / k)) + 20
            # certified: the largest N evaluated before the loss; else a linear extrapolation
            reach = last_ok if last_ok is not None else max(2, min(k - 1, int(k * (work - 2 * dps - 5) / lost)))
            est = estimate_pass(Ns, work + need)  # the restart alone: no further restart
            if attempt == 1 or est > current_time_limit(TIME_LIMIT_SECONDS):
                raise ValueError(
                    f"precision lost at N = {k}: at dps = {dps} ({work} working digits) the "
                    f"Arb balls widen to 1e{lg_r:.0f} relative, so the chosen digits reach "
                    f"N = {reach} only; curing it needs ~{work + need} working digits "
                    f"(estimated {est:.3g} s): ask for N <= {reach}"
                    + (f" ({time_limit_hint()})" if attempt == 0 and time_limit_hint() else "")
                ) from None
            extra += need
            if progress:
                progress(0, len(Ns))
    return ConditioningResult(
        N=Ns,
        original=orig,
        normalised=norm,
        h=h,
        latitude=exp.site.latitude,
        variant=m.variant.name,
        dims=m.dims,
        dps=dps,
        notes=_notes(info, dps, work),
    )


def _which(Ns: list) -> str:
    """'N = 2' / 'N = 2, 5, 9' / 'N = 2, 3, ..., 900 (120 values)'."""
    if len(Ns) <= 6:
        return "N = " + ", ".join(map(str, Ns))
    return f"N = {Ns[0]}, {Ns[1]}, ..., {Ns[-1]} ({len(Ns)} values)"


def _notes(info: dict, dps: int, work: int) -> tuple:
    """The sentences of :attr:`ConditioningResult.notes` for what :func:`_curve_at` found."""
    notes = []
    if info.get("singular"):
        notes.append(
            f"lg mu = inf (JSON null) at {_which(info['singular'])}: Arb cannot invert the Gram matrix "
            f"at the {work} working digits of dps = {dps} although its balls are narrow: the operator is "
            f"singular there, or mu is beyond ~10^{dps}; "
            + (
                f"a larger dps (e.g. {min(2 * dps, DPS_MAX)}) looks further"
                if dps < DPS_MAX
                else f"dps = {DPS_MAX} is the most this library computes"
            )
            + " (at the pole, at N = 2, in 2D and for the derived variants it is singular at any digits)"
        )
    if info.get("beyond"):
        ks = [k for k, _ in info["beyond"]]
        top = max(v for _, v in info["beyond"])
        notes.append(
            f"lg mu exceeds dps = {dps} at {_which(ks)} (up to {top:.4g}): the values are certified at "
            f"{work} working digits, but a solve in {dps}-digit arithmetic loses every digit there "
            f"(dps = {int(math.ceil(top)) + 1} keeps at least one)"
        )
    return tuple(notes)


def mu_enclosure(exp: Experiment, N: int, h: float = 100.0, dps: int = 50, normalised: bool = False):
    """Rigorous enclosure [lo, hi] of mu(N) (not lg), from Arb's certified eigenvalues.

    The chain is ball arithmetic throughout: Phi = expm(F h) (Arb), the Gram matrix, its
    certified eigenvalue enclosures; the inputs are the model's entries at ``2 dps + 20`` digits.

    Parameters
    ----------
    exp : Experiment
    N : int
        Cycles, in [2, 10000] (each cycle widens the balls; the eigenvalue enclosure must
        stay certifiable).
    h : float
        Step, s, in [1e-3, 86400].
    dps : int
        Digits, in [16, :data:`~gravalign.validation.DPS_MAX`].
    normalised : bool
        Column-normalised operator (curve 2).

    Returns
    -------
    (lo, hi) : tuple of str
        Decimal bounds of mu (dimensionless).

    Raises
    ------
    ValueError
        A parameter out of range, or an enclosure that Arb cannot certify at these digits.
    """
    check_experiment(exp)
    N = check_count("N", N, minimum=2, maximum=10_000)
    h = check_range("h", h, *RANGES["h"])
    normalised = check_flag("normalised", normalised)
    work = working_digits(check_digits("dps", dps))
    check_budget(f"N = {N} at dps = {dps}", estimate_cost([N], dps), 0.0, "ask for smaller N or fewer digits")
    m = continuous_model(exp, Precision(work))
    with arb_context(work):
        F = to_arb_mat(m.F)
        Phi = (F * flint.arb(repr(h))).exp()
        H = to_arb_mat(m.H)
        B, G = H, H.transpose() * H
        for _ in range(int(N)):
            B = B * Phi
            G = G + B.transpose() * B
        if normalised:
            G, _ = _normalise(G, m.n)
        try:
            ev = flint.acb_mat(G).eig()  # certified (raises if it cannot)
        except ValueError:
            raise ValueError(
                f"the eigenvalues of the Gram matrix at N = {N} cannot be certified at "
                f"dps = {dps} (singular or too wide balls): ask for more digits"
            ) from None
        re = sorted((x.real for x in ev), key=lambda a: float(a.mid()))
        if not re[0] > 0:
            raise ValueError(f"the operator at N = {N} is singular at dps = {dps} digits (mu = inf)")
        mu = (re[-1] / re[0]).sqrt()
        return (mu.lower().str(30, radius=False), mu.upper().str(30, radius=False))


def spec_range(spec) -> range | None:
    """The ``range`` a ``'a:b'`` / ``'a:b:step'`` spec of N stands for, checked as :func:`parse_N`
    checks it, without materialising it (a refusal of N = 2:1000000 answers at once); None for
    any other form (a comma list: use :func:`parse_N`).

    Parameters
    ----------
    spec : str

    Returns
    -------
    range or None

    Examples
    --------
    >>> spec_range("2:10:4"), spec_range("2,5")
    (range(2, 11, 4), None)
    """
    if not isinstance(spec, str) or ":" not in spec:
        return None
    try:
        parts = [int(x) for x in spec.strip().split(":")]
    except ValueError:
        return None
    if (
        len(parts) not in (2, 3)
        or (len(parts) == 3 and parts[2] < 1)
        or parts[0] < 2
        or parts[1] > N_MAX
        or parts[1] < parts[0]
    ):
        return None
    return range(parts[0], parts[1] + 1, parts[2] if len(parts) == 3 else 1)
