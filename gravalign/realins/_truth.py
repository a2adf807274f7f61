"""The real-INS chapter against the nonlinear simulator.

* :func:`realisability` -- which gravity mechanisation a real INS can implement and which model
  variant its flow map matches;
* :func:`aided_truth` -- one filter run of :func:`gravalign.realins.run_config` against the
  nonlinear simulator, aided and turned (the cases are :data:`gravalign.realins.TRUTH_CASES`).

:mod:`gravalign.realins` re-exports both; this module imports it only inside :func:`aided_truth`.

Units: SI.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gravalign._frames import columns
from gravalign._model import continuous_model
from gravalign._params import Experiment, check_experiment
from gravalign._prior import Prior
from gravalign._variants import VARIANTS
from gravalign.aids import check_aids
from gravalign.experiments import KalmanResult
from gravalign.kalman import filter_data
from gravalign.realins._configs import AidConfig, check_config, config_case, run_config
from gravalign.rotation import parse_rotation
from gravalign.simulation import (
    GRAVITY_MODES,
    REALISABLE,
    REFERENCE_ERRORS,
    flow_jacobian,
    linear_state,
    simulate_from_prior,
)
from gravalign.table import Table
from gravalign.validation import RANGES, check_choice, check_choices, check_count, check_positive, check_range

if TYPE_CHECKING:
    from gravalign.realins._configs import AidConfig


@dataclass(frozen=True)
class Realisability:
    """Flow-map check of each gravity mechanisation against each variant.

    Attributes
    ----------
    modes : tuple of str
        Gravity mechanisations of the simulator.
    variants : tuple of str
        Linear model variants compared.
    error : (len(modes), len(variants)) array
        max ``|A_sim - expm(F tau)|`` / max ``|expm(F tau)|`` over the column-scaled flow
        Jacobians.
    realisable : dict
        mode -> bool (what the INS must know).
    needs : dict
        mode -> what it uses.
    matched : dict
        mode -> variant of smallest error.
    tau : float
        Flow-map horizon, s.
    """

    modes: tuple
    variants: tuple
    error: np.ndarray
    realisable: dict
    needs: dict
    matched: dict
    tau: float

    def table(self) -> Table:
        """One row per mechanisation: what it needs, realisable, flow-map error per variant.

        Returns
        -------
        Table
            Mechanisation, what it uses, realisable, the error against each variant, the match.
        """
        head = ("mechanisation", "uses", "realisable") + tuple(f"vs `{v}`" for v in self.variants) + ("matches",)
        rows = [
            [f"`{m}`", self.needs[m], "yes" if self.realisable[m] else "**no**"]
            + [f"{e:.1e}" for e in self.error[i]]
            + [f"`{self.matched[m]}`"]
            for i, m in enumerate(self.modes)
        ]
        return Table(head, rows)

    def markdown(self) -> str:
        """:meth:`table` as Markdown.

        Returns
        -------
        str
            A Markdown table.
        """
        return self.table().markdown()


def realisability(
    exp: Experiment | None = None, tau: float = 300.0, variants=("derived", "derived-gradient", "derived-tilt")
) -> Realisability:
    """Which linear model each gravity mechanisation of the simulator follows (flow map over tau).

    Parameters
    ----------
    exp : Experiment, optional
        Default :meth:`gravalign.Experiment.paper`.
    tau : float
        Flow-map horizon, s.
    variants : sequence of str
        Linear model variants compared.

    Returns
    -------
    Realisability
        Errors (len(modes), len(variants)) and the matched variant of each mechanisation.
    """
    import scipy.linalg

    exp = Experiment.paper() if exp is None else check_experiment(exp)
    tau = check_range("tau", tau, *RANGES["h"])
    variants = check_choices("variants", variants, tuple(VARIANTS))
    scale = np.abs(linear_state(None, **REFERENCE_ERRORS))
    err = np.empty((len(GRAVITY_MODES), len(variants)))
    for i, mode in enumerate(GRAVITY_MODES):
        A, _ = flow_jacobian(exp, tau, gravity=mode)
        for j, v in enumerate(variants):
            Phi = scipy.linalg.expm(continuous_model(exp, variant=v, dims=3).F * tau)
            Ds = (A - Phi) * scale[None, :] / scale[:, None]
            err[i, j] = np.abs(Ds).max() / np.abs(Phi * scale[None, :] / scale[:, None]).max()
    needs = {
        "true-position": "G0(C q): the true position in its own axes -- needs the unknown attitude C",
        "computed": "G0(q^): its own computed position",
        "constant": "G0(q_GNSS): the GNSS position, taken as a vector in its own axes",
    }
    return Realisability(
        modes=GRAVITY_MODES,
        variants=tuple(variants),
        error=err,
        realisable=dict(REALISABLE),
        needs=needs,
        matched={m: variants[int(np.argmin(err[i]))] for i, m in enumerate(GRAVITY_MODES)},
        tau=float(tau),
    )


def aided_truth(
    exp: Experiment, variant: str, gravity: str, config: AidConfig, hours: float = 6.0, seed: int = 21, prior=None
):
    """The filter of ``variant`` with ``config`` against the nonlinear simulator (``gravity``).

    Initial errors, aid biases, Markov sensor errors and GNSS / aid noise are seeded (seed, seed+1,
    seed+2); the IMU turns by ``config.rotation`` in the simulator too.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, step h.
    variant : str
        Model variant of the filter.
    gravity : str
        Gravity mechanisation of the simulator (:data:`gravalign.simulation.GRAVITY_MODES`).
    config : AidConfig
        Rotation and aids.
    hours : float
        Horizon, h.
    seed : int
        Seed of the initial errors (seed + 1: sensors, seed + 2: noise).
    prior : Prior, optional
        Default ``Prior(dq=3.0, dp=0.01, beta=1e-5, g=1e-4)``.

    Returns
    -------
    KalmanResult
        Truth, estimates, errors and sigmas, (K+1, n), SI.
    """
    check_experiment(exp)
    check_choice("gravity", gravity, GRAVITY_MODES)
    check_config(config)
    hours = check_positive("hours", hours)
    seed = check_count("seed", seed, minimum=0, maximum=2**63 - 3)  # seed + 2 seeds the noise
    if prior is not None and not isinstance(prior, Prior):
        raise ValueError(f"prior must be a Prior or None, got {type(prior).__name__}")
    prior = prior or Prior(dq=3.0, dp=0.01, beta=1e-5, g=1e-4)
    m, P0, run = run_config(exp, variant, config, hours, prior, keep=True)
    return _truth_run(exp, gravity, config, m, P0, run, seed, prior)


def _truth_run(exp, gravity, config, m, P0, run, seed, prior):
    """The simulation and the filtered estimate of one seed, given the case's covariance run
    (its gains do not depend on the seed: :func:`truth_nees` runs it once for all seeds).
    """
    names = list(m.state_names)
    steps = len(run.gains)
    rot = parse_rotation(config.rotation)
    sim, x0 = simulate_from_prior(
        exp,
        np.sqrt(np.diag(P0)),
        steps * exp.h,
        seed=seed,
        gravity=gravity,
        orientation=None if rot.kind == "none" else rot,
        aids=check_aids(config.aids),
        bias_names=names[18:],
    )
    bias = dict(zip(names[18:], x0[18:]))
    x = np.hstack([sim.x, np.tile([bias[nm] for nm in names[18:]], (len(sim.t), 1))])
    xh = filter_data(m, run, sim.residuals(3))
    return KalmanResult(
        t=run.t,
        x=x,
        x_hat=xh,
        err=xh - x,
        sigma=run.sigma,
        state_names=tuple(names),
        exp=exp,
        prior=prior,
        seed=seed,
        truth="nonlinear",
        gravity=gravity,
        run=run,
        simulation=sim,
    )


@dataclass(frozen=True)
class TruthNees:
    """The nonlinear-truth check over many seeds (:func:`truth_nees`).

    Attributes
    ----------
    names : tuple of str
        States checked.
    mean_z2 : dict
        Name -> mean over seeds of z^2 = (error / sigma)^2 at the horizon (1 when consistent).
    interval : (float, float)
        The two-sided 99 % interval of that mean for a consistent filter (chi^2 with ``seeds``
        degrees of freedom, divided by ``seeds``).
    consistent : dict
        Name -> mean_z2 inside the interval.
    seeds : tuple of int
        The seeds run.
    hours : float
        Horizon, h.
    """

    names: tuple
    mean_z2: dict
    interval: tuple
    consistent: dict
    seeds: tuple
    hours: float


def _truth_z(args):
    exp, gravity, config, m, P0, run, seeds, prior, idx = args
    out = []
    for seed in seeds:
        r = _truth_run(exp, gravity, config, m, P0, run, seed, prior)
        out.append((r.err[-1, idx] / r.sigma[-1, idx]).tolist())
    return out


def truth_nees(
    exp: Experiment,
    variant: str,
    gravity: str,
    config: AidConfig,
    hours: float = 3.0,
    seeds: int = 40,
    first_seed: int = 21,
    names=("g1", "g2", "g3", "beta1", "beta2", "beta3"),
    prior=None,
    executor=None,
) -> TruthNees:
    """:func:`aided_truth` for ``seeds`` seeds (spaced by 3: each run uses seed, seed+1, seed+2):
    the mean normalised error squared per state at the horizon and its 99 % interval.

    Parameters
    ----------
    exp, variant, gravity, config, hours, prior
        As :func:`aided_truth`.
    seeds : int
        Number of seeds, in [2, 10000].
    first_seed : int
        The first seed.
    names : sequence of str
        States checked.
    executor : concurrent.futures.Executor, optional
        Maps the runs.

    Returns
    -------
    TruthNees
    """
    from scipy.stats import chi2

    check_experiment(exp)
    seeds = check_count("seeds", seeds, minimum=2, maximum=10000)
    first_seed = check_count("first_seed", first_seed, minimum=0, maximum=2**62)
    check_config(config)
    all_names = list(config_case(exp, variant, config, hours, prior).model().state_names)
    idx = columns(all_names, names)
    ss = tuple(first_seed + 3 * i for i in range(seeds))
    hours = check_positive("hours", hours)
    pr = prior or Prior(dq=3.0, dp=0.01, beta=1e-5, g=1e-4)
    m, P0, run = run_config(exp, variant, config, hours, pr, keep=True)  # the gains: once for all seeds
    mp = executor.map if executor is not None else map
    chunks = [ss[i::2] for i in range(2)] if executor is not None else [ss]
    parts = list(mp(_truth_z, [(exp, gravity, config, m, P0, run, c, pr, idx) for c in chunks]))
    by_seed = {s: z for c, zs in zip(chunks, parts) for s, z in zip(c, zs)}
    z = np.array([by_seed[s] for s in ss])
    mz = {n: float(np.mean(z[:, k] ** 2)) for k, n in enumerate(names)}
    lo, hi = chi2.ppf(0.005, seeds) / seeds, chi2.ppf(0.995, seeds) / seeds
    return TruthNees(
        names=tuple(names),
        mean_z2=mz,
        interval=(float(lo), float(hi)),
        consistent={n: bool(lo <= v <= hi) for n, v in mz.items()},
        seeds=ss,
        hours=float(hours),
    )
