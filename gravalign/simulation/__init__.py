"""The nonlinear INS on a fixed base, its sensor errors, and the check of the linear model against it.

Parts (private): ``_ins`` (:func:`simulate`: checks, the RK4 loop, the recorder and the noises),
``_dynamics`` (the truth of the base and the IMU, the right-hand side of the INS/truth ODE),
``_sensor_errors``, ``_from_prior`` (:func:`simulate_from_prior`: one truth drawn from a prior,
the filters' nonlinear truth), ``_verification`` (convergence study, flow-map Jacobian).
"""

from gravalign.simulation._from_prior import simulate_from_prior
from gravalign.simulation._ins import (
    GRAVITY_MODES,
    REALISABLE,
    VARIANT_OF_GRAVITY,
    SimulationResult,
    simulate,
    simulate_cost,
)
from gravalign.simulation._sensor_errors import SensorErrors, linear_state, markov_sensor_errors
from gravalign.simulation._verification import REFERENCE_ERRORS, ConvergenceStudy, convergence_study, flow_jacobian

__all__ = [
    "ConvergenceStudy",
    "GRAVITY_MODES",
    "REALISABLE",
    "REFERENCE_ERRORS",
    "SensorErrors",
    "SimulationResult",
    "VARIANT_OF_GRAVITY",
    "convergence_study",
    "flow_jacobian",
    "linear_state",
    "markov_sensor_errors",
    "simulate",
    "simulate_cost",
    "simulate_from_prior",
]
