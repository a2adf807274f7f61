"""Fig. 1: the condition number mu(N) of the least-squares operator of eq. (7).

Parts (private): ``_curve`` (:func:`condition_curve`, the certified enclosure), ``_arb`` (the Arb
Gram update and its certification), ``_float64`` (the float64 algorithms beside it), ``_cost``
(what a curve costs: :func:`estimate_cost`, :func:`estimate_pass`).
"""

from gravalign.conditioning._arb import N_MAX, PrecisionLost, gram_blocks
from gravalign.conditioning._cost import estimate_cost, estimate_pass
from gravalign.conditioning._curve import ConditioningResult, condition_curve, mu_enclosure, parse_N, spec_range
from gravalign.conditioning._float64 import (
    LG_MU_FLOAT64_MAX,
    STACK_N_MAX,
    Float64Condition,
    float64_condition,
    stacked_operator,
)

__all__ = [
    "ConditioningResult",
    "Float64Condition",
    "LG_MU_FLOAT64_MAX",
    "N_MAX",
    "PrecisionLost",
    "STACK_N_MAX",
    "condition_curve",
    "estimate_cost",
    "estimate_pass",
    "float64_condition",
    "gram_blocks",
    "mu_enclosure",
    "parse_N",
    "spec_range",
    "stacked_operator",
]
