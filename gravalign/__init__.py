"""gravalign: INS alignment on a fixed base with 3D gravimetry (Devyatisilny & Chislov).

Public API (the book tells the story behind each piece):

* parameters: :class:`Site`, :class:`Sensors`, :class:`Gnss`, :class:`Experiment`,
  :data:`SENSOR_GRADES`, unit helpers :func:`deg_per_hour`, :func:`mgal`, :func:`micro_g`
* precision: :class:`Precision` (float64 or mpmath digits), :class:`ExactPrecision` (rationals)
* model (eqs. (3)-(6)): :func:`continuous_model`, :func:`variants`, :func:`get_variant`
* discrete model (eqs. (7)-(8)): :func:`discrete_model`, :func:`discretise`, :class:`ModelSchedule`
* filter (eq. (8), Figs. 2-7): :class:`Prior`, :func:`covariance_run`, :func:`filter_data`,
  :func:`rts_smoother`, :func:`monte_carlo`, :func:`run_experiment`

Modules, imported on first use (``import gravalign`` loads neither matplotlib nor sympy):
``kalman``, ``kalman_arb``, ``montecarlo``, ``experiments``, ``simulation`` (nonlinear INS),
``derivation`` (sympy), ``verification``, ``observability``, ``conditioning`` (Fig. 1), ``naive``
(slow independent references), ``sweeps``, ``figures``, ``gallery``, ``widgets``, ``explorer``,
``explorers`` (static interactive figures), ``lessons`` (the chapters' plumbing), and for a real
INS ``aids``, ``rotation``, ``gramian``, ``realins``, ``realins_design``, ``realins_figures``,
``peer`` (the inu comparison); command line: ``python -m gravalign --help``.
"""
from __future__ import annotations

import importlib

from gravalign.params import SENSOR_GRADES, Experiment, Gnss, Sensors, Site, deg_per_hour, mgal, micro_g
from gravalign.precision import FLOAT64, ExactPrecision, Precision
from gravalign.variants import VARIANTS, Variant, get_variant, register_variant
from gravalign.model import ContinuousModel, continuous_model, state_index, state_names
from gravalign.discretisation import DiscreteModel, ModelSchedule, discrete_model, discretise
from gravalign.prior import Prior
from gravalign.kalman import FilterBreakdown, FilterRun, covariance_run, filter_data, rts_smoother

_LAZY_FUNCTIONS = {"monte_carlo": "montecarlo", "run_experiment": "experiments"}
_SUBMODULES = ("kalman", "kalman_arb", "montecarlo", "experiments", "simulation", "derivation", "verification",
               "observability", "conditioning", "naive", "sweeps", "figures", "gallery", "widgets", "explorer",
               "explorers", "lessons", "aids", "rotation", "gramian", "realins", "realins_design", "realins_figures",
               "peer", "validation", "budget", "kalman_linalg", "smoother", "conditioning_arb",
               "conditioning_float64", "observability_exact", "explorer_parts", "explorers_kalman",
               "explorers_design", "gridmap", "plotstyle", "figures_study", "cli", "frames", "sensor_errors", "realins_truth")


def variants() -> dict:
    """Registered model variants: name -> one-line description."""
    return {k: v.description for k, v in VARIANTS.items()}


def __getattr__(name: str):
    if name in _LAZY_FUNCTIONS:
        return getattr(importlib.import_module(f".{_LAZY_FUNCTIONS[name]}", __name__), name)
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'gravalign' has no attribute {name!r}")


__all__ = [
    "Experiment", "Gnss", "Sensors", "Site", "SENSOR_GRADES", "deg_per_hour", "mgal", "micro_g",
    "FLOAT64", "Precision", "ExactPrecision", "VARIANTS", "Variant", "get_variant", "register_variant",
    "variants", "ContinuousModel", "continuous_model", "state_names", "state_index",
    "DiscreteModel", "ModelSchedule", "discretise", "discrete_model",
    "Prior", "FilterBreakdown", "FilterRun", "covariance_run", "filter_data", "rts_smoother",
    "monte_carlo", "run_experiment",
]
__version__ = "0.1.0"
