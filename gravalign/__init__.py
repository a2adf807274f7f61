"""gravalign: INS alignment on a fixed base with 3D gravimetry (Devyatisilny & Chislov).

This package's namespace is the model, eqs. (1)-(8): the parameters, precision, variants, the
continuous and discrete model and the prior. Every other idea is a module or a subpackage of its
own, imported on first use (``import gravalign`` loads neither matplotlib nor sympy nor plotly):

=================  ==========================================================================
``units``          units and constants (``MGAL`` = m/s^2 per mGal, ``ARCSEC`` = rad per arcsec)
``validation``     the checks of every user-given value and the ranges table
``budget``         the limits, the refusal over them, the calibrations the estimates share
``aids``           attitude / azimuth references (extra measurement rows and bias states)
``rotation``       IMU indexing schedules (time-varying models)
``case``           one filter case: every entry point builds its run from a ``Case``
``kalman``         the filter of eq. (8) in every form, data filter, smoother, Monte Carlo
``observability``  ranks: Krylov at chosen digits, exact rationals, Gramians of turned models
``conditioning``   Fig. 1: mu(N) certified in Arb, and in float64
``simulation``     the nonlinear INS, its sensor errors, the linearisation check
``experiments``    the paper's Kalman experiment (Figs. 2-7), the Schuler study, sweeps over an executor
``realins``        can a real INS weigh the Earth: realisable models, aids, design, the peer
``derivation``     eqs. (3)-(4) derived with sympy
``naive``          slow independent references (tests and benchmarks)
``figures``        every figure of the book (matplotlib)
``explorers``      interactive figures: static (plotly) and live (ipywidgets)
``gridmap``        a function mapped over a parameter grid on worker processes
``lessons``        the chapters' plumbing, one module per chapter
``table``          the one table type: headers, rows and formats, shown as Markdown
``output``         writing output safely: checked first, whole or absent, never deleting others' files
``cli``            the command line, ``python -m gravalign --help``
=================  ==========================================================================

Private core (the model's parts, each imported by any module of the package): ``_params``
(:class:`Experiment`, sites and sensors), ``_frames`` (frames, state names, :func:`columns`),
``_model`` (the continuous model, eqs. (1)-(7)), ``_discretisation`` (Phi and Qd over a step),
``_variants`` (the model variants), ``_precision`` (float64, mpmath, Arb, exact), ``_arb`` (Arb
matrices), ``_lapack`` (small symmetric eigenproblems), ``_prior`` (:class:`Prior`),
``_optional`` (optional imports naming their extra).

Examples
--------
>>> import gravalign as ga
>>> dm = ga.discrete_model(ga.Experiment.paper())
>>> dm.Phi.shape, dm.H.shape
((18, 18), (6, 18))
"""

from __future__ import annotations

import importlib as _importlib
import sys as _sys

if _sys.argv[:1] == ["-m"]:  # ``python -m gravalign ...``: Ctrl-C during the start-up imports (which
    # come before any code of the command line can catch it) exits 130 with one line, no
    # traceback; gravalign.cli.main puts Python's own handler back once it runs
    import signal as _signal

    def _interrupted_while_starting(signum, frame):
        import os

        _sys.stderr.write("interrupted: stopped by Ctrl-C while starting; no result written\n")
        _sys.stderr.flush()
        os._exit(130)

    _signal.signal(_signal.SIGINT, _interrupted_while_starting)

from gravalign._discretisation import (
    AnyModel,
    DiscreteModel,
    ModelSchedule,
    as_schedule,
    discrete_model,
    discretise,
    expm,
    noise_factor,
)
from gravalign._frames import (
    DELETED_2D_MEAS,
    DELETED_2D_NOISE,
    DELETED_2D_STATES,
    MEAS_NAMES_3D,
    NOISE_NAMES_3D,
    STATE_NAMES_3D,
    check_orientation,
    columns,
    fixed_base_vectors,
    skew,
    state_index,
    state_names,
)
from gravalign._model import ContinuousModel, continuous_model
from gravalign._params import SENSOR_GRADES, SURFACE_GRAVITY_RANGE, Experiment, Gnss, Sensors, Site, check_experiment
from gravalign._precision import (
    FLOAT64,
    WORK_DIGITS_MAX,
    ExactPrecision,
    Precision,
    from_mp_matrix,
    pythagorean_latitude,
    to_float,
    to_mp_matrix,
    working_digits,
)
from gravalign._prior import PRIOR_RANGES, Prior
from gravalign._variants import VARIANTS, Variant, get_variant, register_variant

#: the modules and subpackages of the package, imported on first attribute access
SUBMODULES = (
    "units",
    "validation",
    "budget",
    "aids",
    "rotation",
    "case",
    "kalman",
    "observability",
    "conditioning",
    "simulation",
    "experiments",
    "studies",
    "realins",
    "derivation",
    "naive",
    "imu_errors",
    "gravity",
    "figures",
    "explorers",
    "report",
    "gridmap",
    "lessons",
    "table",
    "output",
    "cli",
)


def variants() -> dict:
    """Registered model variants.

    Returns
    -------
    dict
        Variant name -> one-line description.
    """
    return {k: v.description for k, v in VARIANTS.items()}


def __getattr__(name: str):
    if name in SUBMODULES:
        return _importlib.import_module(f"gravalign.{name}")
    raise AttributeError(f"module 'gravalign' has no attribute {name!r}")


__all__ = [
    "AnyModel",
    "DiscreteModel",
    "ModelSchedule",
    "as_schedule",
    "discrete_model",
    "discretise",
    "expm",
    "noise_factor",
    "DELETED_2D_MEAS",
    "DELETED_2D_NOISE",
    "DELETED_2D_STATES",
    "MEAS_NAMES_3D",
    "NOISE_NAMES_3D",
    "STATE_NAMES_3D",
    "check_orientation",
    "columns",
    "fixed_base_vectors",
    "skew",
    "state_index",
    "state_names",
    "ContinuousModel",
    "continuous_model",
    "SENSOR_GRADES",
    "SURFACE_GRAVITY_RANGE",
    "Experiment",
    "Gnss",
    "Sensors",
    "Site",
    "check_experiment",
    "FLOAT64",
    "WORK_DIGITS_MAX",
    "ExactPrecision",
    "Precision",
    "from_mp_matrix",
    "pythagorean_latitude",
    "to_float",
    "to_mp_matrix",
    "working_digits",
    "PRIOR_RANGES",
    "Prior",
    "VARIANTS",
    "Variant",
    "get_variant",
    "register_variant",
    "variants",
    "SUBMODULES",
]
__version__ = "0.2.0"  #: the one version (pyproject.toml reads it; ``gravalign --version``)
