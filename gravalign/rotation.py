"""IMU rotation (indexing): known instrument-axis orientations held for a dwell each.

Gyro errors v and accelerometer errors f are fixed in the instrument axes; with the IMU turned
by a rotation M (instrument axes -> ox) they enter eq. (3) as M v, M f
(:func:`gravalign.continuous_model`, ``orientation=``).  A schedule makes the model
piecewise constant: it is discretised per orientation and run as a
:class:`~gravalign.ModelSchedule`, each orientation for ``dwell / h`` steps.

Schedules (Rz, Rx: turns by the angle about ox3 up and ox1 east):

* ``none``: one orientation, I (the unturned IMU);
* ``z180``: two positions, I, Rz(180);
* ``z90``: four positions, I, Rz(90), Rz(180), Rz(270);
* ``z180x180``: four positions with a flip about the east axis, I, Rz(180), Rx(180), Rx(180) Rz(180),
  so every instrument axis, the vertical one included, spends half the period reversed.

The turns themselves are taken as instantaneous (their duration, seconds, against dwells of
minutes).  Command-line grammar (:func:`parse_rotation`): ``KIND:DWELL`` with DWELL a number
and unit s, min or h, e.g. ``z180:30min``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cache

import numpy as np

from gravalign._discretisation import DiscreteModel, ModelSchedule, discrete_model, discretise
from gravalign._frames import columns
from gravalign._params import check_experiment
from gravalign.imu_errors import _gyro_type, _rows, turn_between
from gravalign.validation import check_choice, check_positive, check_range

__all__ = [
    "ROTATION_KINDS",
    "ROTATION_GRAMMAR",
    "RotationSchedule",
    "parse_rotation",
    "orientations",
    "model_schedule",
    "TurnStep",
    "turn_step",
    "turn_schedule",
]

#: the indexing schedules (the module docstring: their orientations)
ROTATION_KINDS = ("none", "z180", "z90", "z180x180")
ROTATION_GRAMMAR = (
    "'KIND:DWELL' with KIND one of z180, z90, z180x180 and DWELL a positive number "
    "with unit s, min or h, e.g. 'z180:30min'"
)
_DWELL_UNITS = {"s": 1.0, "min": 60.0, "h": 3600.0}


def _rz(k: int):
    """Rz(90 k deg) with exact integer entries."""
    c, s = ((1, 0), (0, 1), (-1, 0), (0, -1))[k % 4]
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=int)


_RX180 = np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]], dtype=int)


def orientations(kind: str) -> tuple:
    """The instrument-to-ox rotations of a schedule, as tuples of exact integer tuples.

    Parameters
    ----------
    kind : str
        One of :data:`ROTATION_KINDS`.

    Returns
    -------
    tuple of (3, 3) nested int tuples
        One per position (1, 2 or 4).
    """
    return _orientations(check_choice("rotation kind", kind, ROTATION_KINDS))


@cache
def _orientations(kind: str) -> tuple:
    """:func:`orientations` of a checked kind (made once: the simulator asks at every substep)."""
    mats = {
        "none": [_rz(0)],
        "z180": [_rz(0), _rz(2)],
        "z90": [_rz(k) for k in range(4)],
        "z180x180": [_rz(0), _rz(2), _RX180, _RX180 @ _rz(2)],
    }[kind]
    return tuple(tuple(tuple(int(x) for x in row) for row in M) for M in mats)


@dataclass(frozen=True)
class RotationSchedule:
    """A periodic indexing schedule.

    Parameters
    ----------
    kind : str
        One of :data:`ROTATION_KINDS`.
    dwell : float
        Time in each orientation, s, > 0 (a multiple of the filter step h when used).

    Attributes
    ----------
    kind : str
        As given (checked).
    dwell : float
        s.
    """

    kind: str = "none"
    dwell: float = 1800.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", check_choice("rotation kind", self.kind, ROTATION_KINDS))
        # a dwell beyond a year is no indexing schedule (and 1e300 h would overflow the step count)
        object.__setattr__(self, "dwell", check_range("rotation dwell", self.dwell, 1e-3, 3.2e7))

    @property
    def matrices(self) -> tuple:
        """Instrument-to-ox rotations, one per position."""
        return orientations(self.kind)

    @property
    def period(self) -> float:
        """Seconds per period."""
        return self.dwell * len(self.matrices)

    @property
    def label(self) -> str:
        """Its spec, ``KIND:DWELLmin`` (``"none"`` without rotation)."""
        return "none" if self.kind == "none" else f"{self.kind}:{self.dwell / 60:g}min"

    def at(self, t: float) -> np.ndarray:
        """The orientation held at time t; segment k covers [k d, (k+1) d).

        Parameters
        ----------
        t : float
            Time, s.

        Returns
        -------
        (3, 3) array
            Instrument-to-ox rotation, float.
        """
        k = int(np.floor(float(t) / self.dwell + 1e-9)) % len(self.matrices)
        return np.array(self.matrices[k], dtype=float)

    def steps_per_dwell(self, h: float) -> int:
        """dwell / h, which must be a whole number >= 1.

        Parameters
        ----------
        h : float
            Filter step, s, > 0.

        Returns
        -------
        int
            Steps per position.
        """
        c = self.dwell / check_positive("h", h)
        if c < 1 - 1e-9 or abs(c - round(c)) > 1e-9 * max(1.0, c):
            raise ValueError(f"rotation dwell must be a multiple of the step h = {h:g} s, got {self.dwell:g} s")
        if c > 1e9:
            raise ValueError(
                f"rotation dwell must be at most 1e9 steps of h = {h:g} s (dwell {self.dwell:g} s is "
                f"{c:.3g} steps): ask for a shorter dwell or a longer step h"
            )
        return int(round(c))


def parse_rotation(spec, name: str = "spec") -> RotationSchedule:
    """A :class:`RotationSchedule` from ``KIND:DWELL`` (``None``, ``""``, ``"none"``: no rotation).

    Parameters
    ----------
    spec : str, RotationSchedule or None
        E.g. ``"z90:30min"`` (dwell units s, min, h); a schedule is returned as is.
    name : str
        The parameter's name in the caller (``"rotation"``, ``"rotations[2]"``), quoted by the
        error messages.

    Returns
    -------
    RotationSchedule
        dwell in s.

    Examples
    --------
    >>> parse_rotation("z90:30min").period
    7200.0
    """
    if isinstance(spec, RotationSchedule):
        return spec
    if spec is None or str(spec).strip() in ("", "none"):
        return RotationSchedule("none")
    m = re.fullmatch(r"\s*(z180x180|z180|z90):([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)(s|min|h)\s*", str(spec))
    if not m:
        raise ValueError(f"{name} must be a rotation {ROTATION_GRAMMAR}; got {spec!r}")
    dwell = float(m.group(2)) * _DWELL_UNITS[m.group(3)]
    if dwell <= 0:
        raise ValueError(f"{name}: the rotation dwell must be > 0; got {spec!r}; accepted: {ROTATION_GRAMMAR}")
    try:
        return RotationSchedule(m.group(1), dwell)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def model_schedule(exp, rotation=None, aids=(), precision=None, **options):
    """The discrete model of eq. (8) for an experiment, an indexing schedule and aids.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, step h.
    rotation : RotationSchedule, spec string or None
        None or kind "none": the constant model (a :class:`~gravalign.DiscreteModel`).
    aids : sequence of Aid or specs
        Attitude / azimuth aids.
    precision : Precision or int, optional
        Working precision.
    **options
        Passed to :func:`~gravalign.continuous_model` (``variant``, ``dims``, ``imu``); with
        ``imu`` gyro scale factors and ``turn_jumps``, the last step of each dwell ends with the
        turn's attitude jump (:func:`turn_schedule`).

    Returns
    -------
    DiscreteModel or ModelSchedule
        One discretisation per orientation, each applied for ``dwell / h`` steps.
    """
    check_experiment(exp)
    rot = parse_rotation(rotation, "rotation")
    if rot.kind == "none":
        return discrete_model(exp, precision, aids=aids, **options)
    c = rot.steps_per_dwell(exp.h)
    models = tuple(discrete_model(exp, precision, aids=aids, orientation=M, **options) for M in rot.matrices)
    imu = options.get("imu")
    if imu is not None and imu.turn_factor and imu.turn_jumps:  # finite turns: attitude jumps (imu_errors)
        return turn_schedule(models, rot.matrices, c)
    return ModelSchedule(models, (c,) * len(models))


# ------------------------------------------------ turns of a real IMU: the attitude jump of each turn
def _jump_matrix(model, jump, prec):
    """I + J: the state jump of a turn, J acting on the turn's scale-factor columns: ``st`` where
    the turns have a factor of their own (``ImuErrors.turn_scale``), else ``sg`` (module docstring).
    """
    M_prev, n_ox, k = jump
    names = list(model.state_names)
    N = model.n
    T = prec.eye(N)
    grp = "st" if "st1" in names else "sg"
    if k == 0 or f"{grp}1" not in names:
        return T
    Q, P = _gyro_type(prec, model.exp)
    A = prec.array(M_prev)
    theta = prec.num(k) * prec.pi / 2
    ni = A.T @ prec.array(n_ox)  # turn axis in instrument axes
    rq, rp, rb = _rows(names, "dq"), _rows(names, "dp"), _rows(names, "beta")
    for j in range(3):
        c = columns(names, (f"{grp}{j + 1}",))[0]
        d = A[:, j] * (ni[j] * theta)  # delta beta per unit S^g_j, ox
        for rows, vec in ((rq, Q @ d), (rp, P @ d), (rb, d)):
            for i, r in enumerate(rows):
                if r is not None:
                    T[r, c] = T[r, c] + vec[i]
    return T


@dataclass(frozen=True)
class TurnStep(DiscreteModel):
    """The last step of a dwell, ending with a turn: x(k) = (I + J) Phi x(k-1), measured with the
    H, R of the orientation after the turn.

    Attributes
    ----------
    after : ContinuousModel
        The model of the orientation after the turn (its H, R, E are used).
    jump : tuple
        (M_prev, n_ox, quarter turns) of :func:`~gravalign.imu_errors.turn_between`.
    """

    after: object = None
    jump: tuple = field(default=((), (0, 0, 0), 0))

    def at_precision(self, precision) -> TurnStep:
        """Rebuilt from its definition at another precision (the Arb reference)."""
        return turn_step(self.model.at_precision(precision), self.after.at_precision(precision), self.h, self.jump)


def turn_step(before, after, h: float, jump) -> TurnStep:
    """A :class:`TurnStep` from the continuous models before and after the turn.

    Parameters
    ----------
    before, after : ContinuousModel
        Models of the orientations before and after (same states).
    h : float
        Step, s.
    jump : tuple
        (M_prev, n_ox, quarter turns).

    Returns
    -------
    TurnStep
    """
    base = discretise(before, h)
    prec = before.precision
    with prec.context():
        Phi = _jump_matrix(before, jump, prec) @ base.Phi
    # the jump acts on the sg columns only, which carry no process noise: Qd, Lq unchanged
    return TurnStep(
        Phi=Phi, Qd=base.Qd, H=after.H, R=after.R, E=after.E, h=h, model=before, Lq=base.Lq, after=after, jump=jump
    )


def turn_schedule(models, matrices, c: int):
    """A schedule of dwells of ``c`` steps whose last step ends with the turn to the next position.

    Parameters
    ----------
    models : sequence of DiscreteModel
        One per orientation (same states), in the schedule's order.
    matrices : sequence of (3, 3) int nested tuples
        The orientations.
    c : int
        Steps per dwell, >= 1.

    Returns
    -------
    ModelSchedule
    """
    out, counts = [], []
    N = len(models)
    for i, dm in enumerate(models):
        nxt = (i + 1) % N
        n_ox, k = turn_between(matrices[i], matrices[nxt])
        ts = turn_step(dm.model, models[nxt].model, dm.h, (matrices[i], n_ox, k))
        if c > 1:
            out += [dm, ts]
            counts += [c - 1, 1]
        else:
            out.append(ts)
            counts.append(1)
    return ModelSchedule(tuple(out), tuple(counts))


# ------------------------------------------------------------------ the simulator's side
