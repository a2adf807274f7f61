"""The errors a real IMU and GNSS have beyond eq. (6): extra states, noises and residual noise.

:class:`ImuErrors` adds to the error model of eqs. (3)-(6) (``imu=`` of
:func:`gravalign.continuous_model`, :func:`gravalign.rotation.model_schedule`), each in the
instrument axes where it belongs, turning with the IMU (orientation M, instrument axes -> ox):

``accel_scale``  accelerometer scale factors S^a (random constants per axis, states ``sa1..3``,
                 dimensionless, 1 ppm = 1e-6): the accelerometers read (I + diag S^a) of the
                 specific force in instrument axes, so dp' gains ``M diag(M^T F) S^a`` with
                 ``F = -G0(q) - Omega p`` the specific force on the fixed base (mostly G along ox3);
``gyro_scale``   gyro scale factors S^g (states ``sg1..3``): the gyros read (I + diag S^g) of the
                 rate they sense, the Earth rate w in instrument axes M^T w, so the gyro error
                 v gains ``diag(M^T w) S^g`` (entering dq', dp', beta' as M v does: Q M, P M, M);
``arw``          gyro angle random walk: white rate noise of spectral density arw^2 per axis
                 (arw in rad/sqrt(s); 1 deg/sqrt(h) = pi/180/60 rad/sqrt(s)), entering like v;
``gnss_sigma``, ``gnss_tau``   time-correlated GNSS position errors: a first-order Gauss-Markov
                 process c (states ``cq1..3``, m) with stationary sigma and correlation time
                 tau, c' = -c/tau + sqrt(2/tau) sigma u; J^q = dq - Q beta + c + eps^q and, since
                 the fixed-base J^p uses p_GNSS = w x q_GNSS, J^p gains s' Omega c as eps^p does;
``gnss_velocity``  the fixed-base assumption made optional.  Eq. (4)'s J^p = p^ - w x q_GNSS
                 takes the base's velocity as exactly zero, which makes three combinations of
                 the residuals (J^p - s' Omega J^q) noise-free; a finite ``gnss_velocity``
                 (m/s, white per sample) adds independent noise to J^p instead (a GNSS velocity
                 solution, or a base that is not perfectly still), and R has full rank;
``turn_jumps``   the attitude jump of a finite turn: a turn through angle theta about the
                 instrument axis n, read by gyros with scale factor S^g, leaves the attitude
                 error ``delta beta = theta M diag(S^g) n`` (ox), applied at each turn of a
                 rotation schedule (and to dq, dp as an impulse of v: Q, P times delta beta);
``turn_scale``   the gyros' scale factor at turn rates, apart from the one at the Earth rate
                 (a gyro's scale factor depends on the rate: 1e-4 rad/s and ~1 rad/s lie in other
                 ranges): random constants ``st1..3`` that only the turn jumps use, while
                 ``gyro_scale`` (``sg``) acts on the Earth rate; None (default): one factor serves both.

The turn from orientation M_i to M_j (:func:`turn_between`) is the rotation M_j M_i^T about an
ox axis n: a quarter turn by +90 deg about the axis of its antisymmetric part, a half turn by
+180 deg about the axis with the positive largest component.  So ``z180`` and ``z90`` turn
always the same way about the vertical (a carousel: delta beta3 = +pi S^g_3 per z180 turn),
and ``z180x180`` turns by 180 deg about up, north, up, north.

:func:`extend_model` appends the states to a :class:`~gravalign.ContinuousModel`;
:func:`~gravalign.rotation.turn_schedule` builds the schedule with the jumps
(:class:`~gravalign.rotation.TurnStep`, the last step of each dwell); :func:`gravalign.aids.aided_prior`
(``imu=``) gives the new states their sigmas;
:class:`ImuTruth` and :func:`draw_truth` are the simulator's side
(:func:`gravalign.simulation.simulate`, ``imu=``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from gravalign._frames import columns, fixed_base_vectors, skew
from gravalign.units import DEG_PER_RTH, PPM
from gravalign.validation import check_instance, check_range, check_real_array, check_seed

__all__ = [
    "IMU_STATE_GROUPS",
    "ImuErrors",
    "ImuTruth",
    "draw_truth",
    "extend_model",
    "parse_imu",
    "turn_between",
]

IMU_STATE_GROUPS = ("sa", "sg", "st", "cq")  #: groups of the states this module adds
_SF_UNITS = {"ppm": PPM, "": 1.0}
_ARW_UNITS = {"deg/rth": DEG_PER_RTH, "rad/rts": 1.0}
_TIME_UNITS = {"s": 1.0, "min": 60.0, "h": 3600.0}
_NUM = r"([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)"


@dataclass(frozen=True)
class ImuErrors:
    """Error sources beyond eq. (6) (module docstring); all zero: the paper's model.

    Parameters
    ----------
    accel_scale : float
        Sigma of each accelerometer scale factor (random constant), dimensionless, [0, 1e-2].
    gyro_scale : float
        Sigma of each gyro scale factor, dimensionless, [0, 1e-2].
    arw : float
        Gyro angle random walk, rad/sqrt(s), [0, 1e-3].
    gnss_sigma : float
        Stationary sigma of the correlated GNSS position error per axis, m, [0, 1e3].
    gnss_tau : float
        Its correlation time, s, [1, 1e9].
    gnss_velocity : float
        White noise of J^p per sample and axis, m/s, [0, 1e3] (0: the fixed-base assumption).
    turn_jumps : bool
        Apply the attitude jump theta S^g at each turn of a schedule (needs gyro_scale > 0, or
        turn_scale > 0).
    turn_scale : float or None
        Sigma of the gyros' scale factor at turn rates, apart from the Earth-rate one, [0, 1e-2];
        None: the Earth-rate factor ``gyro_scale`` serves the turns too.
    """

    accel_scale: float = 0.0
    gyro_scale: float = 0.0
    arw: float = 0.0
    gnss_sigma: float = 0.0
    gnss_tau: float = 3600.0
    gnss_velocity: float = 0.0
    turn_jumps: bool = True
    turn_scale: float | None = None

    def __post_init__(self) -> None:
        if self.turn_scale is not None:
            object.__setattr__(self, "turn_scale", check_range("turn_scale", self.turn_scale, 0.0, 1e-2))
        for name, lo, hi in (
            ("accel_scale", 0.0, 1e-2),
            ("gyro_scale", 0.0, 1e-2),
            ("arw", 0.0, 1e-3),
            ("gnss_sigma", 0.0, 1e3),
            ("gnss_tau", 1.0, 1e9),
            ("gnss_velocity", 0.0, 1e3),
        ):
            object.__setattr__(self, name, check_range(name, getattr(self, name), lo, hi))
        if not isinstance(self.turn_jumps, (bool, np.bool_)):
            raise ValueError(f"turn_jumps must be True or False, got {self.turn_jumps!r}")

    @property
    def any(self) -> bool:
        """True if any error source is on."""
        return bool(
            self.accel_scale or self.gyro_scale or self.arw or self.gnss_sigma or self.gnss_velocity or self.turn_scale
        )

    @property
    def turn_factor(self) -> float:
        """Sigma of the scale factor the turn jumps use (``turn_scale``, else ``gyro_scale``)."""
        return self.gyro_scale if self.turn_scale is None else self.turn_scale

    @property
    def state_names(self) -> tuple:
        """Names of the states it adds, in order (sa, sg, cq; each group only when on)."""
        out = []
        for grp, on in (
            ("sa", self.accel_scale),
            ("sg", self.gyro_scale),
            ("st", self.turn_scale),
            ("cq", self.gnss_sigma),
        ):
            if on:
                out += [f"{grp}{i}" for i in (1, 2, 3)]
        return tuple(out)

    @property
    def noise_names(self) -> tuple:
        """Names of the white noises it adds to the process (ARW, the Gauss-Markov driver)."""
        return tuple([f"uarw{i}" for i in (1, 2, 3)] if self.arw else []) + tuple(
            [f"ucq{i}" for i in (1, 2, 3)] if self.gnss_sigma else []
        )

    @property
    def sigmas(self) -> dict:
        """State name -> prior sigma (SI; the stationary sigma for cq)."""
        s = {"sa": self.accel_scale, "sg": self.gyro_scale, "st": self.turn_scale or 0.0, "cq": self.gnss_sigma}
        return {nm: s[nm[:-1]] for nm in self.state_names}

    @property
    def label(self) -> str:
        """Its options in the command-line grammar (empty when nothing is on)."""
        parts = []
        if self.accel_scale or self.gyro_scale:
            parts.append(
                f"--scale-factor accel={self.accel_scale / PPM:g}ppm,gyro={self.gyro_scale / PPM:g}ppm"
                + (f",turn={self.turn_scale / PPM:g}ppm" if self.turn_scale is not None else "")
            )
        elif self.turn_scale is not None:
            parts.append(f"--scale-factor turn={self.turn_scale / PPM:g}ppm")
        if self.arw:
            parts.append(f"--arw {self.arw / DEG_PER_RTH:g}deg/rth")
        if self.gnss_sigma:
            parts.append(f"--gnss-markov {self.gnss_sigma:g}m:{self.gnss_tau:g}s")
        if self.gnss_velocity:
            parts.append(f"--gnss-velocity {self.gnss_velocity:g}")
        if not self.turn_jumps:
            parts.append("--no-turn-jumps")
        return " ".join(parts)


def parse_imu(
    scale_factor: str | None = None,
    arw: str | None = None,
    gnss_markov: str | None = None,
    gnss_velocity=None,
    turn_jumps: bool = True,
) -> ImuErrors:
    """An :class:`ImuErrors` from the command-line options.

    Parameters
    ----------
    scale_factor : str, optional
        ``accel=1ppm,gyro=1ppm[,turn=2ppm]`` (any may be left out; unit ppm, or none: a plain
        fraction; ``turn=``: a scale factor of the turns apart from the Earth-rate one).
    arw : str, optional
        ``0.001deg/rth`` (deg per sqrt(hour)) or ``1e-6rad/rts`` (rad per sqrt(second)).
    gnss_markov : str, optional
        ``SIGMA m:TAU`` with TAU in s, min or h, e.g. ``0.3m:30min``.
    gnss_velocity : float or str, optional
        m/s per sample.
    turn_jumps : bool
        Attitude jumps of the turns.

    Returns
    -------
    ImuErrors

    Examples
    --------
    >>> parse_imu("accel=1ppm,gyro=2ppm").gyro_scale
    2e-06
    """
    kw = {"turn_jumps": turn_jumps}
    if scale_factor:
        for part in filter(None, (p.strip() for p in str(scale_factor).split(","))):
            m = re.fullmatch(r"(accel|gyro|turn)=" + _NUM + r"(ppm)?", part)
            if not m:
                raise ValueError(
                    f"scale_factor (--scale-factor) must be 'accel=Xppm,gyro=Yppm[,turn=Zppm]' (X, Y, Z >= 0), "
                    f"got {part!r}"
                )
            key = {"accel": "accel_scale", "gyro": "gyro_scale", "turn": "turn_scale"}[m.group(1)]
            if key in kw:
                raise ValueError(f"scale-factor gives {m.group(1)!r} twice")
            kw[key] = float(m.group(2)) * _SF_UNITS[m.group(3) or ""]
    if arw:
        m = re.fullmatch(_NUM + r"\s*(deg/rth|rad/rts)", str(arw).strip())
        if not m:
            raise ValueError(
                f"arw must be a number >= 0 with unit deg/rth or rad/rts, e.g. '0.001deg/rth', got {arw!r}"
            )
        kw["arw"] = float(m.group(1)) * _ARW_UNITS[m.group(2)]
    if gnss_markov:
        m = re.fullmatch(_NUM + r"m:" + _NUM + r"(s|min|h)", str(gnss_markov).strip())
        if not m:
            raise ValueError(
                f"gnss_markov (--gnss-markov) must be 'SIGMAm:TAU' with TAU in s, min or h, e.g. '0.3m:30min', "
                f"got {gnss_markov!r}"
            )
        kw["gnss_sigma"] = float(m.group(1))
        kw["gnss_tau"] = float(m.group(2)) * _TIME_UNITS[m.group(3)]
    if isinstance(gnss_velocity, (bool, np.bool_)):
        raise ValueError(f"gnss_velocity must be a number in [0, 1e3] m/s or its text, got {gnss_velocity!r}")
    if gnss_velocity is not None and not (isinstance(gnss_velocity, str) and gnss_velocity == ""):
        try:
            kw["gnss_velocity"] = float(gnss_velocity)
        except (TypeError, ValueError):
            raise ValueError(
                f"gnss_velocity (--gnss-velocity) must be a number in [0, 1e3] m/s, got {gnss_velocity!r}"
            ) from None
    return ImuErrors(**kw)


def _rows(names, grp):
    return [columns(names, (f"{grp}{i}",))[0] if f"{grp}{i}" in names else None for i in (1, 2, 3)]


def _specific_force(exp, prec):
    """F = -G0(q) - Omega p on the fixed base, in ox (m/s^2): G0 the central field."""
    w, q, p = fixed_base_vectors(exp, prec)
    R = prec.num(exp.site.radius)
    gm = prec.num(exp.site.gm)
    return q * (gm / R**3) - (-skew(w)) @ p


def _gyro_type(prec, exp):
    """(Q, P): a gyro-type input c (ox) enters dq' as Q c, dp' as P c, beta' as c."""
    _, q, p = fixed_base_vectors(exp, prec)
    return skew(q), skew(p)


def extend_model(m, imu: ImuErrors, orientation, prec):
    """Append the states, noises and residual noise of ``imu`` to a continuous model.

    Parameters
    ----------
    m : ContinuousModel
        Eqs. (3)-(6) (before the aids).
    imu : ImuErrors
        The error sources.
    orientation : (3, 3) nested sequence or None
        Instrument axes -> ox (None: I).
    prec : Precision
        Working type.

    Returns
    -------
    ContinuousModel
        With ``imu.state_names`` appended to the states, ``imu.noise_names`` to the noises and,
        for ``gnss_velocity``, three white columns on the J^p rows of E (R of full rank).
    """
    from dataclasses import replace as dc_replace

    names = list(m.state_names)
    meas = list(m.meas_names)
    n, l, mu = m.n, m.H.shape[0], m.Gw.shape[1]
    new, noise = imu.state_names, imu.noise_names
    k, kn = len(new), len(noise)
    F = prec.zeros(n + k, n + k)
    F[:n, :n] = m.F
    Gw = prec.zeros(n + k, mu + kn)
    Gw[:n, :mu] = m.Gw
    H = prec.zeros(l, n + k)
    H[:, :n] = m.H
    allnames = names + list(new)
    M = prec.eye(3) if orientation is None else prec.array(orientation)
    w, q, p = fixed_base_vectors(m.exp, prec)
    Q, P, Om = skew(q), skew(p), -skew(w)
    rq, rp, rb = _rows(allnames, "dq"), _rows(allnames, "dp"), _rows(allnames, "beta")

    def put(A, rows, col, vec):
        for i, r in enumerate(rows):
            if r is not None:
                A[r, col] = A[r, col] + vec[i]

    def gyro_input(A, col, c):
        put(A, rq, col, Q @ c)
        put(A, rp, col, P @ c)
        put(A, rb, col, c)

    if imu.accel_scale:
        Fs = _specific_force(m.exp, prec)
        Fi = M.T @ Fs  # specific force in instrument axes
        for j in range(3):
            put(F, rp, columns(allnames, (f"sa{j + 1}",))[0], M[:, j] * Fi[j])
    if imu.gyro_scale:
        wi = M.T @ w  # Earth rate in instrument axes
        for j in range(3):
            gyro_input(F, columns(allnames, (f"sg{j + 1}",))[0], M[:, j] * wi[j])
    col = mu
    if imu.arw:
        a = prec.num(imu.arw)
        for j in range(3):
            gyro_input(Gw, col, M[:, j] * a)
            col += 1
    if imu.gnss_sigma:
        tau, s = prec.num(imu.gnss_tau), prec.num(imu.gnss_sigma)
        mq, mp = _rows(meas, "Jq"), _rows(meas, "Jp")
        eps_sign = m.variant.epsp_sign
        for j in range(3):
            c = columns(allnames, (f"cq{j + 1}",))[0]
            F[c, c] = -1 / tau
            Gw[c, col] = prec.sqrt(2 / tau) * s
            col += 1
            e = prec.zeros(3)
            e[j] = prec.num(1)
            put(H, mq, c, e)
            put(H, mp, c, (Om @ e) * eps_sign)
    E, R = m.E, m.R
    if imu.gnss_velocity:
        mp = [r for r in _rows(meas, "Jp") if r is not None]
        E = prec.zeros(l, m.E.shape[1] + len(mp))
        E[:, : m.E.shape[1]] = m.E
        R = prec.zeros(l, l)
        R[:, :] = m.R
        sv = prec.num(imu.gnss_velocity)
        for i, r in enumerate(mp):  # eps = E (eps^q, eps^v): a unit column, variance in R
            E[r, m.E.shape[1] + i] = prec.num(1)
            R[r, r] = R[r, r] + sv**2
    return dc_replace(
        m,
        F=F,
        Gw=Gw,
        Qc=Gw @ Gw.T,
        H=H,
        R=R,
        E=E,
        state_names=tuple(allnames),
        noise_names=tuple(m.noise_names) + noise,
    )


# ------------------------------------------------------------------ turns
def turn_between(M_prev, M_next):
    """The turn from orientation M_prev to M_next: (axis n in ox, quarter turns k), angle k pi/2.

    The rotation M_next M_prev^T must be a quarter or half turn about a coordinate axis (every
    schedule of :mod:`gravalign.rotation`).  Quarter turn: +90 deg about the axis of its
    antisymmetric part; half turn: +180 deg about the axis with the positive largest component.

    Parameters
    ----------
    M_prev, M_next : (3, 3) integer nested sequences
        Instrument axes -> ox before and after.

    Returns
    -------
    n : tuple of 3 ints
        Unit axis in ox.
    k : int
        0 (no turn), 1 (+90 deg) or 2 (+180 deg).
    """
    A, B = (check_real_array(nm, M, shape=(3, 3)) for nm, M in (("M_prev", M_prev), ("M_next", M_next)))
    for nm, M in (("M_prev", A), ("M_next", B)):
        if not np.array_equal(M, np.round(M)) or not np.allclose(M @ M.T, np.eye(3)):
            raise ValueError(
                f"{nm} must be a signed permutation matrix (integer entries, orthogonal), got {M.tolist()}"
            )
    A, B = A.astype(int), B.astype(int)
    R = B @ A.T
    tr = int(np.trace(R))
    if tr == 3:
        return (0, 0, 0), 0
    if tr == 1:
        n = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) // 2
        return tuple(int(x) for x in n), 1
    if tr == -1:
        S = (R + np.eye(3, dtype=int)) // 2  # n n^T
        i = int(np.argmax(np.diag(S)))
        n = S[:, i]
        return tuple(int(x) for x in n), 2
    raise ValueError(f"turn from {M_prev} to {M_next} is not a quarter or half turn about an axis")


@dataclass(frozen=True)
class ImuTruth:
    """Realised values of the error sources for :func:`gravalign.simulation.simulate`.

    Attributes
    ----------
    accel_scale, gyro_scale : (3,) tuples
        Scale factors per instrument axis (dimensionless).
    arw : float
        rad/sqrt(s): white rate noise, constant over each RK4 step dt with sigma arw / sqrt(dt).
    gnss_sigma, gnss_tau : float
        Gauss-Markov GNSS position error b (m, s): q_GNSS = q + n + b (so the model's c = -b).
    gnss_velocity : float
        m/s: white noise subtracted from J^p.
    turn_jumps : bool
        Apply the turn jumps (gyro scale factors times the turn angle).
    turn_scale : (3,) tuple or None
        The scale factors of the turns apart from the Earth-rate ones (None: ``gyro_scale``).
    seed : int
        Seed of the ARW, Gauss-Markov and velocity noises.
    gnss_b0 : 3-tuple or None
        b(0), m (None: drawn from the stationary law); an INS set at the GNSS fix of t = 0 needs it.
    """

    accel_scale: tuple = (0.0, 0.0, 0.0)
    gyro_scale: tuple = (0.0, 0.0, 0.0)
    arw: float = 0.0
    gnss_sigma: float = 0.0
    gnss_tau: float = 3600.0
    gnss_velocity: float = 0.0
    turn_jumps: bool = True
    seed: int = 0
    gnss_b0: tuple | None = None
    turn_scale: tuple | None = None


def draw_truth(imu: ImuErrors, seed: int) -> ImuTruth:
    """A seeded :class:`ImuTruth` with scale factors drawn from the sigmas of ``imu``.

    Parameters
    ----------
    imu : ImuErrors
        The error model.
    seed : int
        Seed.

    Returns
    -------
    ImuTruth
    """
    check_instance("imu", imu, ImuErrors, "an ImuErrors")
    seed = check_seed(seed)
    if seed >= 2**63 - 1:
        raise ValueError(f"seed must lie in [0, 2^63 - 2] (seed + 1 seeds the noise), got {seed}")
    rng = np.random.default_rng(seed)
    sa = tuple(float(x) for x in imu.accel_scale * rng.standard_normal(3))
    sg = tuple(float(x) for x in imu.gyro_scale * rng.standard_normal(3))
    st = None
    if imu.turn_scale is not None:  # drawn after the others: their draws stay as they were
        st = tuple(float(x) for x in imu.turn_scale * rng.standard_normal(3))
    return ImuTruth(
        accel_scale=sa,
        gyro_scale=sg,
        arw=imu.arw,
        gnss_sigma=imu.gnss_sigma,
        gnss_tau=imu.gnss_tau,
        gnss_velocity=imu.gnss_velocity,
        turn_jumps=imu.turn_jumps,
        seed=int(seed) + 1,
        turn_scale=st,
    )
