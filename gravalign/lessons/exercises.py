"""The book's exercises and a checker for the reader's answers.

Every exercise has an id (``"observability-1"``), the parameters of its question, a
``solve()`` that computes the answer with the library (the expected value is this
computation, never a typed number), a tolerance that fits the question and a hint:

* ``"integer"``: exact (ranks, counts); an integral float is accepted;
* ``"relative"``: a relative tolerance (sigmas);
* ``"digits"``: an absolute tolerance in decimal digits (lg mu);
* ``"choice"``: one of the listed options, exactly;
* ``"symbolic"``: an expression equal to the derived one, given as a sympy expression or as a
  string that is parsed, never evaluated (:mod:`gravalign.lessons.answers`), and compared at
  fixed points in 30-digit arithmetic.

In a notebook::

    from gravalign.lessons import check
    check("observability-1", 18)

returns a :class:`Verdict` (a cell that ends with it shows its message; ``print(...)`` it
elsewhere): right, or how far off and the hint.  A value of the
wrong type or shape gets a message saying what is expected, an unknown id the list of known
ones; never a traceback.  ``solve()`` runs at most once per id and process (cached).

In the book build (``GRAVALIGN_STATIC_BOOK=1``, set by ``book/_ext/kernel_env.py``) a wrong
answer raises :class:`ExerciseError`: every solution cell ends with ``check(...)`` on its own
answer, so a solution that no longer gives its answer fails the build.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gravalign._discretisation import discretise
from gravalign._frames import STATE_NAMES_3D, columns
from gravalign._model import continuous_model
from gravalign._params import Experiment
from gravalign.conditioning import condition_curve
from gravalign.derivation import compare_with_variant, derive
from gravalign.experiments import g_sigma
from gravalign.observability import observability
from gravalign.realins import AidConfig, g_sigma_hv
from gravalign.units import ARCSEC, MGAL

__all__ = [
    "EXERCISES",
    "KINDS",
    "Exercise",
    "ExerciseError",
    "Verdict",
    "exercise",
    "expected",
    "ids",
]

KINDS = ("integer", "relative", "digits", "choice", "symbolic")


class ExerciseError(AssertionError):
    """A wrong answer in the book build (strict mode): the solution cell no longer gives its answer."""


@dataclass(frozen=True)
class Mistake:
    """A mistake students make on an exercise, and the value it gives.

    Attributes
    ----------
    name : str
        What was done (``"g1 instead of g3"``).
    hint : str
        What the verdict says when an answer matches it.
    changes : dict
        Parameters of the exercise's ``solve`` that the mistake changes (its value is ``solve``
        with them), or empty with ``factor``.
    factor : float or None
        Or: the mistaken value is the right one times this (a unit slip).
    square : bool
        Or: the mistaken value is the right one squared (variance for sigma).
    """

    name: str
    hint: str
    changes: dict = field(default_factory=dict)
    factor: float | None = None
    square: bool = False


#: unit slips a "relative" exercise records by its unit: (factor, what the number then is)
UNIT_SLIPS = {
    "mGal": (
        (1e-5, "in m/s^2: the question asks mGal (1 mGal = 1e-5 m/s^2)"),
        (1e5, "1e5 times too large: mGal is 1e-5 m/s^2, not 1e5"),
    ),
    "%": ((0.01, "a fraction: the question asks per cent"),),
    "arcsec": ((ARCSEC, "in rad: the question asks arcsec"),),
    "s^2": (),
}


@dataclass(frozen=True)
class Exercise:
    """One exercise of the book.

    Attributes
    ----------
    id : str
        ``"<chapter>-<n>"``, e.g. ``"observability-1"``.
    chapter : str
        The chapter's file name without suffix (``book/<chapter>.md``).
    question : str
        The question in one sentence (the chapter states it in full).
    parameters : dict
        The question's parameters (SI unless the key names a unit).
    kind : str
        One of :data:`KINDS`.
    tolerance : float
        Relative (``"relative"``), in digits (``"digits"``), 0 otherwise.
    unit : str
        Unit of the answer ("" if dimensionless).
    hint : str
        Shown with a wrong answer.
    solve : callable
        ``solve(**parameters)`` -> the answer, computed by the library.
    options : tuple
        The allowed answers of a ``"choice"`` exercise.
    mistakes : tuple of Mistake
        The mistakes students make, recognised with their own hint (the unit slips of
        :data:`UNIT_SLIPS` are added to every ``"relative"`` exercise).
    """

    id: str
    chapter: str
    question: str
    parameters: dict
    kind: str
    tolerance: float
    unit: str
    hint: str
    solve: Callable[..., Any] = field(repr=False)
    options: tuple = ()
    mistakes: tuple = ()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        if self.kind in ("relative", "digits") and not self.tolerance > 0:
            raise ValueError(f"tolerance must be > 0 for kind {self.kind!r}, got {self.tolerance!r}")


@dataclass(frozen=True)
class Verdict:
    """The result of :func:`check`: ``bool(verdict)`` is True for a right answer.

    Attributes
    ----------
    exercise_id : str
        The exercise (or the id asked for).
    right : bool
        Whether the answer is accepted.
    message : str
        What a reader sees: "right", or how far off and the hint, or what was expected.
    off : float or None
        Signed distance from the expected value (relative for ``"relative"``, digits for
        ``"digits"``, the difference for ``"integer"``), None when it has no meaning.
    """

    exercise_id: str
    right: bool
    message: str
    off: float | None = None

    def __bool__(self) -> bool:
        return self.right

    def __str__(self) -> str:
        return self.message

    def _repr_markdown_(self) -> str:
        return self.message

    def __repr__(self) -> str:
        return self.message


# ---------------------------------------------------------------------------------------------
# solvers: each computes the answer with the library (imports inside: `import gravalign.lessons`
# stays light)


def _solve_model_rank_R(latitude: float, dims: int) -> int:
    m = continuous_model(Experiment.paper(latitude=latitude, dims=dims))
    return int(np.linalg.matrix_rank(np.asarray(m.R, dtype=float)))


def _solve_model_phi_entry(h: float, row: str, column: str) -> float:
    m = continuous_model(Experiment.paper())
    d = discretise(m, h)
    i, j = columns(m.state_names, (row, column))
    return float(np.asarray(d.Phi, dtype=float)[i, j])


def _solve_derivation_term(residual: str, state: str):
    H = derive("true-position")["H"]
    rows = ("Jq1", "Jq2", "Jq3", "Jp1", "Jp2", "Jp3")
    return H[columns(rows, (residual,), "residual")[0], columns(STATE_NAMES_3D, (state,), "state")[0]]


def _solve_derivation_sign_errors(latitude: float, variant: str) -> int:
    return len(compare_with_variant(Experiment.paper(latitude=latitude), variant)["H"])


def _solve_observability_rank(latitude: float, variant: str, dims: int) -> int:
    return int(observability(Experiment.paper(latitude=latitude, variant=variant, dims=dims), warn=False).rank)


def _solve_observability_lost(latitude: float, variant: str, dims: int) -> str:
    r = observability(Experiment.paper(latitude=latitude, variant=variant, dims=dims), warn=False)
    lost = sorted(k for k, ok in r.g_estimable.items() if not ok)
    return ",".join(lost) if lost else "none"


def _solve_lg_mu(N: int, h: float, dps: int, normalised: bool, latitude: float) -> float:
    res = condition_curve(Experiment.paper(latitude=latitude), N=[N], h=h, dps=dps)
    return float((res.normalised if normalised else res.original)[0])


def _solve_g_sigma_mgal(component: int, hours: float, sig_f: float, sig_v: float) -> float:
    exp = Experiment.paper(sig_f=sig_f, sig_v=sig_v)
    steps = int(round(hours * 3600 / exp.h))
    return float(g_sigma(exp, steps=steps)[component - 1]) / MGAL


def _solve_realins_gh(variant: str, hours: float, rotation: str, aid: str) -> float:
    return float(g_sigma_hv(Experiment.paper(), variant, AidConfig("", rotation, (aid,)), hours)[0]) / MGAL


def _solve_realins_design(sigmas_arcsec: tuple, rotation: str, variant: str, hours: float, target_mgal: float):
    exp = Experiment.paper()
    best = "none"
    for s in sorted(sigmas_arcsec, reverse=True):  # coarsest first: the first that meets it
        hor, ver = g_sigma_hv(exp, variant, AidConfig("", rotation, (f"attitude:{s:g}arcsec",)), hours)
        if max(hor, ver) <= target_mgal * MGAL:
            best = s
            break
    return best


# ---------------------------------------------------------------------------------------------


def _solve_studies_mount(
    latitude: float, h: float, hours: float, rotation: str, mount_arcsec: float, target_mgal: float
) -> float:
    from gravalign.case import Case
    from gravalign.realins import solve_attitude_sigma
    from gravalign.units import ARCSEC

    base = Case(exp=Experiment.paper(h=h, latitude=latitude), hours=hours, rotation=rotation)
    plain = solve_attitude_sigma(case=base.with_reference(ARCSEC), target=target_mgal * MGAL, attribute=False)
    mount = solve_attitude_sigma(
        case=base.replace(aids=(f"attitude:1arcsec:mount={mount_arcsec!r}arcsec",)),
        target=target_mgal * MGAL,
        attribute=False,
    )
    return 100.0 * (1.0 - mount.stated_sigma / plain.stated_sigma)


def _ex(id, chapter, question, parameters, kind, tolerance, unit, hint, solve, options=(), mistakes=()):
    if kind == "relative":
        mistakes = tuple(mistakes) + tuple(
            Mistake(f"unit: x{f:g}", what, factor=f) for f, what in UNIT_SLIPS.get(unit, ())
        )
    return Exercise(
        id=id,
        chapter=chapter,
        question=question,
        parameters=dict(parameters),
        kind=kind,
        tolerance=tolerance,
        unit=unit,
        hint=hint,
        solve=solve,
        options=tuple(options),
        mistakes=tuple(mistakes),
    )


def _component_mistakes(asked: int) -> tuple:
    return tuple(
        Mistake(f"g{c} instead of g{asked}", f"this is sigma(g{c}); the question asks for g{asked}", {"component": c})
        for c in (1, 2, 3)
        if c != asked
    )


def _steps_for_hours(hours: float, h: float = 20.0) -> Mistake:
    return Mistake(
        f"{hours:g} steps instead of {hours:g} h",
        f"this is after {hours:g} step(s) of h = {h:g} s, not after {hours:g} h (steps = hours * 3600 / h)",
        {"hours": hours * h / 3600.0},
    )


_VARIANCE = Mistake(
    "variance instead of sigma", "this is sigma squared (a variance): take the square root", square=True
)


_LIST = (
    _ex(
        "model-1",
        "model",
        "The rank of the residual noise covariance R of the 2D model at latitude 30 deg.",
        {"latitude": 30.0, "dims": 2},
        "integer",
        0,
        "",
        "R = E diag(sigma^q)^2 E^T with E = (I; +-Omega): its rank is the number of independent GNSS "
        "errors the 2D model keeps (np.linalg.matrix_rank of continuous_model(...).R).",
        _solve_model_rank_R,
    ),
    _ex(
        "model-2",
        "model",
        "The entry of Phi = expm(F h) at h = 100 s that maps g1 into dq1 (m per m/s^2).",
        {"h": 100.0, "row": "dq1", "column": "g1"},
        "relative",
        1e-4,
        "s^2",
        "g enters dp like a force and dp enters dq: over one step dq1 grows by about g1 h^2/2; take the "
        "entry of ga.discretise(m, h).Phi in the row 'dq1' and the column 'g1' of m.state_names.",
        _solve_model_phi_entry,
    ),
    _ex(
        "derivation-1",
        "derivation",
        "The coefficient of beta3 in J^p_2 (a W term of eq. (4)), derived with sympy, as an expression in "
        "w1, w2, w3, R.",
        {"residual": "Jp2", "state": "beta3"},
        "symbolic",
        0,
        "m/s per rad",
        "J^p = dp + (C - I) p with C = I + [beta x] to first order and p = w x q, q = (0, 0, R): expand "
        "beta x (w x q) and take the coefficient of b3 in its second component (symbols from "
        "gravalign.derivation.symbols()).",
        _solve_derivation_term,
    ),
    _ex(
        "derivation-2",
        "derivation",
        "How many entries of H (eq. (4)) differ between the printed model and the derivation at latitude 37 deg?",
        {"latitude": 37.0, "variant": "paper"},
        "integer",
        0,
        "",
        "Substitute the site into the derived H (gravalign.derivation.derived_numeric) and compare it, "
        "entry by entry, with continuous_model(Experiment.paper(latitude=37)).H.",
        _solve_derivation_sign_errors,
    ),
    _ex(
        "observability-1",
        "observability",
        "The rank of the printed 3D model's observability operator at the equator.",
        {"latitude": 0.0, "variant": "paper", "dims": 3},
        "integer",
        0,
        "",
        "observability(Experiment.paper(latitude=...)).rank; the minor K cos^8(phi) says where it can drop.",
        _solve_observability_rank,
    ),
    _ex(
        "observability-2",
        "observability",
        "The rank of the printed 2D model at the pole.",
        {"latitude": 90.0, "variant": "paper", "dims": 2},
        "integer",
        0,
        "",
        "At the pole omega is parallel to q, so p = 0; dims=2 deletes dq3, dp3, g3, f3. Compute it with "
        "observability(...) or exact_rank(...) (the pole has rational cos and sin).",
        _solve_observability_rank,
    ),
    _ex(
        "observability-3",
        "observability",
        "Which anomaly components are not estimable in the derived 3D model at 45 deg? "
        "(answer 'g1', 'g2', 'g3', a comma-joined list such as 'g1,g3', or 'none')",
        {"latitude": 45.0, "variant": "derived", "dims": 3},
        "choice",
        0,
        "",
        "r = observability(...); r.g_estimable says, per component, whether it is orthogonal to the null "
        "space. Think of a rotation of the whole INS solution about the Earth's axis.",
        _solve_observability_lost,
        options=("none", "g1", "g2", "g3", "g1,g2", "g1,g3", "g2,g3", "g1,g2,g3"),
    ),
    _ex(
        "conditioning-1",
        "conditioning",
        "lg mu(N) of A_N (curve 1) at N = 10, h = 100 s, 50 digits, 45 deg.",
        {"N": 10, "h": 100.0, "dps": 50, "normalised": False, "latitude": 45.0},
        "digits",
        0.05,
        "digits",
        "condition_curve(exp, N=[10], h=100.0, dps=50).original holds lg mu (a decimal logarithm).",
        _solve_lg_mu,
    ),
    _ex(
        "conditioning-2",
        "conditioning",
        "lg mu(N) of A_N with unit columns (curve 2) at N = 100, h = 100 s, 50 digits, 45 deg.",
        {"N": 100, "h": 100.0, "dps": 50, "normalised": True, "latitude": 45.0},
        "digits",
        0.05,
        "digits",
        "The column-normalised curve is .normalised of condition_curve's result; it is far smaller than "
        "curve 1 because the states' units differ by many orders of magnitude.",
        _solve_lg_mu,
    ),
    _ex(
        "kalman-1",
        "kalman",
        "sigma(g3) after 1 h of the square-root filter, paper experiment but accelerometers "
        "ten times better (sigma^f = 1e-7 m/s^2), in mGal.",
        {"component": 3, "hours": 1.0, "sig_f": 1e-7, "sig_v": 5e-9},
        "relative",
        0.005,
        "mGal",
        "gravalign.experiments.g_sigma(exp, steps=...) gives sigma(g1, g2, g3) in m/s^2 after K steps of "
        "h = 20 s; 1 mGal = 1e-5 m/s^2 (gravalign.units.MGAL).",
        _solve_g_sigma_mgal,
        mistakes=_component_mistakes(3)[:1] + (_steps_for_hours(1.0), _VARIANCE),
    ),
    _ex(
        "kalman-2",
        "kalman",
        "sigma(g3) after 2 h with accelerometers ten times better than the paper's (sigma^f = 1e-7 m/s^2), "
        "the paper's gyros, in mGal.",
        {"component": 3, "hours": 2.0, "sig_f": 1e-7, "sig_v": 5e-9},
        "relative",
        0.005,
        "mGal",
        "g and f enter dp in the same place; the filter tells them apart only by f's correlation time "
        "1/lambda^f = 1e6 s. Experiment.paper(sig_f=...) sets the accelerometer grade.",
        _solve_g_sigma_mgal,
        mistakes=_component_mistakes(3)[:1]
        + (
            _steps_for_hours(2.0),
            _VARIANCE,
            Mistake(
                "the paper's accelerometers",
                "this is with the paper's sigma^f = 1e-6: the question makes them ten times better, 1e-7",
                {"sig_f": 1e-6},
            ),
        ),
    ),
    _ex(
        "kalman-3",
        "kalman",
        "sigma(g3) after 2 h with the same good accelerometers (sigma^f = 1e-7 m/s^2) and gyros ten times "
        "worse than the paper's (sigma^v = 5e-8 rad/s), in mGal.",
        {"component": 3, "hours": 2.0, "sig_f": 1e-7, "sig_v": 5e-8},
        "relative",
        0.005,
        "mGal",
        "Experiment.paper(sig_f=..., sig_v=...) sets both grades; compare with kalman-2: which sensor limits g3 now?",
        _solve_g_sigma_mgal,
        mistakes=_component_mistakes(3)[:1]
        + (
            _steps_for_hours(2.0),
            _VARIANCE,
            Mistake(
                "the paper's gyros",
                "this is with the paper's gyros: the question makes them ten times worse, sigma^v = 5e-8 rad/s",
                {"sig_v": 5e-9},
            ),
        ),
    ),
    _ex(
        "real_ins-1",
        "real_ins",
        "sigma(g_horizontal) = max(sigma(g1), sigma(g2)) after 24 h, realisable model G0(q^) "
        "(derived-gradient), flip schedule z180x180:30min and an unbiased 3-arcsec attitude reference, "
        "in mGal (a sigma the data decide: not the prior's echo).",
        {"variant": "derived-gradient", "hours": 24.0, "rotation": "z180x180:30min", "aid": "attitude:3arcsec"},
        "relative",
        0.02,
        "mGal",
        "gravalign.realins.g_sigma_hv(exp, variant, AidConfig('', rotation, (aid,)), hours) returns "
        "(horizontal, vertical) in m/s^2.",
        _solve_realins_gh,
    ),
    _ex(
        "real_ins-2",
        "real_ins",
        "Design: with the flip rotation z180x180:30min, the coarsest attitude reference among 0.3, 1, 3, "
        "10 arcsec that brings all three sigma(g_i) to <= 0.1 mGal within 24 h (answer the arcsec "
        "value, or 'none').",
        {
            "sigmas_arcsec": (0.3, 1.0, 3.0, 10.0),
            "rotation": "z180x180:30min",
            "variant": "derived-gradient",
            "hours": 24.0,
            "target_mgal": 0.1,
        },
        "choice",
        0,
        "arcsec",
        "Try the candidates from the coarsest: AidConfig('', 'z180x180:30min', ('attitude:3arcsec',)) with "
        "gravalign.realins.g_sigma_hv; the horizontal components are the hard ones.",
        _solve_realins_design,
        options=(0.3, 1.0, 3.0, 10.0, "none"),
    ),
    _ex(
        "studies-1",
        "studies",
        "The percentage of the stated reference sigma (design solver, 0.1 mGal) that a 5-arcsec mount bias "
        "costs z180:30min at 40 deg latitude, h = 60 s, 12 h.",
        {"latitude": 40.0, "h": 60.0, "hours": 12.0, "rotation": "z180:30min", "mount_arcsec": 5.0, "target_mgal": 0.1},
        "relative",
        0.02,
        "%",
        "run_study('design', {'aid': [plain, with mount]}, base=Case(...), target=1e-6); compare stated_sigma.",
        _solve_studies_mount,
    ),
)

#: id -> Exercise, in the book's order
EXERCISES = {e.id: e for e in _LIST}

_CACHE: dict = {}


def ids(chapter: str | None = None) -> list:
    """The known exercise ids, in the book's order.

    Parameters
    ----------
    chapter : str, optional
        Only this chapter's (``book/<chapter>.md``).

    Returns
    -------
    list of str
    """
    return [k for k, e in EXERCISES.items() if chapter is None or e.chapter == chapter]


def _unknown(exercise_id) -> str:
    return f"unknown exercise {exercise_id!r}; the known ones are: {', '.join(EXERCISES)}"


def exercise(exercise_id: str) -> Exercise:
    """The exercise of this id.

    Parameters
    ----------
    exercise_id : str
        One of :func:`ids`.

    Returns
    -------
    Exercise

    Raises
    ------
    ValueError
        An unknown id (the message lists the known ones).
    """
    if not isinstance(exercise_id, str) or exercise_id not in EXERCISES:
        raise ValueError(_unknown(exercise_id))
    return EXERCISES[exercise_id]


def expected(exercise_id: str):
    """The exercise's answer, computed once per process by its ``solve()``.

    Parameters
    ----------
    exercise_id : str
        One of :func:`ids`.

    Returns
    -------
    int, float, str or sympy expression
        In the exercise's unit.
    """
    ex = exercise(exercise_id)
    if exercise_id not in _CACHE:
        _CACHE[exercise_id] = ex.solve(**ex.parameters)
    return _CACHE[exercise_id]


def _fmt_unit(ex) -> str:
    return f" {ex.unit}" if ex.unit else ""


def _scalar(answer):
    """A real scalar from a number or a 0-d / one-element array; (value, None) or (None, message)."""
    if isinstance(answer, (bool, np.bool_)):
        return None, "a number, not a bool"
    if isinstance(answer, str):
        return None, f"a number, not the text {answer[:40]!r}"
    if isinstance(answer, (bytes, bytearray, memoryview)):
        return None, "a number, not bytes"
    if isinstance(answer, numbers.Real):
        try:
            return float(answer), None
        except OverflowError:
            return None, "a number within float range (|x| < 1.8e308), not one that large"
    if isinstance(answer, (np.ndarray, list, tuple)):
        arr = np.asarray(answer, dtype=object)
        if arr.size == 1 and arr.ndim <= 1:
            return _scalar(arr.reshape(-1)[0])
        return None, f"one number, not an array of shape {arr.shape}"
    try:  # sympy numbers, mpmath mpf, Decimal, Fraction, ...
        import sympy as sp

        if isinstance(answer, sp.Basic):
            if answer.is_number and answer.is_real:
                return float(answer), None
            return None, f"a number, not the expression {str(answer)[:60]}"
        return float(answer), None
    except OverflowError:
        return None, "a number within float range (|x| < 1.8e308), not one that large"
    except (TypeError, ValueError):
        return None, f"a number, not a {type(answer).__name__}"


def _judge(ex: Exercise, answer) -> Verdict:
    want = expected(ex.id)
    unit = _fmt_unit(ex)

    def wrong(why):
        return f"not right: {why}. Hint: {ex.hint}"

    if ex.kind == "symbolic":
        import sympy as sp

        if isinstance(answer, (bool, np.bool_)) or not isinstance(answer, (sp.Basic, numbers.Number, str)):
            return Verdict(
                ex.id, False, f"{ex.id}: expected a sympy expression (e.g. R*w1), got a {type(answer).__name__}"
            )
        from gravalign.lessons.answers import parse_answer, same_value

        names = {str(s): s for s in want.free_symbols}
        try:
            a = (
                parse_answer(answer, names)
                if isinstance(answer, str)
                else answer
                if isinstance(answer, sp.Basic)
                else sp.Rational(str(answer))
            )
        except (ValueError, sp.SympifyError, TypeError) as exc:
            return Verdict(
                ex.id,
                False,
                f"{ex.id}: {str(answer)[:60]!r} is not an expression this checker reads ({str(exc)[:160]})",
            )
        # the reader's symbols may carry other assumptions: compare by name
        a = a.subs({s: names[str(s)] for s in a.free_symbols if str(s) in names})
        extra = sorted(str(s) for s in a.free_symbols if str(s) not in names)
        if not extra and same_value(a, want, want.free_symbols):
            return Verdict(ex.id, True, f"{ex.id}: right ({str(a)[:80]}).", 0.0)
        why = f"symbols {extra} do not occur in the answer" if extra else "the expressions differ"
        if not extra and same_value(a, -want, want.free_symbols):
            why = "the sign is wrong"
        return Verdict(ex.id, False, f"{ex.id}: " + wrong(why))
    if ex.kind == "choice":
        if isinstance(answer, (bool, np.bool_)):
            return Verdict(ex.id, False, f"{ex.id}: expected one of {list(ex.options)}, got a bool")
        norm = answer
        if isinstance(answer, str):
            norm = ",".join(sorted(p.strip() for p in answer.lower().split(",") if p.strip())) or answer
            for o in ex.options:  # '3' for the option 3.0
                if not isinstance(o, str):
                    try:
                        if float(norm) == o:
                            norm = o
                    except ValueError:
                        pass
        elif isinstance(answer, (list, tuple, set)) and all(isinstance(p, str) for p in answer):
            norm = ",".join(sorted(p.strip().lower() for p in answer)) or "none"
        elif isinstance(answer, numbers.Real):
            norm = float(answer)
        else:
            return Verdict(ex.id, False, f"{ex.id}: expected one of {list(ex.options)}, got a {type(answer).__name__}")
        if norm not in ex.options:
            return Verdict(ex.id, False, f"{ex.id}: {answer!r} is not one of the options {list(ex.options)}")
        if norm == want:
            return Verdict(ex.id, True, f"{ex.id}: right ({norm}{unit if not isinstance(norm, str) else ''}).")
        return Verdict(ex.id, False, f"{ex.id}: " + wrong(f"{norm!r} is not the answer"))
    value, problem = _scalar(answer)
    if problem:
        return Verdict(ex.id, False, f"{ex.id}: expected {problem}" + (f" (in{unit})" if unit else ""))
    if not math.isfinite(value):
        return Verdict(ex.id, False, f"{ex.id}: expected a finite number, got {value}")
    if ex.kind == "integer":
        if value != round(value):
            return Verdict(ex.id, False, f"{ex.id}: expected a whole number, got {value:g}")
        off = int(round(value)) - int(want)
        if off == 0:
            return Verdict(ex.id, True, f"{ex.id}: right ({int(want)}).", 0.0)
        return Verdict(ex.id, False, f"{ex.id}: " + wrong(f"off by {off:+d}"), float(off))
    if ex.kind == "relative":
        if want == 0:
            off = value
            ok = value == 0
        else:
            off = (value - float(want)) / abs(float(want))
            ok = abs(off) <= ex.tolerance
        if ok:
            return Verdict(ex.id, True, f"{ex.id}: right ({value:.4g}{unit}, within {100 * ex.tolerance:g} %).", off)
        return _wrong_verdict(
            ex,
            value,
            float(want),
            unit,
            off,
            wrong(f"{value:.4g}{unit} is {100 * off:+.3g} % off (tolerance {100 * ex.tolerance:g} %)"),
        )
    # digits
    off = value - float(want)
    if abs(off) <= ex.tolerance:
        return Verdict(ex.id, True, f"{ex.id}: right ({value:.3f}, within {ex.tolerance:g} digits).", off)
    if value > 0 and abs(math.log10(value) - float(want)) <= ex.tolerance:
        return Verdict(
            ex.id, False, f"{ex.id}: not right: {value:.4g} is mu itself -- the question asks lg mu = log10(mu).", off
        )
    return _wrong_verdict(
        ex,
        value,
        float(want),
        "",
        off,
        wrong(f"{value:.4g} is {off:+.4g} digits off (tolerance {ex.tolerance:g} digits)"),
    )


def _wrong_verdict(ex: Exercise, value: float, want: float, unit: str, off: float, generic: str) -> Verdict:
    """The verdict of a wrong number: the recorded mistake it matches, named by its hint, or ``generic``."""
    m = _matching_mistake(ex, value, want)
    if m is not None:
        return Verdict(ex.id, False, f"{ex.id}: not right: {value:.4g}{unit} -- {m.hint}.", off)
    return Verdict(ex.id, False, f"{ex.id}: {generic}", off)


def mistake_value(exercise_id: str, name: str) -> float:
    """The value a recorded mistake gives (the exercise's own ``solve`` with the mistake's
    parameters, or the right value with the unit slip or squared); cached per process.

    Parameters
    ----------
    exercise_id : str
    name : str
        A :attr:`Mistake.name` of that exercise.

    Returns
    -------
    float
    """
    ex = EXERCISES[exercise_id]
    m = next((m for m in ex.mistakes if m.name == name), None)
    if m is None:
        raise ValueError(f"name must be one of {[m.name for m in ex.mistakes]}, got {name!r}")
    key = (exercise_id, name)
    if key not in _CACHE:
        want = float(expected(exercise_id))
        if m.factor is not None:
            _CACHE[key] = want * m.factor
        elif m.square:
            _CACHE[key] = want**2
        else:
            _CACHE[key] = float(ex.solve(**{**ex.parameters, **m.changes}))
    return _CACHE[key]


def _matching_mistake(ex: Exercise, value: float, want: float):
    """The recorded mistake whose value the answer matches (within the exercise's tolerance)."""
    for m in ex.mistakes:
        mv = mistake_value(ex.id, m.name)
        close = abs(value - mv) <= ex.tolerance * abs(mv) if ex.kind == "relative" else abs(value - mv) <= ex.tolerance
        if close:
            return m
    return None


def check(exercise_id: str, answer, strict: bool | None = None) -> Verdict:
    """Check a reader's answer: right, or how far off and a hint.

    Parameters
    ----------
    exercise_id : str
        One of :func:`ids` (an unknown id is answered with the list of known ones).
    answer : int, float, str, sympy expression, or a one-element array
        In the exercise's unit (:attr:`Exercise.unit`).
    strict : bool, optional
        Raise :class:`ExerciseError` on a wrong answer; default: True in the book build
        (``GRAVALIGN_STATIC_BOOK=1``), False otherwise.

    Returns
    -------
    Verdict
        ``bool(verdict)`` is True for a right answer; ``verdict.message`` says why (a notebook
        shows it when the cell ends with the call).

    Raises
    ------
    ExerciseError
        A wrong answer with ``strict``.
    """
    if strict is None:
        strict = os.environ.get("GRAVALIGN_STATIC_BOOK") == "1"
    if not isinstance(exercise_id, str) or exercise_id not in EXERCISES:
        v = Verdict(str(exercise_id), False, _unknown(exercise_id))
    elif answer is None:  # the practice notebook's empty answer cell
        ex = EXERCISES[exercise_id]
        return Verdict(
            ex.id,
            False,
            f"{ex.id}: no answer yet -- set `answer` (in{_fmt_unit(ex) or ' the unit asked'}) and run this cell again",
        )
    else:
        v = _judge(EXERCISES[exercise_id], answer)
    if strict and not v.right:
        raise ExerciseError(v.message)
    return v
