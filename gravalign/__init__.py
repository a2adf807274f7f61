"""gravalign: INS alignment on a fixed base with 3D gravimetry (Devyatisilny & Chislov).

Public API (see the book for the story behind each piece):

* parameters: :class:`Site`, :class:`Sensors`, :class:`Gnss`, :class:`Experiment`
* precision: :class:`Precision` (float64 or mpmath digits), :class:`ExactPrecision` (rationals)
* model (eqs. (3)-(6)): :func:`continuous_model`, :func:`variants`, :func:`get_variant`
* discretisation (eqs. (7)-(8)): :func:`discretise`
* modules: ``simulation`` (nonlinear INS), ``derivation`` (sympy; imported on demand),
  ``verification``, ``observability``, ``conditioning`` (Fig. 1), ``filters`` (eq. (8), Figs. 2-7),
  ``sweeps``, ``figures``, ``widgets``; command line: ``python -m gravalign --help``
"""
from .params import Experiment, Gnss, Sensors, Site, deg_per_hour, mgal, micro_g
from .precision import FLOAT64, ExactPrecision, Precision
from .variants import VARIANTS, Variant, get_variant, register_variant
from .model import ContinuousModel, continuous_model, state_names, state_index
from .discretisation import DiscreteModel, discretise
from . import figures, filters, observability, conditioning, widgets, simulation, sweeps, verification


def variants() -> dict:
    """Registered model variants: name -> one-line description."""
    return {k: v.description for k, v in VARIANTS.items()}


__all__ = [
    "Experiment", "Gnss", "Sensors", "Site", "deg_per_hour", "mgal", "micro_g",
    "FLOAT64", "Precision", "ExactPrecision", "VARIANTS", "Variant", "get_variant", "register_variant",
    "variants", "ContinuousModel", "continuous_model", "state_names", "state_index",
    "DiscreteModel", "discretise",
    "figures", "filters", "observability", "conditioning", "widgets", "simulation", "sweeps",
    "verification",
]
__version__ = "0.1.0"
