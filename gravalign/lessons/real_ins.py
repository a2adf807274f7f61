"""Studies of the chapter "Can a real INS weigh the Earth?": its long computations, started together.

The chapter's first cell is one call, :func:`start`: the flow-map check, the design sweeps, the
nonlinear-truth runs and the inu comparison go to the process pool the whole session shares
(:func:`gravalign.gridmap.shared_pool`, both cores) while the chapter reads on; each section then
collects what it needs by name.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from gravalign._params import Experiment
from gravalign.gridmap import shared_pool
from gravalign.realins import (
    TRUTH_CASES,
    aid_table,
    aided_truth,
    design_sweep,
    dwell_sweep,
    inu_comparison,
    realisability,
)

__all__ = ["Studies", "start"]


@dataclass
class Studies:
    """The chapter's computations under way.

    Attributes
    ----------
    exp : Experiment
        The experiment they share.
    jobs : dict
        Name -> future: ``"realisability"``, ``"attitude"`` (the attitude-reference sweep),
        ``"dwell"`` (the dwell sweep), ``"peer"`` (inu, 2 h, height aided) and each label of
        :data:`~gravalign.realins.TRUTH_CASES`.
    """

    exp: Experiment
    jobs: dict = field(default_factory=dict)

    def result(self, name: str):
        """The result of job ``name`` (waits for it).

        Parameters
        ----------
        name : str
            A key of :attr:`jobs`.

        Returns
        -------
        object
            What the study returns.
        """
        if name not in self.jobs:
            raise ValueError(f"name must be one of {sorted(self.jobs)}, got {name!r}")
        return self.jobs[name].result()

    def truth_runs(self) -> dict:
        """Label -> :class:`~gravalign.experiments.KalmanResult` of every nonlinear-truth case."""
        return {lab: self.result(lab) for lab, *_ in TRUTH_CASES}

    def aid_table(self, **kw):
        """:func:`gravalign.realins.aid_table` of :attr:`exp` on the shared pool (keywords passed on)."""
        return aid_table(self.exp, executor=shared_pool(), **kw)


def start(exp: Experiment | None = None) -> Studies:
    """Start the chapter's long computations on the shared pool.

    Parameters
    ----------
    exp : Experiment, optional
        Default ``Experiment.paper()``.

    Returns
    -------
    Studies
    """
    exp = exp or Experiment.paper()
    pool = shared_pool()
    jobs = {"realisability": pool.submit(realisability, exp), "attitude": pool.submit(design_sweep, exp),
            "dwell": pool.submit(dwell_sweep, exp), "peer": pool.submit(inu_comparison, 2.0, height_aided=True)}
    jobs.update({lab: pool.submit(aided_truth, exp, var, grav, cfg, 3.0) for lab, var, grav, cfg in TRUTH_CASES})
    return Studies(exp, jobs)
