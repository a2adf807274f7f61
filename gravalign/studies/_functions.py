"""The study functions a sweep maps over its grid: sigma at the horizon, the design solve, the
conditioning curve.  Each takes a :class:`~gravalign.case.Case` and keywords and returns a dict
of named outputs (floats, strings or 1-D arrays along an extra dimension); each declares its units
and its cost (seconds of one point, from the costs the filter forms and Fig. 1 declare:
:func:`gravalign.kalman.estimate_run`, :func:`gravalign.conditioning.estimate_cost`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gravalign.case import G_NAMES, Case

#: SI unit of a state group (the name without its axis digit)
STATE_UNITS = {
    "dq": "m",
    "dp": "m/s",
    "beta": "rad",
    "g": "m/s^2",
    "v": "rad/s",
    "f": "m/s^2",
    "ba": "rad",
    "bz": "rad",
    "bm": "rad",
    "ca": "rad",
    "cz": "rad",
    "sa": "1",
    "sg": "1",
    "cq": "m",
}


@dataclass(frozen=True)
class Study:
    """One study function of :data:`STUDIES`.

    Attributes
    ----------
    name : str
        Its name (``run_study(study=...)``, ``--study``).
    description : str
        One line.
    run : callable
        ``run(case, **kwargs) -> dict`` of outputs.
    cost : callable
        ``cost(case, **kwargs) -> float``: estimated seconds of one point.
    defaults : dict
        Keyword defaults.
    units : dict
        Output name -> unit (outputs not named: see :data:`STATE_UNITS`).
    extra_dims : dict
        Output name -> (dimension name, coordinate function of the keywords).
    """

    name: str
    description: str
    run: object
    cost: object
    defaults: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    extra_dims: dict = field(default_factory=dict)


def _run_cost(case: Case, runs: float = 1.0) -> float:
    from gravalign.kalman import estimate_run

    return runs * estimate_run(case.n_states, 6, case.steps, case.form, False)[0]


def _sigma(case: Case) -> dict:
    done = case.run()
    return {f"sigma_{n}": float(s) for n, s in zip(done.run.state_names, done.run.sigma[-1])}


def _design(case: Case, target: float = 1e-6, margin: float = 0.0, headroom: float = 0.0) -> dict:
    from gravalign.realins import solve_attitude_sigma

    sol = solve_attitude_sigma(case=case, target=target, margin=margin, headroom=bool(headroom))
    nan = float("nan")
    tight = sol.tightest
    out = {
        "reachable": float(sol.reachable),
        "attitude_sigma": nan if sol.attitude_sigma is None else float(sol.attitude_sigma),
        "stated_sigma": nan if sol.stated_sigma is None else float(sol.stated_sigma),
        "limiting": sol.limiting,
        "limiting_source": "not computed" if sol.limiting_source is None else sol.limiting_source,
        "least_headroom": nan if tight is None else float(tight[1]),
        "knife_edge": nan if sol.knife_edge is None else float(sol.knife_edge),
        "prior_limited": float(sol.prior_limited.get(sol.limiting, False)),
        "runs": float(sol.runs),
    }
    out.update({f"sigma_{n}": float(v) for n, v in zip(G_NAMES, sol.sigma_g)})
    return out


def _design_cost(case: Case, target: float = 1e-6, margin: float = 0.0, headroom: float = 0.0) -> float:
    from gravalign.case import design_runs

    return _run_cost(case, design_runs(len(case.sources()) + 1, True, bool(headroom)))


def _montecarlo(case: Case, seed: float = 0.0) -> dict:
    from gravalign.realins import monte_carlo_point

    return monte_carlo_point(case, seed)


def _montecarlo_cost(case: Case, seed: float = 0.0) -> float:
    from gravalign.realins import monte_carlo_cost

    return monte_carlo_cost(case)


def _n_values(N):
    from gravalign.conditioning import parse_N, spec_range

    r = spec_range(N) if isinstance(N, str) else None
    return list(r) if r is not None else list(parse_N(N) if isinstance(N, str) else N)


def _conditioning(case: Case, N="2:2000:100", dps: int = 50) -> dict:
    from gravalign.conditioning import condition_curve

    res = condition_curve(case.exp.replace(variant=case.variant), N=_n_values(N), h=case.exp.h, dps=dps)
    return {"lg_mu": np.asarray(res.original, float), "lg_mu_normalised": np.asarray(res.normalised, float)}


def _conditioning_cost(case: Case, N="2:2000:100", dps: int = 50) -> float:
    from gravalign.conditioning import estimate_cost

    return estimate_cost(_n_values(N), dps)


#: name -> Study
STUDIES = {
    "sigma": Study(
        "sigma", "sigma of every state at the horizon (one covariance run)", _sigma, lambda case: _run_cost(case)
    ),
    "design": Study(
        "design",
        "the design solver: the largest attitude-reference sigma meeting the target",
        _design,
        _design_cost,
        defaults={"target": 1e-6, "margin": 0.0, "headroom": 0.0},
        units={
            "reachable": "1",
            "attitude_sigma": "rad",
            "stated_sigma": "rad",
            "limiting": "",
            "limiting_source": "",
            "least_headroom": "1",
            "knife_edge": "1",
            "prior_limited": "1",
            "runs": "1",
            **{f"sigma_{n}": "m/s^2" for n in G_NAMES},
        },
    ),
    "montecarlo": Study(
        "montecarlo",
        "one seed of the nonlinear Monte Carlo of a design: the error of g1..3 at the horizon",
        _montecarlo,
        _montecarlo_cost,
        defaults={"seed": 0.0},
        units={**{f"error_{n}": "m/s^2" for n in G_NAMES}, **{f"sigma_{n}": "m/s^2" for n in G_NAMES}},
    ),
    "conditioning": Study(
        "conditioning",
        "lg mu(N) of the operator of eq. (7) (Fig. 1), h = the case's step",
        _conditioning,
        _conditioning_cost,
        defaults={"N": "2:2000:100", "dps": 50},
        units={"lg_mu": "1", "lg_mu_normalised": "1"},
        extra_dims={"lg_mu": ("N", _n_values), "lg_mu_normalised": ("N", _n_values)},
    ),
}


def unit_of(study: Study, name: str) -> str:
    """The unit of an output (a state's sigma by its group)."""
    if name in study.units:
        return study.units[name]
    if name.startswith("sigma_"):
        return STATE_UNITS.get(name[6:].rstrip("123"), "")
    return ""
