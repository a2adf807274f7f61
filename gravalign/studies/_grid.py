"""A grid of named parameters, and what each name changes in a :class:`~gravalign.case.Case`."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace

import numpy as np

from gravalign._params import SENSOR_GRADES, Sensors
from gravalign._prior import Prior
from gravalign.case import Case

#: name -> (kind, unit, what): every parameter a grid may name.  "float" values are SI numbers,
#: "str" values are specs; ``case`` parameters change the case, ``study`` ones the study's call.
PARAMETERS = {
    "latitude": ("float", "deg", "geographic latitude phi", "case"),
    "h": ("float", "s", "measurement step", "case"),
    "grade": ("str", "", f"sensor grade, one of {', '.join(SENSOR_GRADES)} (sigma^v and sigma^f of eq. (6))", "case"),
    "sig_v": ("float", "rad/s", "gyro sigma^v, eq. (6)", "case"),
    "sig_f": ("float", "m/s^2", "accelerometer sigma^f, eq. (6)", "case"),
    "sigma_q": ("float", "m", "white GNSS position sigma^q, eq. (4)", "case"),
    "variant": ("str", "", "model variant", "case"),
    "rotation": ("str", "", "indexing schedule spec, or 'none'", "case"),
    "aid": ("str", "", "aid spec; several joined by '+'; 'none' for GNSS only", "case"),
    "accel_scale": ("float", "1", "accelerometer scale-factor sigma", "case"),
    "gyro_scale": ("float", "1", "gyro scale-factor sigma", "case"),
    "arw": ("float", "rad/sqrt(s)", "gyro angle random walk", "case"),
    "gnss_sigma": ("float", "m", "Gauss-Markov GNSS position sigma", "case"),
    "gnss_velocity": ("float", "m/s", "white GNSS velocity noise", "case"),
    "prior": ("str", "", "prior init: independent or consistent", "case"),
    "hours": ("float", "h", "horizon T", "case"),
    "form": ("str", "", "filter form", "case"),
    "target": ("float", "m/s^2", "design target on sigma(g1..3)", "study"),
    "margin": ("float", "1", "design margin F (every stated error x (1 + F))", "study"),
    "seed": ("float", "1", "montecarlo: the seed of one draw (an integer)", "study"),
    "headroom": ("float", "1", "design: 1 to find each source's headroom and name the limit, 0 not to", "study"),
}


@dataclass(frozen=True)
class Grid:
    """Named parameters and their values; the points are their Cartesian product, the last name
    varying fastest.

    Attributes
    ----------
    axes : tuple of (str, tuple)
        (name, values) in order; names from :data:`PARAMETERS`, each at most once.
    """

    axes: tuple

    def __post_init__(self) -> None:
        axes = []
        seen = set()
        if isinstance(self.axes, dict):
            object.__setattr__(self, "axes", tuple(self.axes.items()))
        for item in self.axes:
            if not (isinstance(item, tuple) and len(item) == 2):
                raise ValueError(f"grid axes must be (name, values) pairs, got {item!r:.60}")
            name, values = item
            if name not in PARAMETERS:
                raise ValueError(f"grid: parameter must be one of {', '.join(PARAMETERS)}, got {name!r:.40}")
            if name in seen:
                raise ValueError(f"grid: parameter {name!r} given twice")
            seen.add(name)
            if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
                values = (values,)
            values = tuple(_value(name, v) for v in values)
            if not values:
                raise ValueError(f"grid[{name!r}] must hold at least one value")
            if len(set(values)) != len(values):
                raise ValueError(f"grid[{name!r}] holds a value twice: {list(values)}")
            axes.append((name, values))
        if not axes:
            raise ValueError("grid must name at least one parameter")
        object.__setattr__(self, "axes", tuple(axes))

    @property
    def names(self) -> tuple:
        """The parameter names, in order."""
        return tuple(n for n, _ in self.axes)

    @property
    def shape(self) -> tuple:
        """Values per name."""
        return tuple(len(v) for _, v in self.axes)

    @property
    def size(self) -> int:
        """Number of points."""
        return int(np.prod(self.shape))

    def points(self) -> list:
        """Every point as a dict name -> value, in C order (the last name fastest)."""
        return [dict(zip(self.names, vals)) for vals in itertools.product(*(v for _, v in self.axes))]

    def as_dict(self) -> dict:
        """name -> list of values (JSON-ready)."""
        return {n: list(v) for n, v in self.axes}


def _value(name: str, v):
    kind = PARAMETERS[name][0]
    if kind == "float":
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ValueError(f"grid[{name!r}] values must be numbers ({PARAMETERS[name][1]}), got {v!r:.40}")
        v = float(v)
        if not math.isfinite(v):
            raise ValueError(f"grid[{name!r}] values must be finite, got {v!r}")
        return v
    if not isinstance(v, str):
        raise ValueError(f"grid[{name!r}] values must be strings (specs), got {v!r:.40}")
    return v.strip()


def parse_grid(specs) -> Grid:
    """A :class:`Grid` from command-line specs ``name=a:b:step`` (floats: a, a+step, .. <= b) or
    ``name=v1,v2,...``.

    Parameters
    ----------
    specs : sequence of str
        E.g. ``["latitude=0:90:15", "rotation=z180:30min,z180x180:30min"]``.

    Returns
    -------
    Grid

    Examples
    --------
    >>> parse_grid(["latitude=0:90:45", "aid=attitude:1arcsec,none"]).shape
    (3, 2)
    """
    if isinstance(specs, str):
        specs = [specs]
    axes = []
    for spec in specs:
        if not isinstance(spec, str) or "=" not in spec:
            raise ValueError(f"--grid must be NAME=VALUES (e.g. latitude=0:90:15), got {spec!r:.60}")
        name, _, text = spec.partition("=")
        name = name.strip()
        if name not in PARAMETERS:
            raise ValueError(f"--grid: parameter must be one of {', '.join(PARAMETERS)}, got {name!r:.40}")
        if PARAMETERS[name][0] == "float":
            axes.append((name, _floats(name, text)))
        else:
            axes.append((name, tuple(p.strip() for p in _split_specs(text) if p.strip())))
    return Grid(tuple(axes))


def _split_specs(text: str) -> list:
    """Comma-separated specs (an aid spec holds no comma)."""
    return text.split(",")


def _floats(name: str, text: str) -> tuple:
    parts = text.split(":")
    try:
        if len(parts) == 3 and "," not in text:
            a, b, step = (float(p) for p in parts)
            if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(step)) or step <= 0 or b < a:
                raise ValueError
            n = int(math.floor((b - a) / step * (1 + 1e-12))) + 1
            if n > 100_000:
                raise ValueError(f"--grid {name}: {n} values; at most 100000")
            return tuple(float(f"{a + k * step:.12g}") for k in range(n))
        return tuple(float(p) for p in text.split(","))
    except ValueError as exc:
        if str(exc).startswith("--grid"):
            raise
        raise ValueError(
            f"--grid {name} must be a:b:step (step > 0, b >= a) or a comma list of numbers, got {text!r:.60}"
        ) from None


def apply_point(base: Case, point: dict) -> tuple:
    """(the case of one grid point, the study keywords it sets).

    Parameters
    ----------
    base : Case
        The case every point starts from.
    point : dict
        name -> value (:data:`PARAMETERS`).

    Returns
    -------
    case : Case
    study_kwargs : dict
    """
    from gravalign.aids import check_aids

    exp, case = base.exp, {}
    imu = {}
    kwargs = {}
    for name, v in point.items():
        where = PARAMETERS[name][3]
        if where == "study":
            kwargs[name] = v
        elif name in ("latitude", "h", "sig_v", "sig_f", "sigma_q"):
            exp = exp.replace(**{name: v})
        elif name == "grade":
            if v not in SENSOR_GRADES:
                raise ValueError(f"grade must be one of {', '.join(SENSOR_GRADES)}, got {v!r:.40}")
            s = exp.sensors
            exp = exp.replace(sensors=Sensors(lam_v=s.lam_v, lam_f=s.lam_f, **SENSOR_GRADES[v]))
        elif name == "variant":
            case["variant"] = v
        elif name == "rotation":
            case["rotation"] = None if v.lower() == "none" else v
        elif name == "aid":
            case["aids"] = () if v.lower() == "none" else check_aids(tuple(p for p in v.split("+") if p), "aid")
        elif name in ("accel_scale", "gyro_scale", "arw", "gnss_sigma", "gnss_velocity"):
            imu[name] = v
        elif name == "prior":
            case["prior"] = replace(base.prior, init=v) if isinstance(base.prior, Prior) else Prior(init=v)
        elif name in ("hours", "form"):
            case[name] = v
    if imu:
        case["imu"] = replace(base.imu, **imu)
    return base.replace(exp=exp, **case), kwargs
