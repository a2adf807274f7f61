"""Parameters of the problem as frozen dataclasses (each value checked by :mod:`gravalign.validation`).

Every number is SI: metres, seconds, radians (latitude is the one exception: it is
given in degrees, as in the paper).  Unit helpers convert from the units a
navigation engineer thinks in (deg/h, mGal, micro-g).

Defaults and their sources
--------------------------
* Earth rate ``u = 7.292115e-5 rad/s``: WGS-84 / IERS nominal value.
* Earth radius ``R = 6 371 000 m``: IUGG mean radius.  The paper gives neither
  (see DIGEST, "What the text leaves open").
* ``GM = 3.986004418e14 m^3/s^2`` (WGS-84): used only by the model variants that
  keep a gravity gradient or a tilt-gravity term, which the paper's eq. (5) drops.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from gravalign._variants import get_variant
from gravalign.units import EARTH_RADIUS, EARTH_RATE, GM
from gravalign.validation import RANGES, check_range


# ---------------------------------------------------------- field checkers
def _triple(name: str, x, check) -> tuple[float, float, float]:
    """Scalar or ordered 3-sequence (list, tuple, 1-D array) -> validated 3-tuple (per-axis)."""
    if isinstance(x, (str, bytes, bool, np.bool_)):
        raise ValueError(f"{name} must be a number or a sequence of 3 numbers (x, y, z), got {x!r}")
    if isinstance(x, numbers.Real) or (isinstance(x, np.ndarray) and x.ndim == 0):
        v = check(name, x)
        return (v, v, v)
    if not isinstance(x, (Sequence, np.ndarray)):
        raise ValueError(
            f"{name} must be a number or an ordered sequence of 3 numbers (x, y, z) "
            f"(list, tuple or array), got {type(x).__name__}"
        )
    seq = list(np.asarray(x, dtype=object).ravel()) if isinstance(x, np.ndarray) else list(x)
    if isinstance(x, np.ndarray) and x.ndim != 1:
        raise ValueError(f"{name} must be a number or a 1-D sequence of 3 numbers, got shape {x.shape}")
    if len(seq) != 3:
        raise ValueError(f"{name} must have 3 components (one per axis), got {len(seq)}")
    return tuple(check(f"{name}[{i}]", s) for i, s in enumerate(seq))  # type: ignore[return-value]


#: allowed surface gravity gm / radius^2, m/s^2 (a small moon .. the Sun): keeps the Schuler rate
#: sqrt(gm / radius^3) of the gradient variants physical
SURFACE_GRAVITY_RANGE = (1e-3, 1e3)


def _ranged(name: str):
    """A checker of one component of the parameter ``name`` against :data:`RANGES`."""
    lo, hi = RANGES[name]
    return lambda nm, x: check_range(nm, x, lo, hi)


#: sensor grades (gyro sigma^v rad/s, accelerometer sigma^f m/s^2 of eq. (6)); "paper" is Sec. 2's
SENSOR_GRADES = {
    "strategic": dict(sig_v=4.85e-10, sig_f=1e-7),  # 1e-4 deg/h, 1e-7 m/s^2
    "paper": dict(sig_v=5e-9, sig_f=1e-6),  # ~0.001 deg/h, 1e-6 m/s^2 (Sec. 2)
    "navigation": dict(sig_v=4.85e-8, sig_f=1e-5),  # 0.01 deg/h, 1e-5 m/s^2
    "tactical": dict(sig_v=4.85e-6, sig_f=1e-3),  # 1 deg/h, 1e-3 m/s^2
}


# ------------------------------------------------------------------ dataclasses
@dataclass(frozen=True)
class Site:
    """The fixed base.

    Parameters
    ----------
    latitude : float
        Geographic latitude phi, degrees, in [-90, 90] (paper: phi, Sec. 1).
    earth_rate : float
        Earth rotation rate u, rad/s (paper: u), > 0.
    radius : float
        Length of the radius vector q, m (the paper's R = ``|q|``), > 0.
    gm : float
        Gravitational parameter, m^3/s^2; only for the gradient / tilt variants.
    """

    latitude: float = 45.0
    earth_rate: float = EARTH_RATE
    radius: float = EARTH_RADIUS
    gm: float = GM

    def __post_init__(self) -> None:
        for name in ("latitude", "earth_rate", "radius", "gm"):
            object.__setattr__(self, name, check_range(name, getattr(self, name), *RANGES[name]))
        g0, (lo, hi) = self.gm / self.radius**2, SURFACE_GRAVITY_RANGE
        if not lo <= g0 <= hi:
            raise ValueError(
                f"gm / radius^2 (surface gravity) must lie in [{lo:g}, {hi:g}] m/s^2, got {g0:.4g} "
                f"(radius = {self.radius:g} m, gm = {self.gm:g} m^3/s^2): change radius and gm together"
            )

    @property
    def at_pole(self) -> bool:
        """True when w lies on ox3 (``|phi|`` = 90 deg): the paper's unobservable case."""
        return abs(self.latitude) == 90.0


@dataclass(frozen=True)
class Sensors:
    """Inertial sensor errors, eq. (6): first-order Gauss-Markov processes.

    Each parameter is a scalar (same on all axes) or three per-axis values.

    Parameters
    ----------
    lam_v : float or 3 floats
        Inverse correlation time lambda^v of the gyro errors v, 1/s, >= 0.
    sig_v : float or 3 floats
        Standard deviation sigma^v of v, rad/s, >= 0.
    lam_f : float or 3 floats
        Inverse correlation time lambda^f of the accelerometer errors f, 1/s, >= 0.
    sig_f : float or 3 floats
        Standard deviation sigma^f of f, m/s^2, >= 0.
    """

    lam_v: Sequence[float] | float = 1e-5
    sig_v: Sequence[float] | float = 5e-9
    lam_f: Sequence[float] | float = 1e-6
    sig_f: Sequence[float] | float = 1e-6

    def __post_init__(self) -> None:
        for name in ("lam_v", "sig_v", "lam_f", "sig_f"):
            object.__setattr__(self, name, _triple(name, getattr(self, name), _ranged(name)))


@dataclass(frozen=True)
class Gnss:
    """GNSS position errors eps^q of eq. (4).

    Parameters
    ----------
    sigma_q : float or 3 floats
        Standard deviation of each component of eps^q, m, >= 0 (paper: 0.1 m).
    """

    sigma_q: Sequence[float] | float = 0.1

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma_q", _triple("sigma_q", self.sigma_q, _ranged("sigma_q")))


_SHORTCUTS = {
    "latitude": "site",
    "radius": "site",
    "earth_rate": "site",
    "gm": "site",
    "lam_v": "sensors",
    "sig_v": "sensors",
    "lam_f": "sensors",
    "sig_f": "sensors",
}


@dataclass(frozen=True, init=False)
class Experiment:
    """Everything a model needs: site, sensors, GNSS, step, variant and dimension.

    Parameters
    ----------
    site, sensors, gnss : Site, Sensors, Gnss
        Default: the paper's (Sec. 2).
    h : float
        Measurement step, s, > 0 (paper: h = 20 s for Figs. 2-7, 100 s for Fig. 1).
    variant : str
        Name of a registered model variant (see :func:`gravalign`).
    dims : int
        3 for the 18-state model, 2 for the paper's 14-state 2D variant.
    **shortcuts
        Fields of the site (``latitude``, ``radius``, ``earth_rate``, ``gm``), of the sensors
        (``lam_v``, ``sig_v``, ``lam_f``, ``sig_f``) or ``sigma_q``, as :meth:`replace` takes them;
        each is also readable as an attribute (``exp.latitude``).

    Examples
    --------
    >>> exp = Experiment(latitude=30.0, sig_f=2e-6)
    >>> exp.latitude, exp.sig_f, exp.h
    (30.0, (2e-06, 2e-06, 2e-06), 20.0)
    """

    site: Site = field(default_factory=Site)
    sensors: Sensors = field(default_factory=Sensors)
    gnss: Gnss = field(default_factory=Gnss)
    h: float = 20.0
    variant: str = "paper"
    dims: int = 3

    def __init__(self, site=None, sensors=None, gnss=None, h=20.0, variant="paper", dims=3, **shortcuts):
        for name, v, cls in (("site", site, Site), ("sensors", sensors, Sensors), ("gnss", gnss, Gnss)):
            object.__setattr__(self, name, cls() if v is None else v)
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "variant", variant)
        object.__setattr__(self, "dims", dims)
        self.__post_init__()
        if shortcuts:
            new = self.replace(**shortcuts)  # checks every name and value
            for name in ("site", "sensors", "gnss"):
                object.__setattr__(self, name, getattr(new, name))

    def __getattr__(self, name: str):
        """``exp.latitude``, ``exp.sig_f``, ``exp.sigma_q``, ...: the site's, sensors' and GNSS's fields."""
        if name in _SHORTCUTS:
            return getattr(object.__getattribute__(self, _SHORTCUTS[name]), name)
        if name == "sigma_q":
            return object.__getattribute__(self, "gnss").sigma_q
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def __post_init__(self) -> None:

        object.__setattr__(self, "h", check_range("h", self.h, *RANGES["h"]))
        if not isinstance(self.variant, str):
            raise ValueError(f"variant must be a variant name (a str), got {self.variant!r}")
        get_variant(self.variant)
        if (
            isinstance(self.dims, (bool, np.bool_))
            or not isinstance(self.dims, numbers.Real)
            or self.dims not in (2, 3)
        ):
            raise ValueError(f"dims must be 2 or 3, got {self.dims!r}")
        object.__setattr__(self, "dims", int(self.dims))
        for name, cls in (("site", Site), ("sensors", Sensors), ("gnss", Gnss)):
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"{name} must be a {cls.__name__}, got {type(getattr(self, name)).__name__}")

    @classmethod
    def paper(cls, **changes) -> Experiment:
        """The paper's experiment of Figs. 2-7 (Sec. 2).

        phi = 45 deg, h = 20 s, sigma^q = 0.1 m, lambda^v = 1e-5 1/s,
        lambda^f = 1e-6 1/s, sigma^v = 5e-9 rad/s, sigma^f = 1e-6 m/s^2.
        Keyword arguments replace fields (``latitude=`` is accepted as a shortcut).
        """
        return cls().replace(**changes)  # the field defaults are the paper's values

    def replace(self, **changes) -> Experiment:
        """A copy with fields changed; ``latitude``, ``radius``, ``earth_rate`` reach the site.

        Parameters
        ----------
        **changes
            Fields of Experiment (``site``, ``sensors``, ``gnss``, ``h``, ``variant``, ``dims``),
            of :class:`Site` (``latitude``, ``earth_rate``, ``radius``, ``gm``), of
            :class:`Sensors` (``lam_v``, ``sig_v``, ``lam_f``, ``sig_f``) or ``sigma_q``.

        Returns
        -------
        Experiment
        """
        allowed = (
            "site",
            "sensors",
            "gnss",
            "h",
            "variant",
            "dims",
            "latitude",
            "radius",
            "earth_rate",
            "gm",
            "lam_v",
            "sig_v",
            "lam_f",
            "sig_f",
            "sigma_q",
        )
        unknown = sorted(set(changes) - set(allowed))
        if unknown:
            raise ValueError(f"unknown experiment parameter(s) {', '.join(unknown)}; allowed: {', '.join(allowed)}")
        site_keys = {k: changes.pop(k) for k in ("latitude", "radius", "earth_rate", "gm") if k in changes}
        sensor_keys = {k: changes.pop(k) for k in ("lam_v", "sig_v", "lam_f", "sig_f") if k in changes}
        if "sigma_q" in changes:
            changes["gnss"] = Gnss(changes.pop("sigma_q"))
        if site_keys:
            changes["site"] = replace(changes.get("site", self.site), **site_keys)
        if sensor_keys:
            changes["sensors"] = replace(changes.get("sensors", self.sensors), **sensor_keys)
        return replace(self, **changes)


def check_experiment(exp, name: str = "exp") -> Experiment:
    """``exp`` if it is an :class:`~gravalign.Experiment`, else a ``ValueError`` naming ``name``.

    Parameters
    ----------
    exp : Experiment
    name : str
        Parameter name, quoted by the error message.

    Returns
    -------
    Experiment
    """
    if not isinstance(exp, Experiment):
        raise ValueError(f"{name} must be an Experiment (e.g. Experiment.paper()), got {type(exp).__name__}")
    return exp
