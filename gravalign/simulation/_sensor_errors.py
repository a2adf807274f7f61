"""The sensor errors the simulator feeds the INS, and the linear state of given initial errors.

* :class:`SensorErrors` -- gyro errors v(t) (rad/s) and accelerometer errors f(t) (m/s^2) given
  in the instrument axes; the default is the noise-free decay of eq. (6);
* :func:`markov_sensor_errors` -- a seeded realisation of the first-order Markov processes of
  eq. (6) on a grid;
* :func:`linear_state` -- the 18-vector x0 of the linear model for the same initial errors.

:mod:`gravalign.simulation` uses these (and re-exports them).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gravalign._params import Experiment, check_experiment
from gravalign.budget import check_budget
from gravalign.validation import check_positive, check_real_array, check_seed


def _vec3(name, x):
    a = check_real_array(name, x).reshape(-1)
    if a.shape != (3,):
        raise ValueError(f"{name} must have 3 components, got shape {np.shape(x)}")
    return a


def _gauss_markov(rng, sigma, phi, n, size, x0=None):
    """A stationary first-order Gauss-Markov process on a grid, by its exact AR(1) discretisation
    x_k = phi x_(k-1) + sigma sqrt(1 - phi^2) w_k.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws ``size`` normals for x_0 (unless given), then ``size`` per step.
    sigma : float or (size,) array
        Stationary sigma, the unit of x.
    phi : float or (size,) array
        exp(-step / tau) (dimensionless).
    n : int
        Grid points, >= 1.
    size : int
        Components.
    x0 : (size,) array, optional
        x_0 (default: drawn from the stationary law).

    Returns
    -------
    (n, size) array
    """
    x = np.empty((n, size))
    x[0] = sigma * rng.standard_normal(size) if x0 is None else x0
    s = sigma * np.sqrt(1 - phi**2)
    for k in range(1, n):
        x[k] = phi * x[k - 1] + s * rng.standard_normal(size)
    return x


@dataclass(frozen=True)
class SensorErrors:
    """Gyro errors v(t) (rad/s) and accelerometer errors f(t) (m/s^2) as functions of time.

    The default is the noise-free solution of eq. (6): ``v(t) = v0 exp(-lam_v t)``,
    ``f(t) = f0 exp(-lam_f t)``.  Any callables ``t -> (3,)`` may be given instead.

    Attributes
    ----------
    v : callable
        ``t -> (3,)`` gyro errors, rad/s (t in s).
    f : callable
        ``t -> (3,)`` accelerometer errors, m/s^2.
    """

    v: Callable[[float], np.ndarray]
    f: Callable[[float], np.ndarray]

    @classmethod
    def decaying(cls, exp: Experiment, v0=(0, 0, 0), f0=(0, 0, 0)) -> SensorErrors:
        """The noise-free solution of eq. (6) from v0, f0.

        Parameters
        ----------
        exp : Experiment
            Sensors (lam_v, lam_f, 1/s).
        v0 : 3-vector
            Initial gyro errors, rad/s.
        f0 : 3-vector
            Initial accelerometer errors, m/s^2.

        Returns
        -------
        SensorErrors
            Exponential decays.
        """
        check_experiment(exp)
        v0, f0 = _vec3("v0", v0), _vec3("f0", f0)
        lv, lf = np.array(exp.sensors.lam_v), np.array(exp.sensors.lam_f)
        return cls(v=lambda t: v0 * np.exp(-lv * t), f=lambda t: f0 * np.exp(-lf * t))


def markov_sensor_errors(exp: Experiment, T: float, dt: float, seed: int = 0, v0=None, f0=None) -> SensorErrors:
    """A seeded realisation of eq. (6) on a grid of step ``dt``, linearly interpolated.

    Exact discretisation of each first-order Markov process on the grid; the initial values
    are drawn from the stationary law unless given.

    Parameters
    ----------
    exp : Experiment
        Sensors (lam, 1/s; sig, rad/s and m/s^2).
    T : float
        Horizon, s.
    dt : float
        Grid step, s, > 0.
    seed : int
        Seed of the realisation.
    v0 : 3-vector, optional
        Initial gyro errors, rad/s (default: drawn).
    f0 : 3-vector, optional
        Initial accelerometer errors, m/s^2 (default: drawn).

    Returns
    -------
    SensorErrors
        Interpolated on the grid of ceil(T / dt) + 2 points.
    """
    check_experiment(exp)
    T = check_positive("T", T)
    dt = check_positive("dt", dt)
    seed = check_seed(seed)
    n = T / dt + 2
    # ~2 us a grid point (6 draws, 2 updates); 2 (n, 3) arrays
    check_budget(f"T = {T:g} s at dt = {dt:g} s", 2e-6 * n, 48.0 * n, "ask for a shorter T or a longer dt")
    rng = np.random.default_rng(seed)
    n = int(np.ceil(T / dt)) + 2
    t = dt * np.arange(n)
    out = {}
    for name, lam, sig, x0 in (
        ("v", exp.sensors.lam_v, exp.sensors.sig_v, v0),
        ("f", exp.sensors.lam_f, exp.sensors.sig_f, f0),
    ):
        lam, sig = np.array(lam), np.array(sig)
        out[name] = _gauss_markov(rng, sig, np.exp(-lam * dt), n, 3, None if x0 is None else _vec3(f"{name}0", x0))

    def interp(x):
        return lambda tt: np.array([np.interp(tt, t, x[:, i]) for i in range(3)])

    return SensorErrors(v=interp(out["v"]), f=interp(out["f"]))


def linear_state(
    exp: Experiment | None = None,
    dq0=(0, 0, 0),
    dp0=(0, 0, 0),
    beta0=(0, 0, 0),
    g=(0, 0, 0),
    v0=(0, 0, 0),
    f0=(0, 0, 0),
) -> np.ndarray:
    """The 18-vector x0 of the linear model for these initial errors (paper's order; ``exp`` unused).

    Parameters
    ----------
    exp : Experiment or None
        Unused.
    dq0, dp0, beta0, g, v0, f0 : 3-vectors
        Initial errors: m, m/s, rad, m/s^2, rad/s, m/s^2.

    Returns
    -------
    (18,) array
        SI.
    """
    if exp is not None:
        check_experiment(exp)
    return np.concatenate(
        [_vec3(n, a) for n, a in (("dq0", dq0), ("dp0", dp0), ("beta0", beta0), ("g", g), ("v0", v0), ("f0", f0))]
    )
