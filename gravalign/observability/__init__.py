"""Observability of the alignment-gravimetry problem (the paper's solvability claim).

Parts (private): ``_krylov`` (the rank of the Krylov operator at chosen digits, singular values),
``_exact`` (exact rational ranks and the latitude minor), ``_gramian`` (aided and turned,
time-varying models, and what a Gramian costs: :func:`estimate_gramian`).
"""

from gravalign.observability._exact import ExactRank, exact_rank, latitude_minor
from gravalign.observability._gramian import (
    GramianResult,
    estimate_gramian,
    exact_aided_rank,
    gramian_observability,
)
from gravalign.observability._krylov import (
    RETRY_DPS_MAX,
    ObservabilityResult,
    PoleWarning,
    krylov_operator,
    observability,
    smallest_singular_values,
    tau_range,
)

__all__ = [
    "ExactRank",
    "GramianResult",
    "ObservabilityResult",
    "PoleWarning",
    "RETRY_DPS_MAX",
    "estimate_gramian",
    "exact_aided_rank",
    "exact_rank",
    "gramian_observability",
    "krylov_operator",
    "latitude_minor",
    "observability",
    "smallest_singular_values",
    "tau_range",
]
