"""One nonlinear truth drawn from a prior: the initial errors, the sensor errors and the INS run."""

from __future__ import annotations

import numpy as np

from gravalign._params import Experiment
from gravalign.simulation._ins import SimulationResult, simulate
from gravalign.simulation._sensor_errors import markov_sensor_errors


def simulate_from_prior(
    exp: Experiment,
    sd,
    T: float,
    *,
    seed: int,
    gravity: str,
    orientation=None,
    aids=(),
    bias_names=(),
) -> tuple[SimulationResult, np.ndarray]:
    """The nonlinear 3D INS run of one draw of the initial errors from a prior.

    The initial errors are ``x0 = sd * z`` with z standard normal from seed ``seed``: the 18
    states (dq, dp, beta, g, v, f) of eq. (1), then the aid biases ``bias_names``.  The gyro and
    accelerometer errors are first-order Gauss-Markov processes started at ``x0``'s v and f
    (:func:`~gravalign.simulation.markov_sensor_errors`, seed ``seed + 1``, sampled at min(h, 5 s));
    the GNSS noise is seeded ``seed + 2``.  The filters of :func:`gravalign.experiments.run_experiment`
    (nonlinear truth) and :func:`gravalign.realins.aided_truth` both take their truth from here.

    Parameters
    ----------
    exp : Experiment
        Site, sensors and step; the run is 3D whatever ``exp.dims``.
    sd : (18 + b,) array_like
        Prior sigmas of the initial errors, SI, in the state order above.
    T : float
        Duration, s.
    seed : int
        Seeds ``seed``, ``seed + 1``, ``seed + 2`` (see above).
    gravity : str
        One of :data:`~gravalign.simulation.GRAVITY_MODES`.
    orientation : RotationSchedule, optional
        IMU indexing (None: fixed).
    aids : tuple of Aid
        Attitude-type references (checked, :func:`gravalign.aids.check_aids`).
    bias_names : sequence of str
        The b aid-bias states, in the order of ``sd[18:]``.

    Returns
    -------
    sim : SimulationResult
    x0 : (18 + b,) array
        The drawn initial errors.
    """
    sd = np.asarray(sd, dtype=float)
    if sd.ndim != 1 or len(sd) != 18 + len(bias_names):
        raise ValueError(f"sd must hold 18 + {len(bias_names)} sigmas (the states and the aid biases), got {sd.shape}")
    x0 = sd * np.random.default_rng(seed).standard_normal(len(sd))
    e3 = exp.replace(dims=3)
    sens = markov_sensor_errors(e3, T, min(exp.h, 5.0), seed=seed + 1, v0=x0[12:15], f0=x0[15:18])
    sim = simulate(
        e3,
        T,
        dq0=x0[:3],
        dp0=x0[3:6],
        beta0=x0[6:9],
        g=x0[9:12],
        sensors=sens,
        gravity=gravity,
        seed=seed + 2,
        orientation=orientation,
        aids=aids,
        aid_bias=dict(zip(bias_names, x0[18:])),
    )
    return sim, x0
