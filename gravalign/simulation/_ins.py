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
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from gravalign._frames import STATE_NAMES_3D, cross3, fixed_base_vectors, skew
from gravalign._params import Experiment, check_experiment
from gravalign.aids import AID_KINDS, check_aids
from gravalign.budget import check_budget
from gravalign.gravity import normal_field
from gravalign.imu_errors import ImuTruth, turn_between
from gravalign.simulation._sensor_errors import SensorErrors, _vec3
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


def _simulate_cost(steps: int, substeps: int, aids: int) -> tuple[float, float]:
    """Estimated time (s) and memory (bytes) of :func:`simulate`: ~50 us per right-hand side,
    4 per RK4 substep, ``substeps`` substeps per measurement step; 30 + ``aids`` doubles per stored
    step (18 states, 6 residuals and the working arrays), ``steps + 1`` of them.
    """
    return 4 * 50e-6 * steps * substeps, 8.0 * (steps + 1) * (30 + aids)


def _central(gm, r):
    return -gm * r / np.linalg.norm(r) ** 3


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
    h = check_positive("h", exp.h if h is None else h)
    T = check_finite("T", T)
    if T < h:
        raise ValueError(f"T must be >= h = {h} s (horizon shorter than one step), got {T}")
    dt = min(h, 5.0) if dt is None else check_positive("dt", dt)
    nsub = int(round(h / dt))
    if nsub < 1 or abs(nsub * dt - h) > 1e-9 * h:
        raise ValueError(f"dt must divide h = {h} s, got dt = {dt}")
    dt = h / nsub
    dq0, dp0, beta0, g = (_vec3(n, a) for n, a in (("dq0", dq0), ("dp0", dp0), ("beta0", beta0), ("g", g)))
    sensors = sensors or SensorErrors.decaying(exp, v0, f0)
    aids = check_aids(aids)
    aid_bias = dict(aid_bias or {})
    if orientation is None:

        def orient(t):
            return np.eye(3)
    else:
        orient = orientation.at if hasattr(orientation, "at") else orientation

    if field not in ("central", "normal"):
        raise ValueError(f"field must be 'central' or 'normal', got {field!r}")
    w, q, p = fixed_base_vectors(exp)
    gm = exp.site.gm
    if field == "normal":
        nf = normal_field(exp.site.latitude, 0.0)
        q = nf.q.copy()
        p = np.cross(w, q)

        def G0f(gm, r):
            return nf.gravitation(r)
    else:
        G0f = _central
    Om = -skew(w)
    G_true = G0f(gm, q) - g
    F_true = -G_true - Om @ p
    if imu is not None and not isinstance(imu, ImuTruth):
        raise ValueError(f"imu must be an ImuTruth or None, got {type(imu).__name__}")
    sa = _vec3("imu accel_scale", imu.accel_scale) if imu is not None else np.zeros(3)
    sg = _vec3("imu gyro_scale", imu.gyro_scale) if imu is not None else np.zeros(3)
    arw = float(imu.arw) if imu is not None else 0.0
    irng = np.random.default_rng(imu.seed if imu is not None else 0)

    def vf(t, M, C, vx):
        """Gyro and accelerometer errors in ou: eq. (6)'s, plus scale factors and the ARW rate vx."""
        v = M @ (sensors.v(t) + sg * (M.T @ w) + vx)
        f = M @ (sensors.f(t) + sa * (M.T @ (C @ F_true)))
        return v, f

    def G_hat(C, qhat):
        if gravity == "true-position":
            return G0f(gm, C @ q)
        if gravity == "computed":
            return G0f(gm, qhat)
        return G0f(gm, q)

    if form == "error":

        def rhs(t, y, M, vx):
            dq, dp, C = y[:3], y[3:6], y[6:].reshape(3, 3)
            v, f = vf(t, M, C, vx)
            Cq, Cp = C @ q, C @ p
            ddq = Om @ dq + dp + cross3(Cq, v)
            ddp = Om @ dp + cross3(Cp, v) + (G_hat(C, Cq + dq) - C @ G_true) + f
            dC = (Om + skew(v)) @ C - C @ Om
            return np.concatenate([ddq, ddp, dC.ravel()])

        C0 = Rotation.from_rotvec(beta0).as_matrix()
        y = np.concatenate([dq0, dp0, C0.ravel()])
    else:

        def rhs(t, y, M, vx):
            qh, ph, C = y[:3], y[3:6], y[6:].reshape(3, 3)
            v, f = vf(t, M, C, vx)
            Fh = C @ F_true + f
            dqh = Om @ qh + ph
            dph = Om @ ph + G_hat(C, qh) + Fh
            dC = (Om + skew(v)) @ C - C @ Om
            return np.concatenate([dqh, dph, dC.ravel()])

        C0 = Rotation.from_rotvec(beta0).as_matrix()
        y = np.concatenate([C0 @ q + dq0, C0 @ p + dp0, C0.ravel()])

    K = int(np.floor(T / h + 1e-9))
    seed = check_seed(seed)
    check_budget(
        f"T = {T:g} s (h = {h:g} s, dt = {dt:g} s)",
        *_simulate_cost(K, nsub, len(aids)),
        "ask for a shorter T or a longer step h",
    )
    ts = h * np.arange(K + 1)
    X = np.empty((K + 1, 18))
    na = sum(len(a.components) for a in aids)
    Jc = np.empty((K + 1, 6 + na))

    def record(k, t, y):
        C = y[6:].reshape(3, 3)
        if form == "error":
            dq, dp = y[:3], y[3:6]
        else:
            dq, dp = y[:3] - C @ q, y[3:6] - C @ p
        beta = Rotation.from_matrix(C).as_rotvec()
        X[k] = np.concatenate([dq, dp, beta, g, sensors.v(t), sensors.f(t)])
        # J^q = q^ - q, J^p = p^ - w x q, computed without forming q^ (round-off free)
        Jc[k, :3] = dq + (C - np.eye(3)) @ q
        Jc[k, 3:6] = dp + (C - np.eye(3)) @ p
        r = 6
        Mk = orient(t)
        bm = np.array([aid_bias.get(f"bm{j}", 0.0) for j in (1, 2, 3)])
        for a in aids:
            for i in a.components:
                Jc[k, r] = beta[i] + aid_bias.get(f"{AID_KINDS[a.kind].bias_prefix}{i + 1}", 0.0)
                if AID_KINDS[a.kind].mount:
                    Jc[k, r] += Mk[i] @ bm  # mount bias, turning with the IMU
                r += 1

    def turn(y, M_prev, M_next):
        """The attitude jump of a finite turn: C -> expm([d x]) C, d = theta M diag(S^g) n (ox)."""
        n_ox, kq = turn_between(np.rint(M_prev).astype(int), np.rint(M_next).astype(int))
        if kq == 0:
            return y
        d = (kq * np.pi / 2) * (M_prev @ (st * (M_prev.T @ np.array(n_ox, dtype=float))))
        C = y[6:].reshape(3, 3)
        Cn = Rotation.from_rotvec(d).as_matrix() @ C
        y = y.copy()
        if form == "error":  # q^, p^ unchanged: dq = q^ - C q moves with C
            y[:3] += (C - Cn) @ q
            y[3:6] += (C - Cn) @ p
        y[6:] = Cn.ravel()
        return y

    # the turns' own scale factors where the IMU has them (ImuErrors.turn_scale), else the Earth-rate ones
    st = sg if imu is None or imu.turn_scale is None else _vec3("imu turn_scale", imu.turn_scale)
    jumps = imu is not None and imu.turn_jumps and np.any(st) and orientation is not None
    record(0, 0.0, y)
    t = 0.0
    for k in range(1, K + 1):
        for _ in range(nsub):
            M = orient(t)
            vx = irng.standard_normal(3) * (arw / np.sqrt(dt)) if arw else np.zeros(3)
            k1 = rhs(t, y, M, vx)
            k2 = rhs(t + dt / 2, y + dt / 2 * k1, M, vx)
            k3 = rhs(t + dt / 2, y + dt / 2 * k2, M, vx)
            k4 = rhs(t + dt, y + dt * k3, M, vx)
            y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += dt
        t = k * h
        if jumps:
            Mn = orient(t)
            if np.any(Mn != M):
                y = turn(y, M, Mn)
        record(k, t, y)

    J = Jc.copy()
    if gnss_noise:
        rng = np.random.default_rng(seed)
        n = rng.standard_normal((K + 1, 3)) * np.array(exp.gnss.sigma_q)
        J[:, :3] -= n  # q_gnss = q + n
        J[:, 3:6] -= n @ skew(w).T  # p_gnss = w x q_gnss
        if na:
            J[:, 6:] += rng.standard_normal((K + 1, na)) * np.array([a.sigma for a in aids for _ in a.components])
    info = {"dt": dt, "form": form, "integrator": "RK4, fixed step"}
    if gnss_noise and any(a.markov for a in aids):
        # the aids' Gauss-Markov errors: exact AR(1) on the grid, from a generator of their own
        # (the white noises above keep their draws), stationary from t = 0
        mrng, r = np.random.default_rng((seed, 7)), 6
        for a in aids:
            if a.markov:
                c = np.empty((K + 1, len(a.components)))
                phi = np.exp(-h / a.markov_tau)
                c[0] = a.markov * mrng.standard_normal(len(a.components))
                for k in range(1, K + 1):
                    c[k] = phi * c[k - 1] + a.markov * np.sqrt(1 - phi**2) * mrng.standard_normal(len(a.components))
                J[:, r : r + len(a.components)] += c
                for nm, col in zip(a.markov_names, c.T):
                    info[nm] = col
            r += len(a.components)
    if imu is not None:
        b = np.zeros((K + 1, 3))
        if imu.gnss_sigma:  # exact AR(1) of the Gauss-Markov process on the grid
            a_ = np.exp(-h / imu.gnss_tau)
            b[0] = imu.gnss_sigma * irng.standard_normal(3) if imu.gnss_b0 is None else _vec3("gnss_b0", imu.gnss_b0)
            for k in range(1, K + 1):
                b[k] = a_ * b[k - 1] + imu.gnss_sigma * np.sqrt(1 - a_**2) * irng.standard_normal(3)
            J[:, :3] -= b  # q_gnss = q + n + b
            J[:, 3:6] -= b @ skew(w).T
        if imu.gnss_velocity:
            J[:, 3:6] -= imu.gnss_velocity * irng.standard_normal((K + 1, 3))
        info.update(cq=-b, sa=sa, sg=sg)
    return SimulationResult(t=ts, x=X, J=J, J_clean=Jc, state_names=STATE_NAMES_3D, gravity=gravity, info=info)
