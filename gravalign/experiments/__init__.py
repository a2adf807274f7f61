"""The paper's Kalman experiment and the studies built on it that more than one page, test or
figure calls, each a function returning a frozen dataclass (figures only draw them).

Parts (private): ``_paper`` (:func:`run_experiment` -- Figs. 2-7: one seeded realisation of the
paper's experiment and its filter, the truth from the linear model (8) or from the nonlinear
simulator --, and :func:`schuler_study` -- what eq. (5) removes), ``_sweeps`` (parameter sweeps
of the experiment over any ``concurrent.futures.Executor``: sigma at the horizon per point, over
latitude and over sensor grade; :func:`g_sigma`, sigma(g) after K cycles).  For studies over
grids of named parameters, with labelled results and failure handling, see
:mod:`gravalign.studies`.
"""

from gravalign.experiments._paper import TRUTHS, KalmanResult, SchulerStudy, run_experiment, schuler_study
from gravalign.experiments._sweeps import SweepPoint, g_sigma, grade_sweep, latitude_sweep, sigma_at_horizon, sweep

__all__ = [
    "KalmanResult",
    "run_experiment",
    "SchulerStudy",
    "schuler_study",
    "TRUTHS",
    "SweepPoint",
    "sigma_at_horizon",
    "sweep",
    "latitude_sweep",
    "grade_sweep",
    "g_sigma",
]
