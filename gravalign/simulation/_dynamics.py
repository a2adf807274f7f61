"""The truth of a fixed-base run and the right-hand side the simulator integrates.

* :class:`FixedBase` -- the base's vectors w, q, p in ox, the field G0, the true gravity and
  specific force (:func:`fixed_base` builds it);
* :class:`ImuRealisation` -- the realised scale factors and angle random walk of an
  :class:`~gravalign.imu_errors.ImuTruth`, and the generator of its noises
  (:func:`imu_realisation` builds it; :func:`turn_scale` gives the turns' own factors);
* :class:`Dynamics` -- the right-hand side of the nonlinear INS/truth ODE in the state
  ``y = (dq, dp, C)`` (``form="error"``) or ``(q^, p^, C)`` (``"physical"``), its initial
  state, the errors read back from a state, and the attitude jump of a turn.

The equations are those of :mod:`gravalign.simulation._ins` (its docstring); :func:`~gravalign.simulation.simulate`
puts these pieces together.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from gravalign._frames import cross3, fixed_base_vectors, skew
from gravalign._params import Experiment
from gravalign.gravity import normal_field
from gravalign.imu_errors import ImuTruth, turn_between
from gravalign.simulation._sensor_errors import SensorErrors, _vec3


def _central(gm, r):
    """The central field G0(r) = -GM r / |r|^3.

    Parameters
    ----------
    gm : float
        GM, m^3/s^2.
    r : (3,) array
        Position, m.

    Returns
    -------
    (3,) array
        Gravitation, m/s^2.
    """
    return -gm * r / np.linalg.norm(r) ** 3


@dataclass(frozen=True)
class FixedBase:
    """The truth of the base: where it is, how the frame turns, and the gravity it feels (ox, SI).

    Attributes
    ----------
    w : (3,) array
        Earth rate in ox, rad/s.
    q : (3,) array
        Position of the base, m.
    p : (3,) array
        Absolute velocity w x q, m/s.
    Om : (3, 3) array
        Omega = -[w x], 1/s.
    gm : float
        GM, m^3/s^2.
    G0 : callable
        ``(gm, r) -> (3,)`` the gravitation model, m/s^2.
    G_true : (3,) array
        True gravity G0(q) - g, m/s^2.
    F_true : (3,) array
        True specific force -G_true - Omega p, m/s^2.
    """

    w: np.ndarray
    q: np.ndarray
    p: np.ndarray
    Om: np.ndarray
    gm: float
    G0: Callable
    G_true: np.ndarray
    F_true: np.ndarray


def fixed_base(exp: Experiment, g: np.ndarray, field: str) -> FixedBase:
    """The base and its gravity for ``field`` (:func:`~gravalign.simulation.simulate`'s argument).

    Parameters
    ----------
    exp : Experiment
        Site (latitude, GM, Earth rate).
    g : (3,) array
        Gravity-model error, m/s^2 (G_true = G0(q) - g).
    field : {"central", "normal"}
        The central field with the base at (0, 0, R), or the WGS-84 normal gravitation about the
        geodetic site at height 0 (q its geocentric position in ox).

    Returns
    -------
    FixedBase
    """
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
    return FixedBase(w=w, q=q, p=p, Om=Om, gm=gm, G0=G0f, G_true=G_true, F_true=F_true)


@dataclass(frozen=True)
class ImuRealisation:
    """The realised errors of a real IMU (all zero without one).

    Attributes
    ----------
    sa : (3,) array
        Accelerometer scale factors per instrument axis (dimensionless).
    sg : (3,) array
        Gyro scale factors per instrument axis (dimensionless).
    arw : float
        Angle random walk, rad/sqrt(s).
    rng : numpy.random.Generator
        The generator of the ARW, the Gauss-Markov GNSS error and the GNSS velocity noise (seeded
        by ``ImuTruth.seed``, 0 without an IMU), drawn in that order.
    """

    sa: np.ndarray
    sg: np.ndarray
    arw: float
    rng: np.random.Generator

    def rate_noise(self, dt: float) -> np.ndarray:
        """The white rate noise held over one RK4 step.

        Parameters
        ----------
        dt : float
            RK4 step, s.

        Returns
        -------
        (3,) array
            rad/s in the instrument axes, sigma arw / sqrt(dt) (zeros, and no draw, without ARW).
        """
        return self.rng.standard_normal(3) * (self.arw / np.sqrt(dt)) if self.arw else np.zeros(3)


def imu_realisation(imu: ImuTruth | None) -> ImuRealisation:
    """The scale factors, ARW and generator of ``imu``.

    Parameters
    ----------
    imu : ImuTruth or None
        The realised IMU and GNSS errors (None: an ideal IMU).

    Returns
    -------
    ImuRealisation
    """
    if imu is not None and not isinstance(imu, ImuTruth):
        raise ValueError(f"imu must be an ImuTruth or None, got {type(imu).__name__}")
    sa = _vec3("imu accel_scale", imu.accel_scale) if imu is not None else np.zeros(3)
    sg = _vec3("imu gyro_scale", imu.gyro_scale) if imu is not None else np.zeros(3)
    arw = float(imu.arw) if imu is not None else 0.0
    return ImuRealisation(sa=sa, sg=sg, arw=arw, rng=np.random.default_rng(imu.seed if imu is not None else 0))


def turn_scale(imu: ImuTruth | None, sg: np.ndarray) -> np.ndarray:
    """The gyro scale factors of the turns: the IMU's own (``ImuTruth.turn_scale``) where it has
    them, else the Earth-rate ones.

    Parameters
    ----------
    imu : ImuTruth or None
        The realised IMU.
    sg : (3,) array
        The Earth-rate gyro scale factors (dimensionless).

    Returns
    -------
    (3,) array
        Dimensionless, per instrument axis.
    """
    return sg if imu is None or imu.turn_scale is None else _vec3("imu turn_scale", imu.turn_scale)


@dataclass(frozen=True)
class Dynamics:
    """The nonlinear INS on a fixed base and its truth, as an ODE y' = rhs(t, y).

    The state is ``y = (dq, dp, vec C)`` (``form="error"``: the exact difference equations) or
    ``(q^, p^, vec C)`` (``"physical"``: the INS's own), (15,), in ou (m, m/s, C row-major).

    Attributes
    ----------
    base : FixedBase
        The truth of the base.
    sensors : SensorErrors
        v(t), f(t) in the instrument axes.
    imu : ImuRealisation
        Scale factors of the IMU.
    gravity : str
        What the INS uses for its gravity (one of ``GRAVITY_MODES``).
    form : {"error", "physical"}
        What is integrated.
    """

    base: FixedBase
    sensors: SensorErrors
    imu: ImuRealisation
    gravity: str
    form: str

    def sensor_errors(self, t: float, M: np.ndarray, C: np.ndarray, vx: np.ndarray) -> tuple:
        """Gyro and accelerometer errors in ou: eq. (6)'s, plus scale factors and the ARW rate vx.

        Parameters
        ----------
        t : float
            Time, s.
        M : (3, 3) array
            IMU orientation (instrument axes -> ox).
        C : (3, 3) array
            ox -> ou.
        vx : (3,) array
            ARW rate, rad/s, instrument axes.

        Returns
        -------
        v, f : (3,) arrays
            rad/s, m/s^2.
        """
        b, imu = self.base, self.imu
        v = M @ (self.sensors.v(t) + imu.sg * (M.T @ b.w) + vx)
        f = M @ (self.sensors.f(t) + imu.sa * (M.T @ (C @ b.F_true)))
        return v, f

    def G_hat(self, C: np.ndarray, qhat: np.ndarray) -> np.ndarray:
        """The gravity the INS uses, m/s^2 in ou (module docstring of ``_ins``).

        Parameters
        ----------
        C : (3, 3) array
            ox -> ou.
        qhat : (3,) array
            The INS's computed position, m.

        Returns
        -------
        (3,) array
        """
        b = self.base
        if self.gravity == "true-position":
            return b.G0(b.gm, C @ b.q)
        if self.gravity == "computed":
            return b.G0(b.gm, qhat)
        return b.G0(b.gm, b.q)

    def rhs(self, t: float, y: np.ndarray, M: np.ndarray, vx: np.ndarray) -> np.ndarray:
        """y' at (t, y) with the orientation M and the ARW rate vx held.

        Parameters
        ----------
        t : float
            Time, s.
        y : (15,) array
            State (class docstring).
        M : (3, 3) array
            IMU orientation.
        vx : (3,) array
            ARW rate, rad/s.

        Returns
        -------
        (15,) array
            SI per second.
        """
        b = self.base
        Om = b.Om
        a, c, C = y[:3], y[3:6], y[6:].reshape(3, 3)
        v, f = self.sensor_errors(t, M, C, vx)
        if self.form == "error":  # a = dq, c = dp
            Cq, Cp = C @ b.q, C @ b.p
            da = Om @ a + c + cross3(Cq, v)
            dc = Om @ c + cross3(Cp, v) + (self.G_hat(C, Cq + a) - C @ b.G_true) + f
        else:  # a = q^, c = p^
            Fh = C @ b.F_true + f
            da = Om @ a + c
            dc = Om @ c + self.G_hat(C, a) + Fh
        dC = (Om + skew(v)) @ C - C @ Om
        return np.concatenate([da, dc, dC.ravel()])

    def initial_state(self, dq0: np.ndarray, dp0: np.ndarray, beta0: np.ndarray) -> np.ndarray:
        """y(0) for the initial errors.

        Parameters
        ----------
        dq0, dp0 : (3,) arrays
            Position (m) and momentum (m/s) errors, ou.
        beta0 : (3,) array
            Small angle, rad: C(0) = expm([beta0 x]).

        Returns
        -------
        (15,) array
        """
        C0 = Rotation.from_rotvec(beta0).as_matrix()
        if self.form == "error":
            return np.concatenate([dq0, dp0, C0.ravel()])
        return np.concatenate([C0 @ self.base.q + dq0, C0 @ self.base.p + dp0, C0.ravel()])

    def errors(self, y: np.ndarray) -> tuple:
        """The errors carried by a state.

        Parameters
        ----------
        y : (15,) array

        Returns
        -------
        dq : (3,) array
            q^ - C q, m (ou).
        dp : (3,) array
            p^ - C p, m/s.
        C : (3, 3) array
            ox -> ou.
        """
        C = y[6:].reshape(3, 3)
        if self.form == "error":
            return y[:3], y[3:6], C
        return y[:3] - C @ self.base.q, y[3:6] - C @ self.base.p, C

    def correct(self, y: np.ndarray, dq: np.ndarray, dp: np.ndarray, dbeta: np.ndarray) -> np.ndarray:
        """The state after an INS reset by an estimate: the errors dq, dp less the estimate,
        C -> expm(-[dbeta x]) C (so beta -> beta - dbeta to first order).

        Parameters
        ----------
        y : (15,) array
            State before the reset.
        dq, dp : (3,) arrays
            Estimated position (m) and momentum (m/s) errors, ou.
        dbeta : (3,) array
            Estimated small angle, rad.

        Returns
        -------
        (15,) array
        """
        C = y[6:].reshape(3, 3)
        Cn = Rotation.from_rotvec(-np.asarray(dbeta, dtype=float)).as_matrix() @ C
        dq0, dp0, _ = self.errors(y)
        y = y.copy()
        if self.form == "error":
            y[:3] = dq0 - dq
            y[3:6] = dp0 - dp
        else:  # q^ = C q + dq: the errors less the estimate about the new C
            y[:3] = Cn @ self.base.q + dq0 - dq
            y[3:6] = Cn @ self.base.p + dp0 - dp
        y[6:] = Cn.ravel()
        return y

    def turn(self, y: np.ndarray, M_prev: np.ndarray, M_next: np.ndarray, st: np.ndarray) -> np.ndarray:
        """The attitude jump of a finite turn: C -> expm([d x]) C, d = theta M diag(S^g) n (ox);
        q^ and p^ are kept.

        Parameters
        ----------
        y : (15,) array
            State before the turn.
        M_prev, M_next : (3, 3) arrays
            Orientation before and after (signed permutations).
        st : (3,) array
            The turns' gyro scale factors (:func:`turn_scale`).

        Returns
        -------
        (15,) array
            State after the turn (``y`` itself when the orientations do not differ by a turn).
        """
        n_ox, kq = turn_between(np.rint(M_prev).astype(int), np.rint(M_next).astype(int))
        if kq == 0:
            return y
        d = (kq * np.pi / 2) * (M_prev @ (st * (M_prev.T @ np.array(n_ox, dtype=float))))
        C = y[6:].reshape(3, 3)
        Cn = Rotation.from_rotvec(d).as_matrix() @ C
        y = y.copy()
        if self.form == "error":  # q^, p^ unchanged: dq = q^ - C q moves with C
            y[:3] += (C - Cn) @ self.base.q
            y[3:6] += (C - Cn) @ self.base.p
        y[6:] = Cn.ravel()
        return y
