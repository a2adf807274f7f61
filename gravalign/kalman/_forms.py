"""The table of filter forms: the one place that names them.

A form is one module (its run function and its cost) plus one row here (or a row given to
:func:`register_form`). :func:`~gravalign.kalman.covariance_run` dispatches through the table and
:func:`estimate_run` asks the row for the cost; the command line's ``--form`` help and its
validation, Monte Carlo's choice of a float64 form and the chapters read it too. ``mpNN`` (the Arb
reference at NN digits) is the one parametrised family: :func:`parse_form` turns its name into digits.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from gravalign.kalman._arb import _arb_cost, _mp_tail, arb_run, parse_mp_form
from gravalign.kalman._covariance import _covariance_cost, _run_covariance
from gravalign.kalman._sqrt import _run_sqrt, _sqrt_cost
from gravalign.validation import check_count, check_flag


@dataclass(frozen=True)
class Form:
    """One filter form.

    Attributes
    ----------
    name : str
        What ``form=`` takes (``mp`` stands for the family ``mpNN``).
    description : str
        One line for help texts.
    float64 : bool
        Runs in float64 and can keep gains (``keep=True``: data filter, smoother, Monte Carlo).
    run : callable
        ``run(sch, segs, seq, P0, steps, keep, health, on_failure, progress) -> FilterRun`` for the
        float64 forms; ``run(schedule, P0, steps, form, progress, on_failure)`` for ``mp``.
    cost : callable
        ``cost(n, m, steps, keep, digits) -> (seconds, nbytes)``: the estimated time (s) and peak
        memory (bytes) of a run of ``steps`` cycles with ``n`` states and ``m`` residuals
        (``keep``: gains and covariances stored; ``digits``: NN of ``mpNN``, None for the other
        forms), checked against the limits before the run (:func:`estimate_run`,
        :func:`gravalign.budget.check_budget`).
    """

    name: str
    description: str
    float64: bool
    run: Callable
    cost: Callable


def _conventional(*args):
    return _run_covariance(*args, form="conventional")


def _joseph(*args):
    return _run_covariance(*args, form="joseph")


def _conventional_cost(n, m, steps, keep, digits):
    return _covariance_cost(n, m, steps, keep, digits, form="conventional")


def _joseph_cost(n, m, steps, keep, digits):
    return _covariance_cost(n, m, steps, keep, digits, form="joseph")


#: name -> Form, in the order help texts list them
FORMS = {
    "sqrt": Form(
        "sqrt", "square-root covariance filter, QR array form (float64; the default)", True, _run_sqrt, _sqrt_cost
    ),
    "joseph": Form("joseph", "P+ = (I - K H) P- (I - K H)^T + K R K^T (float64)", True, _joseph, _joseph_cost),
    "conventional": Form("conventional", "P+ = (I - K H) P- (float64)", True, _conventional, _conventional_cost),
    "mp": Form(
        "mp",
        "Joseph form in Arb ball arithmetic at NN digits: mpNN, NN in [16, 1000]; mp = mp50",
        False,
        arb_run,
        _arb_cost,
    ),
}

#: the float64 forms built in (they keep gains); :func:`parse_form` reads :data:`FORMS` at each
#: call, so a form added by :func:`register_form` is taken wherever a float64 form is (though not
#: listed here)
FLOAT64_FORMS = tuple(k for k, f in FORMS.items() if f.float64)


def register_form(form: Form) -> Form:
    """Add a filter form to :data:`FORMS` (its name must be new).

    The form's module holds its run function and its cost; this row is all the rest of the
    package needs: :func:`~gravalign.kalman.covariance_run`, :func:`estimate_run`, the command
    line's ``--form`` and every case accept the name from then on.

    Parameters
    ----------
    form : Form
        The new row: a float64 form (``float64=True``; the run function takes the arguments of the
        float64 forms, see :class:`Form`); its name a new one, not ``mp...`` (the Arb family's).

    Returns
    -------
    Form
        ``form``.

    Examples
    --------
    >>> f = register_form(Form("copy", "the square-root form again", True, FORMS["sqrt"].run, FORMS["sqrt"].cost))
    >>> parse_form("copy")[0] is f
    True
    >>> del FORMS["copy"]
    """
    if not isinstance(form, Form):
        raise ValueError(
            "form must be a Form (gravalign.kalman.Form(name, description, float64, run, cost)), "
            f"got {type(form).__name__}"
        )
    if not isinstance(form.name, str) or not form.name.isidentifier():
        raise ValueError(f"form.name must be a name (letters, digits, _), got {form.name!r:.40}")
    if form.name in FORMS or form.name.startswith("mp"):
        raise ValueError(f"form {form.name!r} is already registered (or names the Arb family mpNN)")
    if form.float64 is not True:
        raise ValueError(f"form.float64 must be True (a registered form runs in float64), got {form.float64!r:.40}")
    if not isinstance(form.description, str):
        raise ValueError(f"form.description must be a string, got {form.description!r:.40}")
    for what in ("run", "cost"):
        if not callable(getattr(form, what)):
            raise ValueError(f"form.{what} must be callable, got {getattr(form, what)!r:.40}")
    FORMS[form.name] = form
    return form


def parse_form(form, float64_only: bool = False, why: str = "") -> tuple[Form, int | None]:
    """The table row of a form name, and its digits for ``mpNN``.

    Parameters
    ----------
    form : str
        A name of :data:`FORMS` other than ``mp``, or ``mpNN``.
    float64_only : bool
        Refuse the Arb forms (callers that need gains).
    why : str
        Why float64 only, for the message.

    Returns
    -------
    (Form, int or None)
        The row and, for ``mpNN``, the digits NN.

    Examples
    --------
    >>> parse_form("mp80")[1]
    80
    >>> parse_form("sqrt")[0].float64
    True
    """
    float64_only = check_flag("float64_only", float64_only)
    float64 = tuple(k for k, f in FORMS.items() if f.float64)
    allowed = float64 if float64_only else float64 + ("mpNN",)
    msg = f"form must be {'a float64 form, ' if float64_only else ''}one of {', '.join(map(repr, allowed))}" + (
        f" ({why})" if why else ""
    )
    if not isinstance(form, str):
        raise ValueError(f"{msg}, got {form!r}")
    if form in float64:
        return FORMS[form], None
    if not float64_only and _mp_tail(form) is not None:
        return FORMS["mp"], parse_mp_form(form)
    raise ValueError(f"{msg}, got {form!r}")


def estimate_run(n: int, m: int, steps: int, form: str, keep: bool) -> tuple[float, float]:
    """Estimated time (s) and peak memory (bytes) of :func:`~gravalign.kalman.covariance_run`.

    The cost the form's row declares (:attr:`Form.cost`): for the float64 forms the per-step
    cost measured on this machine once per process (the paper's 18-state model) plus its
    set-up, scaled as (n/18)^3 (at least 0.3 of it, the per-step overhead); for the Arb
    reference the same at 50 digits scaled by (1 + digits/100) / 1.5; a run that would exceed
    the time limit even at the fastest per-step cost ever seen is estimated from that floor,
    without calibrating, so a refusal answers at once.  Memory: sigma (K+1, n) doubles and the
    schedule index, plus with ``keep`` two (n, n) covariances and an (n, m) gain per step.

    Parameters
    ----------
    n, m : int
        States, residuals.
    steps : int
        Cycles K.
    form : str
        A name of :data:`FORMS`, or ``mpNN`` for the reference.
    keep : bool
        Whether P-/P+ and the gains are stored.

    Returns
    -------
    (seconds, nbytes) : tuple of float
    """
    n = check_count("n", n, minimum=1, maximum=10**5)
    m = check_count("m", m, minimum=1, maximum=10**5)
    steps = check_count("steps", steps, minimum=0)
    row, digits = parse_form(form)
    keep = check_flag("keep", keep)
    return row.cost(n, m, steps, keep, digits)
