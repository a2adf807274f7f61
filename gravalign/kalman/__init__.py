"""Kalman filtering of eq. (8): the covariance run in several numerical forms, the data filter,
the RTS smoother and seeded Monte Carlo.

Parts (private): ``_run`` (:func:`covariance_run`, :func:`filter_data`), ``_result``
(:class:`FilterRun`), ``_forms`` (the table of forms, :func:`register_form` and :func:`estimate_run`,
the cost of a run as its form's row declares it), ``_sqrt`` (the square-root form),
``_covariance`` (the conventional and Joseph forms), ``_linalg`` (factors, QR, gains, the test of
S, the float64 forms' cost model), ``_arb`` (the Arb reference form ``mpNN``), ``_prior_limits``
(data or prior: the marks), ``_smoother`` (RTS), ``_montecarlo``.  Each form's module holds its run
function and its cost, and its row in ``FORMS`` names both.
"""

from gravalign.kalman._arb import arb_run, parse_mp_form
from gravalign.kalman._forms import FLOAT64_FORMS, FORMS, Form, estimate_run, parse_form, register_form
from gravalign.kalman._linalg import (
    S_RCOND_MIN,
    FilterBreakdown,
    FloatSegment,
    float_segments,
    innovation_rcond,
    psd_factor,
)
from gravalign.kalman._montecarlo import MonteCarloResult, monte_carlo, simulate_linear
from gravalign.kalman._prior_limits import (
    INITIAL_GROUPS,
    PRIOR_SCALE,
    PRIOR_THRESHOLD,
    PriorLimits,
    marks_from_runs,
    prior_limits,
)
from gravalign.kalman._result import FilterRun
from gravalign.kalman._run import covariance_run, filter_data
from gravalign.kalman._smoother import rts_smoother

__all__ = [
    "FLOAT64_FORMS",
    "FORMS",
    "FilterBreakdown",
    "FilterRun",
    "FloatSegment",
    "Form",
    "INITIAL_GROUPS",
    "MonteCarloResult",
    "PRIOR_SCALE",
    "PRIOR_THRESHOLD",
    "PriorLimits",
    "S_RCOND_MIN",
    "arb_run",
    "covariance_run",
    "estimate_run",
    "filter_data",
    "float_segments",
    "innovation_rcond",
    "marks_from_runs",
    "monte_carlo",
    "parse_form",
    "parse_mp_form",
    "prior_limits",
    "psd_factor",
    "register_form",
    "rts_smoother",
    "simulate_linear",
]
