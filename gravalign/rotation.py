"""IMU rotation (indexing): known instrument-axis orientations held for a dwell each.

Gyro errors v and accelerometer errors f are fixed in the instrument axes; with the IMU turned
by a rotation M (instrument axes -> ox) they enter eq. (3) as M v, M f
(:func:`gravalign.model.continuous_model`, ``orientation=``).  A schedule makes the model
piecewise constant: it is discretised per orientation and run as a
:class:`~gravalign.discretisation.ModelSchedule`, each orientation for ``dwell / h`` steps.

Schedules (Rz, Rx: turns by the angle about ox3 up and ox1 east):

``none``      one orientation, I (the unturned IMU);
``z180``      two positions: I, Rz(180);
``z90``       four positions: I, Rz(90), Rz(180), Rz(270);
``z180x180``  four positions with a flip about the east axis: I, Rz(180), Rx(180), Rx(180) Rz(180),
              so every instrument axis, the vertical one included, spends half the period reversed.

The turns themselves are taken as instantaneous (their duration, seconds, against dwells of
minutes).  Command-line grammar (:func:`parse_rotation`): ``KIND:DWELL`` with DWELL a number
and unit s, min or h, e.g. ``z180:30min``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from gravalign.params import check_choice, check_positive, check_range

__all__ = ["ROTATION_KINDS", "ROTATION_GRAMMAR", "RotationSchedule", "parse_rotation", "orientations",
           "model_schedule"]

ROTATION_KINDS = ("none", "z180", "z90", "z180x180")
ROTATION_GRAMMAR = ("'KIND:DWELL' with KIND one of z180, z90, z180x180 and DWELL a positive number "
                    "with unit s, min or h, e.g. 'z180:30min'")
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
    kind = check_choice("rotation kind", kind, ROTATION_KINDS)
    mats = {"none": [_rz(0)], "z180": [_rz(0), _rz(2)], "z90": [_rz(k) for k in range(4)],
            "z180x180": [_rz(0), _rz(2), _RX180, _RX180 @ _rz(2)]}[kind]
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
        return int(round(c))


def parse_rotation(spec) -> RotationSchedule:
    """A :class:`RotationSchedule` from ``KIND:DWELL`` (``None``, ``""``, ``"none"``: no rotation).

    Parameters
    ----------
    spec : str, RotationSchedule or None
        E.g. ``"z90:30min"`` (dwell units s, min, h); a schedule is returned as is.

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
        raise ValueError(f"rotation must be {ROTATION_GRAMMAR}; got {spec!r}")
    dwell = float(m.group(2)) * _DWELL_UNITS[m.group(3)]
    if dwell <= 0:
        raise ValueError(f"rotation dwell must be > 0; got {spec!r}; accepted: {ROTATION_GRAMMAR}")
    return RotationSchedule(m.group(1), dwell)


def model_schedule(exp, rotation=None, aids=(), precision=None, **options):
    """The discrete model of eq. (8) for an experiment, an indexing schedule and aids.

    Parameters
    ----------
    exp : Experiment
        Site, sensors, step h.
    rotation : RotationSchedule, spec string or None
        None or kind "none": the constant model (a :class:`DiscreteModel`).
    aids : sequence of Aid or specs
        Attitude / azimuth aids.
    precision : Precision or int, optional
        Working precision.
    **options
        Passed to :func:`~gravalign.model.continuous_model` (``variant``, ``dims``).

    Returns
    -------
    DiscreteModel or ModelSchedule
        One discretisation per orientation, each applied for ``dwell / h`` steps.
    """
    from gravalign.discretisation import ModelSchedule, discrete_model
    rot = parse_rotation(rotation)
    if rot.kind == "none":
        return discrete_model(exp, precision, aids=aids, **options)
    c = rot.steps_per_dwell(exp.h)
    models = tuple(discrete_model(exp, precision, aids=aids, orientation=M, **options) for M in rot.matrices)
    return ModelSchedule(models, (c,) * len(models))
