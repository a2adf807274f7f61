"""The nonlinear Monte Carlo of a stated design through the sweep engine (the seeds of
:func:`gravalign.realins.monte_carlo_point` as the ``"montecarlo"`` study).
"""

from __future__ import annotations

import numpy as np

from gravalign.case import G_NAMES, Case
from gravalign.realins import MonteCarlo, monte_carlo_cost, summarise
from gravalign.validation import check_count


def confirm_design(
    case: Case, seeds: int = 100, first_seed: int = 1000, target: float | None = None, executor=None, progress=False
) -> MonteCarlo:
    """The nonlinear Monte Carlo of a stated design through the sweep engine (module docstring).

    Parameters
    ----------
    case : Case
        The design as stated (reference at its stated sigma, the stated errors), full horizon.
    seeds : int
        Number of seeds, in [2, 100000]; seed i is ``first_seed + 4 i`` (each uses four).
    first_seed : int
        In [0, 2^60].
    target : float, optional
        The design's target, m/s^2 (recorded).
    executor : None, "processes", Executor, dask Client or address
        As :func:`gravalign.studies.run_study`: every engine gives the same numbers.
    progress : bool or callable
        As :func:`gravalign.studies.run_study` (default quiet).

    Returns
    -------
    MonteCarlo
    """
    from gravalign.studies import run_study

    monte_carlo_cost(case)  # checks the case (a derived variant, 3D) before any work
    seeds = check_count("seeds", seeds, minimum=2, maximum=100_000)
    first_seed = check_count("first_seed", first_seed, minimum=0, maximum=2**60)
    ss = [first_seed + 4 * i for i in range(seeds)]
    ds = run_study("montecarlo", {"seed": [float(s) for s in ss]}, base=case, executor=executor, progress=progress)
    err = np.stack([ds[f"error_{n}"].values for n in G_NAMES], axis=1)
    claimed = [float(np.nanmax(ds[f"sigma_{n}"].values)) for n in G_NAMES]
    failed = tuple(str(m) for m in ds["error"].values if str(m))
    return summarise(ss, err, claimed, case.hours, target, failed, case.setup())
