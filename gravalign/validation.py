"""Validation of every user-given value, in one place: each ``check_*`` names the parameter
and the allowed range in its ``ValueError``.

Also the bounds themselves: :data:`RANGES` (every physical parameter of
:mod:`gravalign.params`), :data:`DPS_MAX` (digits of the high-precision computations) and
what one run may ask of this machine (:data:`~gravalign.budget.TIME_LIMIT_SECONDS`,
:func:`~gravalign.budget.check_budget`, re-exported here).
"""
from __future__ import annotations

import math
import numbers
from typing import TYPE_CHECKING

import numpy as np

from gravalign.budget import MEMORY_LIMIT_BYTES, TIME_LIMIT_SECONDS, check_budget  # noqa: F401 (re-exported)

if TYPE_CHECKING:
    from gravalign.params import Experiment

__all__ = [
    "check_finite", "check_positive", "check_nonnegative", "check_range", "check_digits", "check_count",
    "check_choice", "check_budget", "check_experiment", "check_seed",
    "RANGES", "DPS_MAX", "MEMORY_LIMIT_BYTES", "TIME_LIMIT_SECONDS",
]


def _as_float(name: str, x) -> float:
    """``x`` as a finite float: any real number (numpy scalars, mpmath numbers included);
    booleans and strings are refused (``True`` is not 1.0 and ``'123'`` is not a number here)."""
    if isinstance(x, (bool, np.bool_, str, bytes)):
        raise ValueError(f"{name} must be a real number, got {x!r}")
    try:
        x = float(x)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be a real number, got {x!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x!r}")
    return x


def check_finite(name: str, x) -> float:
    """``x`` as a finite float.

    Parameters
    ----------
    name : str
        Parameter name, quoted by the error message.
    x : real number
        Value (bool and str are refused).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Naming ``name`` when ``x`` is not a finite real number.
    """
    return _as_float(name, x)


def check_positive(name: str, x, maximum: float | None = None) -> float:
    """``x`` as a float in (0, maximum] (maximum default: any finite value).

    Parameters
    ----------
    name : str
        Parameter name, quoted by the error message.
    x : real number
    maximum : float, optional
        Upper bound, inclusive.

    Returns
    -------
    float

    Examples
    --------
    >>> check_positive("h", 20)
    20.0
    >>> check_positive("h", -1)
    Traceback (most recent call last):
    ...
    ValueError: h must be > 0 (allowed range (0, inf)), got -1.0
    """
    x = _as_float(name, x)
    hi = "inf" if maximum is None else f"{maximum:g}"
    if not x > 0 or (maximum is not None and x > maximum):
        op = "must be > 0" if not x > 0 else f"must be <= {hi}"
        raise ValueError(f"{name} {op} (allowed range (0, {hi}]), got {x!r}" if maximum is not None
                         else f"{name} {op} (allowed range (0, inf)), got {x!r}")
    return x


def check_nonnegative(name: str, x, maximum: float | None = None) -> float:
    """``x`` as a float in [0, maximum] (maximum default: any finite value).

    Parameters
    ----------
    name : str
        Parameter name, quoted by the error message.
    x : real number
    maximum : float, optional
        Upper bound, inclusive.

    Returns
    -------
    float
    """
    x = _as_float(name, x)
    if x < 0 or (maximum is not None and x > maximum):
        op = "must be >= 0" if x < 0 else f"must be <= {maximum:g}"
        hi = "inf)" if maximum is None else f"{maximum:g}]"
        raise ValueError(f"{name} {op} (allowed range [0, {hi}), got {x!r}")
    return x


def check_range(name: str, x, lo: float, hi: float) -> float:
    """``x`` as a finite float in ``[lo, hi]``.

    Parameters
    ----------
    name : str
        Parameter name, quoted by the error message.
    x : real number
    lo, hi : float
        Inclusive bounds.

    Returns
    -------
    float
    """
    x = _as_float(name, x)
    if not lo <= x <= hi:
        raise ValueError(f"{name} must lie in [{lo}, {hi}], got {x!r}")
    return x


#: largest ``dps`` a user may ask of the high-precision computations (observability,
#: conditioning): above it an 18 x 18 eigen-decomposition takes minutes (measured: 6 s at 1000)
DPS_MAX = 2000


def check_digits(name: str, dps, minimum: int = 16, maximum: int = DPS_MAX) -> int:
    """Decimal digits of an arbitrary-precision computation, an integer in [minimum, maximum].

    Parameters
    ----------
    name : str
        Parameter name, quoted by the error message.
    dps : int
        An int, a numpy integer or an integral float (bool refused).
    minimum, maximum : int
        Inclusive bounds.

    Returns
    -------
    int

    Examples
    --------
    >>> check_digits("dps", np.int64(30))
    30
    """
    if isinstance(dps, (bool, np.bool_)) or not isinstance(dps, numbers.Real) or \
            not math.isfinite(float(dps)) or float(dps) != int(dps):
        raise ValueError(f"{name} must be an integer number of decimal digits in [{minimum}, {maximum}], "
                         f"got {dps!r}")
    dps = int(dps)
    if not minimum <= dps <= maximum:
        raise ValueError(f"{name} must lie in [{minimum}, {maximum}] decimal digits, got {dps}")
    return dps


def check_count(name: str, x, minimum: int = 0, maximum: int | None = None) -> int:
    """``x`` as an int in ``[minimum, maximum]``.

    Parameters
    ----------
    name : str
        Parameter name, quoted by the error message.
    x : int
        An int, a numpy integer or an integral float (bool and str refused).
    minimum : int
    maximum : int, optional

    Returns
    -------
    int

    Examples
    --------
    >>> check_count("steps", 2.0, minimum=1)
    2
    >>> check_count("steps", 2.7, minimum=1)
    Traceback (most recent call last):
    ...
    ValueError: steps must be an integer in [1, inf], got 2.7
    """
    hi = "inf" if maximum is None else str(maximum)
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        raise ValueError(f"{name} must be an integer in [{minimum}, {hi}], got {x!r}")
    if isinstance(x, numbers.Integral):
        x = int(x)
    else:
        xf = float(x)
        if not math.isfinite(xf) or not xf.is_integer():
            raise ValueError(f"{name} must be an integer in [{minimum}, {hi}], got {x!r}")
        x = int(xf)
    if x < minimum or (maximum is not None and x > maximum):
        raise ValueError(f"{name} must lie in [{minimum}, {hi}], got {x}")
    return x


def check_choice(name: str, x, choices, also: str = ""):
    """``x`` if it is one of ``choices``; else a ``ValueError`` listing them.

    Parameters
    ----------
    name : str
        Parameter name, quoted by the error message.
    x : str
    choices : sequence of str
    also : str
        Extra text for the message (e.g. "or mpNN").

    Returns
    -------
    str
    """
    if not isinstance(x, str) or x not in choices:
        extra = f" ({also})" if also else ""
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}{extra}, got {x!r}")
    return x


def check_experiment(exp, name: str = "exp") -> "Experiment":
    """``exp`` if it is an :class:`~gravalign.params.Experiment`, else a ``ValueError`` naming ``name``.

    Parameters
    ----------
    exp : Experiment
    name : str
        Parameter name, quoted by the error message.

    Returns
    -------
    Experiment
    """
    from gravalign.params import Experiment     # late import: params imports this module

    if not isinstance(exp, Experiment):
        raise ValueError(f"{name} must be an Experiment (e.g. Experiment.paper()), got {type(exp).__name__}")
    return exp


def check_seed(seed, name: str = "seed") -> int:
    """A seed of numpy's default generator.

    Parameters
    ----------
    seed : int
        An integer in [0, 2^63 - 1] (None is refused: runs are reproducible).
    name : str
        Parameter name, quoted by the error message.

    Returns
    -------
    int
    """
    return check_count(name, seed, minimum=0, maximum=2 ** 63 - 1)


#: allowed range of every physical parameter (inclusive; SI units, latitude in degrees).
#: Generous -- any Earth-like or planetary site, sensors from strategic to worse than tactical --
#: but bounded, so that no product of them overflows or loses the model's structure in float64.
RANGES = {
    "latitude": (-90.0, 90.0),        # deg
    "earth_rate": (1e-7, 1e-3),       # rad/s (Venus 3e-7 .. 14 x the Earth's)
    "radius": (1e5, 1e8),             # m (a 100 km moon .. Jupiter)
    "gm": (1e9, 1e18),                # m^3/s^2
    "h": (1e-3, 86400.0),             # s, measurement step
    "lam_v": (0.0, 1.0),              # 1/s
    "lam_f": (0.0, 1.0),              # 1/s
    "sig_v": (0.0, 1e-2),             # rad/s (0.57 deg/s)
    "sig_f": (0.0, 1.0),              # m/s^2 (0.1 g)
    "sigma_q": (0.0, 1e3),            # m
}
