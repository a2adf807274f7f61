"""A nonlinear simulator of the INS on a fixed base, with GNSS residuals.

Frames and conventions (the chapter "Deriving the error model" has the table):

* ``ox`` -- true geographic frame, rotating with ``w = (0, u cos phi, u sin phi)``; the base
  sits at ``q = (0, 0, R)`` with absolute velocity ``p = w x q``; the true specific force is
  ``F = -G_true - Omega p`` (so that eq. (1) gives p' = 0).
* ``ou`` -- instrument (platform) frame.  It is commanded to turn at ``w`` but turns at
  ``w - v`` (gyro error ``v``, sign as in the paper's beta' = Omega beta + v).  ``C`` maps
  ox components to ou components (``x^u = C x``); ``C = expm([beta x])`` defines the small
  angle ``beta`` of eq. (3).  Then ``C' = (Omega + [v x]) C - C Omega`` exactly.
* The INS integrates eq. (1) in ou with the known ``Omega``:
  ``q^' = Omega q^ + p^``, ``p^' = Omega p^ + G^ + F^``, with accelerometers
  ``F^ = C F + f``.  Errors ``dq = q^ - C q``, ``dp = p^ - C p`` (computed minus true, in ou).
* Gravity ``G_true = G0(q) - g`` with ``G0(r) = -GM r / |r|^3``: ``g`` is the error of the
  INS's gravity model, eq. (5) ``dG = g`` (a physical anomaly Delta = true - model is
  ``g = -Delta``).  What the INS uses for ``G^`` is the choice ``gravity``:

  ``"true-position"``   G^ = G0(C q), the field at the true position in its own axes: the
                          idealisation behind eq. (5) (no gradient, no tilt term);
  ``"computed"``        G^ = G0(q^), at the INS's own computed position: gravity-gradient term;
  ``"constant"``        G^ = G0(q) as a fixed vector in ou: tilt term G0 x beta.

* IMU rotation (``orientation``, a :class:`~gravalign.rotation.RotationSchedule` or any callable
  t -> M): the sensor errors v(t), f(t) are given in the instrument axes and enter as M v, M f
  (each RK4 step uses the orientation held at its start; a dwell is a multiple of h).  The sensor errors
  themselves (:class:`SensorErrors`, :func:`markov_sensor_errors`) are in :mod:`gravalign.simulation`.
* Aids (``aids``, :mod:`gravalign.aids`): an attitude reference returns J^a = beta + b + eps^a
  (beta the exact rotation vector of C, b the bias ``aid_bias``), an azimuth reference its third
  component; they are appended to the residuals after (J^q, J^p).
* Which mechanisation a real INS can implement: it knows q^ and its own axes, not C.  ``computed``
  is realisable; so is ``constant`` (it is gravity from the GNSS position q, taken as a vector in
  the INS axes); ``true-position`` needs C and is not (see :data:`REALISABLE`).
* GNSS gives ``q_gnss = q + n`` (noise ``n``, so ``eps^q = -n`` in eq. (4)); on a fixed base
  it implies ``p_gnss = w x q_gnss``.  Residuals ``J^q = q^ - q_gnss``, ``J^p = p^ - p_gnss``.

Integration.  The default form integrates (dq, dp, C) with the algebraically exact
difference equations

    dq' = Omega dq + dp + (C q) x v
    dp' = Omega dp + (C p) x v + G^ - C G_true + f
    C'  = (Omega + [v x]) C - C Omega

obtained from the INS equations by subtracting the truth without any approximation (the
fixed-base identities q' = Omega q + p = 0 and F = -G_true - Omega p cancel exactly).  Its
error-free run is zero to the last bit.  ``form="physical"`` integrates q^, p^, C as the INS
does (it carries ``|q|`` = 6.4e6 m and ``|G|`` = 9.8 m/s^2 through every step); it agrees with the
difference form to round-off, about 1e-12 of the residuals (measured: 8e-7 m on residuals of
6e5 m after a day with the reference errors of :mod:`gravalign.simulation`), and is kept as
the independent check of the difference form (``tests/test_simulation.py``).
Both use classical RK4 with a fixed step
``dt``: global error O(dt^4); for dt = 5 s and the rates of this problem (u, and the Schuler
rate 1.2e-3 rad/s where a variant has it) the step error is below 1e-9 of the solution.

The truth (base, gravity field, realised IMU) and the right-hand side of both forms are in
``_dynamics``; here are the checks, the RK4 loop, the recorder of the state and residuals, and
the noises added to the residuals.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from gravalign._frames import STATE_NAMES_3D, skew
from gravalign._params import Experiment, check_experiment
from gravalign.aids import AID_KINDS, check_aids
from gravalign.budget import check_budget
from gravalign.imu_errors import ImuTruth
from gravalign.simulation._dynamics import Dynamics, fixed_base, imu_realisation, turn_scale
from gravalign.simulation._sensor_errors import SensorErrors, _gauss_markov, _vec3
from gravalign.validation import check_choice, check_finite, check_flag, check_positive, check_seed

#: what the simulated INS uses for its gravity (the module docstring: the field at the true position,
#: at its computed position, or a fixed vector)
GRAVITY_MODES = ("true-position", "computed", "constant")
#: the model variant whose linearisation each gravity mode should reproduce
VARIANT_OF_GRAVITY = {"true-position": "derived", "computed": "derived-gradient", "constant": "derived-tilt"}
#: can an INS implement the mechanisation (it knows q^, the GNSS position and its own axes, not C)?
REALISABLE = {"true-position": False, "computed": True, "constant": True}


@dataclass
class SimulationResult:
    """Time series of a simulation (SI).

    Attributes
    ----------
    t : (K+1,) array
        Sampling instants t_k = k h, s.
    x : (K+1, 18) array
        The error state (dq, dp, beta, g, v, f) in the paper's order, SI.
    J : (K+1, 6 + a) array
        Residuals (J^q, J^p) with GNSS noise (m, m/s), then a aid rows (rad).
    J_clean : (K+1, 6 + a) array
        The same without noise.
    state_names : tuple of str
        The 18 state names.
    gravity : str
        Gravity mechanisation (one of ``GRAVITY_MODES``).
    info : dict
        Further run data.
    """

    t: np.ndarray
    x: np.ndarray
    J: np.ndarray
    J_clean: np.ndarray
    state_names: tuple
    gravity: str
    info: dict = field(default_factory=dict)

    def residuals(self, dims: int = 3) -> np.ndarray:
        """Residuals in the layout the filter of that dimension expects.

        Parameters
        ----------
        dims : int
            3 or 2 (2: Jq3, Jp3 dropped).

        Returns
        -------
        (K+1, 6 + a) or (K+1, 4 + a) array
            a the aid rows; SI.
        """
        return self.J if dims == 3 else self.J[:, [0, 1, 3, 4] + list(range(6, self.J.shape[1]))]


def simulate_cost(steps: int, substeps: int, aids: int) -> tuple[float, float]:
    """Estimated time (s) and memory (bytes) of :func:`simulate`: ~50 us per right-hand side,
    4 per RK4 substep, ``substeps`` substeps per measurement step; 30 + ``aids`` doubles per stored
    step (18 states, 6 residuals and the working arrays), ``steps + 1`` of them.
    """
    return 4 * 50e-6 * steps * substeps, 8.0 * (steps + 1) * (30 + aids)


def _time_grid(exp: Experiment, T, h, dt) -> tuple:
    """The sampling step, horizon and RK4 step of a run, checked.

    Parameters
    ----------
    exp : Experiment
        Its ``h`` is the default sampling step.
    T : float
        Horizon, s (>= h).
    h : float or None
        Sampling step, s.
    dt : float or None
        RK4 step, s (default min(h, 5 s)); it must divide h.

    Returns
    -------
    h, T, dt : float
        s (dt made exactly h / nsub).
    nsub : int
        RK4 steps per sampling step.
    """
    h = check_positive("h", exp.h if h is None else h)
    T = check_finite("T", T)
    if T < h:
        raise ValueError(f"T must be >= h = {h} s (horizon shorter than one step), got {T}")
    dt = min(h, 5.0) if dt is None else check_positive("dt", dt)
    nsub = int(round(h / dt))
    if nsub < 1 or abs(nsub * dt - h) > 1e-9 * h:
        raise ValueError(f"dt must divide h = {h} s, got dt = {dt}")
    return h, T, h / nsub, nsub


def _orientation(orientation):
    """The IMU orientation as a callable.

    Parameters
    ----------
    orientation : RotationSchedule, callable t -> (3, 3), or None
        None: aligned.

    Returns
    -------
    callable
        ``t -> (3, 3)`` instrument axes -> ox (t in s).
    """
    if orientation is None:

        def orient(t):
            return np.eye(3)

        return orient
    return orientation.at if hasattr(orientation, "at") else orientation


def _rk4_step(rhs, t: float, y: np.ndarray, dt: float, *args) -> np.ndarray:
    """One classical RK4 step of y' = rhs(t, y, *args).

    Parameters
    ----------
    rhs : callable
        ``(t, y, *args) -> y'``.
    t : float
        Time, s.
    y : (n,) array
        State at t.
    dt : float
        Step, s.
    *args
        Held over the step (the orientation and the ARW rate).

    Returns
    -------
    (n,) array
        State at t + dt.
    """
    k1 = rhs(t, y, *args)
    k2 = rhs(t + dt / 2, y + dt / 2 * k1, *args)
    k3 = rhs(t + dt / 2, y + dt / 2 * k2, *args)
    k4 = rhs(t + dt, y + dt * k3, *args)
    return y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


class _Recorder:
    """The error state and the noise-free residuals (J^q, J^p, then the aid rows) at each sample.

    Parameters
    ----------
    dyn : Dynamics
        Reads the errors of a state.
    g : (3,) array
        Gravity-model error, m/s^2 (a constant state).
    steps : int
        K: samples 0..K are stored.
    orient : callable
        ``t -> (3, 3)`` IMU orientation (the mount bias turns with it).
    aids : tuple of Aid
        Their components give the aid rows, in order.
    aid_bias : dict
        Bias state name -> value, rad (missing: 0).

    Attributes
    ----------
    X : (K+1, 18) array
        The error state (dq, dp, beta, g, v, f), SI.
    J : (K+1, 6 + a) array
        Residuals without noise: m, m/s, then a aid rows, rad.
    """

    def __init__(self, dyn: Dynamics, g: np.ndarray, steps: int, orient, aids: tuple, aid_bias: dict):
        self.dyn, self.g, self.orient = dyn, g, orient
        # one row per aid component: (component i, its bias ba/bz, whether the mount bias enters)
        self.rows = [
            (i, aid_bias.get(f"{AID_KINDS[a.kind].bias_prefix}{i + 1}", 0.0), AID_KINDS[a.kind].mount)
            for a in aids
            for i in a.components
        ]
        self.bm = np.array([aid_bias.get(f"bm{j}", 0.0) for j in (1, 2, 3)])
        self.X = np.empty((steps + 1, 18))
        self.J = np.empty((steps + 1, 6 + len(self.rows)))

    def __call__(self, k: int, t: float, y: np.ndarray) -> None:
        """Store sample k.

        Parameters
        ----------
        k : int
            Sample index.
        t : float
            Its time, s.
        y : (15,) array
            The state (:class:`Dynamics`).
        """
        b, sensors = self.dyn.base, self.dyn.sensors
        dq, dp, C = self.dyn.errors(y)
        beta = Rotation.from_matrix(C).as_rotvec()
        self.X[k] = np.concatenate([dq, dp, beta, self.g, sensors.v(t), sensors.f(t)])
        # J^q = q^ - q, J^p = p^ - w x q, computed without forming q^ (round-off free)
        self.J[k, :3] = dq + (C - np.eye(3)) @ b.q
        self.J[k, 3:6] = dp + (C - np.eye(3)) @ b.p
        Mk = self.orient(t)
        for r, (i, bias, mount) in enumerate(self.rows, start=6):
            self.J[k, r] = beta[i] + bias
            if mount:
                self.J[k, r] += Mk[i] @ self.bm  # mount bias, turning with the IMU


def _integrate(
    dyn: Dynamics, y: np.ndarray, steps: int, nsub: int, dt: float, h: float, orient, st, record, after=None
) -> None:
    """RK4 from y(0) over ``steps`` sampling steps, recording each sample (and the turns' jumps).

    Parameters
    ----------
    dyn : Dynamics
        The right-hand side; its IMU draws the ARW rate of each RK4 step.
    y : (15,) array
        y(0).
    steps : int
        K.
    nsub : int
        RK4 steps per sampling step.
    dt, h : float
        RK4 and sampling steps, s (h = nsub dt).
    orient : callable
        ``t -> (3, 3)``, held over each RK4 step at its start.
    st : (3,) array or None
        The turns' gyro scale factors: at a sample where the orientation changes, C jumps
        (:meth:`Dynamics.turn`); None: no jumps.
    record : callable
        ``(k, t, y) -> None``, called at each sample k = 0..K.
    after : callable, optional
        ``(k, y) -> y``, called after each sample k = 1..K is recorded (the closed loop's reset).
    """
    record(0, 0.0, y)
    t = 0.0
    for k in range(1, steps + 1):
        for _ in range(nsub):
            M = orient(t)
            y = _rk4_step(dyn.rhs, t, y, dt, M, dyn.imu.rate_noise(dt))
            t += dt
        t = k * h
        if st is not None:
            Mn = orient(t)
            if np.any(Mn != M):
                y = dyn.turn(y, M, Mn, st)
        record(k, t, y)
        if after is not None:
            y = after(k, y)


def _subtract_gnss_position_error(J: np.ndarray, e: np.ndarray, w: np.ndarray) -> None:
    """A GNSS position error e in the residuals, in place: q_gnss = q + e, and p_gnss = w x q_gnss.

    Parameters
    ----------
    J : (K+1, 6 + a) array
        Residuals, m and m/s first.
    e : (K+1, 3) array
        Position error, m.
    w : (3,) array
        Earth rate, rad/s.
    """
    J[:, :3] -= e
    J[:, 3:6] -= e @ skew(w).T


def _add_white_noise(J: np.ndarray, rng, sigma_q, w: np.ndarray, aids: tuple) -> None:
    """The GNSS white noise n ~ N(0, sigma_q^2) and the aids' white noise, in place.

    Parameters
    ----------
    J : (K+1, 6 + a) array
        Residuals.
    rng : numpy.random.Generator
        Draws n, then the aid rows.
    sigma_q : (3,) sequence
        GNSS position sigma, m.
    w : (3,) array
        Earth rate, rad/s.
    aids : tuple of Aid
        Their sigma, rad, per component.
    """
    n = rng.standard_normal((len(J), 3)) * np.array(sigma_q)
    _subtract_gnss_position_error(J, n, w)
    na = J.shape[1] - 6
    if na:
        J[:, 6:] += rng.standard_normal((len(J), na)) * np.array([a.sigma for a in aids for _ in a.components])


def _add_aid_markov(J: np.ndarray, rng, aids: tuple, h: float, info: dict) -> None:
    """The aids' Gauss-Markov errors, in place: exact AR(1) on the grid, stationary from t = 0.

    Parameters
    ----------
    J : (K+1, 6 + a) array
        Residuals.
    rng : numpy.random.Generator
        A generator of their own (the white noises keep their draws).
    aids : tuple of Aid
        Those with ``markov`` (sigma, rad; ``markov_tau``, s) get it.
    h : float
        Sampling step, s.
    info : dict
        Receives each error under its state names (``ca1..3``), (K+1,) rad.
    """
    r = 6
    for a in aids:
        if a.markov:
            c = _gauss_markov(rng, a.markov, np.exp(-h / a.markov_tau), len(J), len(a.components))
            J[:, r : r + len(a.components)] += c
            for nm, col in zip(a.markov_names, c.T):
                info[nm] = col
        r += len(a.components)


def _add_noises(J, gnss_noise, seed, exp, base, aids, h, info, imu, irng) -> None:
    """Every noise of the residuals, in place, in the open loop's order: GNSS and aid white noise
    (seed), the aids' Gauss-Markov errors ((seed, 7)), the IMU's GNSS errors (``irng``).
    """
    if gnss_noise:
        _add_white_noise(J, np.random.default_rng(seed), exp.gnss.sigma_q, base.w, aids)
    if gnss_noise and any(a.markov for a in aids):
        _add_aid_markov(J, np.random.default_rng((seed, 7)), aids, h, info)
    if imu is not None:
        b = _add_imu_gnss_errors(J, imu, irng, base.w, h)
        info.update(cq=-b)


def _add_imu_gnss_errors(J: np.ndarray, imu: ImuTruth, rng, w: np.ndarray, h: float) -> np.ndarray:
    """The Gauss-Markov GNSS position error b (q_gnss = q + n + b) and the GNSS velocity noise, in place.

    Parameters
    ----------
    J : (K+1, 6 + a) array
        Residuals.
    imu : ImuTruth
        ``gnss_sigma`` (m), ``gnss_tau`` (s), ``gnss_b0`` (m), ``gnss_velocity`` (m/s).
    rng : numpy.random.Generator
        The IMU's generator (after the ARW draws).
    w : (3,) array
        Earth rate, rad/s.
    h : float
        Sampling step, s.

    Returns
    -------
    (K+1, 3) array
        b, m (zeros without ``gnss_sigma``).
    """
    b = np.zeros((len(J), 3))
    if imu.gnss_sigma:  # exact AR(1) of the Gauss-Markov process on the grid
        b0 = None if imu.gnss_b0 is None else _vec3("gnss_b0", imu.gnss_b0)
        b = _gauss_markov(rng, imu.gnss_sigma, np.exp(-h / imu.gnss_tau), len(J), 3, b0)
        _subtract_gnss_position_error(J, b, w)
    if imu.gnss_velocity:
        J[:, 3:6] -= imu.gnss_velocity * rng.standard_normal((len(J), 3))
    return b


def simulate(
    exp: Experiment,
    T: float,
    h: float | None = None,
    *,
    dq0=(0, 0, 0),
    dp0=(0, 0, 0),
    beta0=(0, 0, 0),
    g=(0, 0, 0),
    sensors: SensorErrors | None = None,
    v0=(0, 0, 0),
    f0=(0, 0, 0),
    gravity: str = "true-position",
    gnss_noise: bool = True,
    seed: int = 0,
    dt: float | None = None,
    form: str = "error",
    orientation=None,
    aids=(),
    aid_bias=None,
    imu=None,
    field: str = "central",
    feedback=None,
) -> SimulationResult:
    """Simulate the INS on a fixed base and the GNSS residuals of eq. (4).

    Parameters
    ----------
    exp : Experiment
        Site, sensors (lam for the default decaying errors), gnss sigma.
    T : float
        Horizon, s (>= h).
    h : float
        Sampling step of the output and of the residuals, s (default exp.h).
    dq0, dp0 : 3-vectors
        Initial position (m) and momentum (m/s) errors, in ou.
    beta0 : 3-vector
        Initial small angle, rad (C(0) = expm([beta0 x])).
    g : 3-vector
        Gravity-model error, m/s^2 (eq. (5); minus the physical anomaly).
    sensors : SensorErrors
        v(t), f(t); default: noise-free decay from v0, f0 (eq. (6)).
    v0, f0 : 3-vectors
        Initial gyro (rad/s) and accelerometer (m/s^2) errors of the default decay.
    gravity : str
        One of GRAVITY_MODES (see module docstring).
    gnss_noise : bool
        Add eps^q ~ N(0, sigma_q^2) (seeded) to the residuals.
    seed : int
        Seed of the GNSS / aid noise.
    dt : float
        RK4 step, s (default min(h, 5 s), and it must divide h).
    form : {"error", "physical"}
        What is integrated.
    orientation : RotationSchedule, callable t -> (3, 3), or None
        IMU orientation (instrument axes -> ox); None: aligned.
    aids : sequence of Aid or specs
        Attitude / azimuth references appended to J.
    aid_bias : dict, optional
        Bias state name -> value, rad (default 0): ``ba1..3`` / ``bz3`` the frame tie (fixed in
        ox), ``bm1..3`` the attitude reference's mount bias (instrument axes, entering as M b^m).
        An aid's Gauss-Markov error (``markov``) is drawn with the noise (``gnss_noise``), exact
        AR(1) on the grid, and returned in ``info`` under its state names (``ca1..3``).
    imu : :class:`~gravalign.imu_errors.ImuTruth`, optional
        Realised scale factors (accelerometers read (I + diag S^a) M^T C F, gyros add
        diag S^g M^T w), angle random walk (white rate noise held over each RK4 step), the
        attitude jump theta M diag(S^g) n at each turn of ``orientation`` (a RotationSchedule;
        C turned, q^ and p^ kept), a Gauss-Markov GNSS position error b (q_GNSS = q + n + b,
        ``info["cq"]`` = -b, the model's state) and white GNSS velocity noise on J^p.
    field : {"central", "normal"}
        G0: the central field -GM r / ``|r|``^3 with the base at q = (0, 0, R) (the model's sphere), or
        the WGS-84 normal gravitation about the geodetic site at ``exp``'s latitude, height 0
        (:func:`gravalign.gravity.normal_field`, boule; q its geocentric position in ox).
        With "normal", :func:`gravalign.gravity.normal_experiment` gives the matching
        Earth rate.
    feedback : callable, optional
        The closed loop of a real aided INS: ``feedback(k, J_k) -> (9,) or None``, called at each
        sample k = 1..K with its residual row (noise included); a returned correction
        (dq, dp, beta) is subtracted from the INS's errors at once (C -> expm(-[dbeta x]) C), as an
        INS resets its solution with its filter's estimate.  The noises are then drawn before the
        run, with the IMU's GNSS errors from a generator of their own (``(ImuTruth.seed, 11)``):
        the same laws, other draws than the open loop's.  ``J`` and ``J_clean`` hold the residuals
        as the loop saw them (each before its reset) and ``x`` the errors recorded then.

    Returns
    -------
    SimulationResult
        Feed ``result.residuals(dims)`` to :func:`gravalign.kalman.filter_data`.
    """
    check_experiment(exp)
    check_choice("gravity", gravity, GRAVITY_MODES)
    check_flag("gnss_noise", gnss_noise)
    seed = check_seed(seed)
    if form not in ("error", "physical"):
        raise ValueError(f"form must be 'error' or 'physical', got {form!r}")
    h, T, dt, nsub = _time_grid(exp, T, h, dt)
    dq0, dp0, beta0, g = (_vec3(n, a) for n, a in (("dq0", dq0), ("dp0", dp0), ("beta0", beta0), ("g", g)))
    sensors = sensors or SensorErrors.decaying(exp, v0, f0)
    aids = check_aids(aids)
    aid_bias = dict(aid_bias or {})
    orient = _orientation(orientation)
    base = fixed_base(exp, g, field)
    dyn = Dynamics(base, sensors, imu_realisation(imu), gravity, form)
    y = dyn.initial_state(dq0, dp0, beta0)
    K = int(np.floor(T / h + 1e-9))
    check_budget(
        f"T = {T:g} s (h = {h:g} s, dt = {dt:g} s)",
        *simulate_cost(K, nsub, len(aids)),
        "ask for a shorter T or a longer step h",
    )
    st = turn_scale(imu, dyn.imu.sg)
    jumps = imu is not None and imu.turn_jumps and np.any(st) and orientation is not None
    record = _Recorder(dyn, g, K, orient, aids, aid_bias)
    info = {"dt": dt, "form": form, "integrator": "RK4, fixed step"}
    if feedback is None:
        _integrate(dyn, y, K, nsub, dt, h, orient, st if jumps else None, record)
        Jc = record.J
        J = Jc.copy()
        _add_noises(J, gnss_noise, seed, exp, base, aids, h, info, imu, dyn.imu.rng)
    else:
        if not callable(feedback):
            raise ValueError(f"feedback must be a callable (k, J_k) -> correction or None, got {feedback!r:.40}")
        noise = np.zeros_like(record.J)
        irng = np.random.default_rng((imu.seed, 11)) if imu is not None else None
        _add_noises(noise, gnss_noise, seed, exp, base, aids, h, info, imu, irng)

        def after(k, y):
            corr = feedback(k, record.J[k] + noise[k])
            if corr is None:
                return y
            corr = np.asarray(corr, dtype=float)
            if corr.shape != (9,) or not np.all(np.isfinite(corr)):
                raise ValueError(f"feedback must return 9 finite numbers (dq, dp, beta) or None, got {corr!r:.60}")
            return dyn.correct(y, corr[:3], corr[3:6], corr[6:])

        _integrate(dyn, y, K, nsub, dt, h, orient, st if jumps else None, record, after)
        Jc = record.J
        J = Jc + noise
    if imu is not None:
        info.update(sa=dyn.imu.sa, sg=dyn.imu.sg)
    ts = h * np.arange(K + 1)
    return SimulationResult(t=ts, x=record.X, J=J, J_clean=Jc, state_names=STATE_NAMES_3D, gravity=gravity, info=info)
