"""An IMU/GNSS/reference datasheet in TOML, as a datasheet states it, checked field by field.

The format (every value a string ``"NUMBER UNIT"``, or a plain number in the SI unit):

.. code-block:: toml

    [datasheet]
    name = "Navigation-grade IMU (class example)"
    source = "where the values come from"

    [gyro]
    bias_instability = "0.003 deg/h"   # sigma^v of eq. (6)
    correlation_time = "27.8 h"        # 1 / lambda^v of eq. (6)
    arw = "0.002 deg/rth"              # angle random walk
    scale_factor = "5 ppm"
    turn_scale_factor = "5 ppm"        # optional: the scale factor at turn rates, apart

    [accelerometer]
    bias_instability = "10 ug"         # sigma^f of eq. (6); ug = 1e-6 g0, or mGal, m/s^2
    correlation_time = "278 h"         # 1 / lambda^f
    scale_factor = "10 ppm"

    [gnss]
    position_sigma = "0.1 m"           # white, per axis (eq. (4))
    markov_sigma = "0.05 m"            # correlated part (Gauss-Markov), optional
    markov_tau = "1 h"
    velocity_sigma = "0.001 m/s"       # white noise on J^p, optional

    [reference]                        # the attitude reference; its white sigma is designed
    tie = "0.01 arcsec"
    mount = "5 arcsec"
    markov_sigma = "0.05 arcsec"
    markov_tau = "1 h"

    [prior]                            # the state of the INS when the fine alignment starts
    init = "independent"               # or "consistent" (set at the GNSS fix)
    attitude = "20 arcsec"
    position = "10 m"
    velocity = "0.1 m/s"
    gravity = "1 mGal"                 # the anomaly's prior sigma

Units: time ``s``, ``min``, ``h``; angle ``rad``, ``deg``, ``arcmin``, ``arcsec``; rate
``deg/h``, ``rad/s``; ARW ``deg/rth`` (deg/sqrt(h)), ``rad/rts``; acceleration ``m/s^2``,
``mGal``, ``ug`` (micro-g, g0 = 9.80665 m/s^2), ``mg``; scale factors ``ppm``; length ``m``,
``cm``; speed ``m/s``, ``cm/s``.  An unknown section or field, a missing unit, a unit of the
wrong kind or a value outside its range is refused in one line naming the field.  What the model
has no state for (an accelerometer's velocity random walk) is refused by name, never dropped.
"""

from __future__ import annotations

import hashlib
import math
import re
import tomllib
from dataclasses import dataclass, field

from gravalign.units import ARCSEC, DEG, DEG_PER_HOUR, DEG_PER_RTH, HOUR, MGAL, MICRO_G, MINUTE, PPM

_KINDS = {
    "time": {"s": 1.0, "min": MINUTE, "h": HOUR},
    "angle": {"rad": 1.0, "deg": DEG, "arcmin": 60 * ARCSEC, "arcsec": ARCSEC},
    "rate": {"rad/s": 1.0, "deg/h": DEG_PER_HOUR, "deg/s": DEG},
    "arw": {"rad/rts": 1.0, "deg/rth": DEG_PER_RTH},
    "accel": {"m/s^2": 1.0, "m/s2": 1.0, "mgal": MGAL, "ug": MICRO_G, "mg": 1e3 * MICRO_G},
    "ratio": {"ppm": PPM, "1": 1.0},
    "length": {"m": 1.0, "cm": 0.01},
    "speed": {"m/s": 1.0, "cm/s": 0.01},
}
#: section -> field -> (kind, lower, upper) in SI
FIELDS = {
    "datasheet": {"name": ("text", 0, 0), "source": ("text", 0, 0), "class": ("text", 0, 0)},
    "gyro": {
        "bias_instability": ("rate", 0.0, 1e-2),
        "correlation_time": ("time", 1.0, 1e12),
        "arw": ("arw", 0.0, 1e-3),
        "scale_factor": ("ratio", 0.0, 1e-2),
        "turn_scale_factor": ("ratio", 0.0, 1e-2),
    },
    "accelerometer": {
        "bias_instability": ("accel", 0.0, 1.0),
        "correlation_time": ("time", 1.0, 1e12),
        "scale_factor": ("ratio", 0.0, 1e-2),
    },
    "gnss": {
        "position_sigma": ("length", 1e-6, 1e3),
        "markov_sigma": ("length", 0.0, 1e3),
        "markov_tau": ("time", 1.0, 1e9),
        "velocity_sigma": ("speed", 0.0, 1e3),
    },
    "reference": {
        "tie": ("angle", 0.0, 1.0),
        "mount": ("angle", 0.0, 1.0),
        "markov_sigma": ("angle", 0.0, 1.0),
        "markov_tau": ("time", 1.0, 1e9),
    },
    "prior": {
        "init": ("text", 0, 0),
        "attitude": ("angle", 1e-12, 1.0),
        "position": ("length", 1e-6, 1e7),
        "velocity": ("speed", 1e-9, 1e4),
        "gravity": ("accel", 1e-12, 1.0),
    },
}
#: fields a datasheet may state that the model has no state for: refused by name
_NOT_MODELLED = {
    ("accelerometer", "vrw"): "an accelerometer's velocity random walk is not an error source of this model yet",
    ("accelerometer", "noise"): "an accelerometer's white noise (velocity random walk) is not an error source of "
    "this model yet",
}
_NUM = re.compile(r"^\s*([-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)\s*([A-Za-z/^0-9µ]*)\s*$")


@dataclass(frozen=True)
class Datasheet:
    """A checked datasheet (module docstring): every value in SI.

    Attributes
    ----------
    values : dict
        (section, field) -> value, SI (text fields as given).
    text : dict
        (section, field) -> the value as the datasheet wrote it.
    sha256 : str
        Of the file's bytes.
    path : str
        Where it was read ("" for a string).
    """

    values: dict
    text: dict
    sha256: str
    path: str = ""
    defaults: dict = field(default_factory=dict)

    def get(self, section: str, name: str, default=None):
        """The value of ``section.name`` (SI), or ``default``."""
        return self.values.get((section, name), default)

    @property
    def name(self) -> str:
        """The datasheet's name."""
        return str(self.get("datasheet", "name", "") or "unnamed datasheet")


def parse_quantity(where: str, kind: str, value, lower: float, upper: float) -> float:
    """``"NUMBER UNIT"`` (or a number, SI) of ``kind`` -> SI float in [lower, upper], or a one-line
    ValueError naming ``where``.
    """
    units = _KINDS[kind]
    allowed = ", ".join(units)
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ValueError(f"{where} must be a string 'NUMBER UNIT' (unit one of {allowed}), got {value!r:.40}")
    if isinstance(value, str):
        m = _NUM.match(value)
        if not m:
            raise ValueError(f"{where} must be 'NUMBER UNIT' with a unit of {allowed}, got {value!r:.40}")
        num, unit = float(m.group(1)), m.group(2).lower().replace("µ", "u")
        if unit == "" and kind != "ratio":
            raise ValueError(f"{where} needs a unit (one of {allowed}), got {value!r:.40}")
        unit = unit or "1"
        if unit not in units:
            raise ValueError(f"{where}: unit {m.group(2)!r} is not one of {allowed}")
        x = num * units[unit]
    else:
        x = float(value)
    if not math.isfinite(x) or not lower <= x <= upper:
        raise ValueError(f"{where} must lie in [{lower:g}, {upper:g}] (SI), got {value!r:.40} = {x:.6g}")
    return x


def load_datasheet(source) -> Datasheet:
    """Read and check a datasheet (a path to a TOML file, or its text as ``str`` starting with
    ``[`` or ``#``).

    Parameters
    ----------
    source : str or path

    Returns
    -------
    Datasheet
    """
    import pathlib

    path = ""
    if isinstance(source, str) and source.lstrip().startswith(("[", "#")):
        data = source.encode()
    else:
        if not isinstance(source, (str, pathlib.Path)):
            raise ValueError(f"imu must be a path to a TOML datasheet, got {type(source).__name__}")
        p = pathlib.Path(source)
        if not p.is_file():
            raise ValueError(f"imu: {source} is not a file (a TOML datasheet)")
        if p.stat().st_size > 1_000_000:
            raise ValueError(f"imu: {source} is over 1 MB; a datasheet is a few lines")
        data = p.read_bytes()
        path = str(p)
    try:
        doc = tomllib.loads(data.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"imu: the datasheet is not valid TOML ({str(exc)[:120]})") from None
    values, text = {}, {}
    for sec, body in doc.items():
        if sec not in FIELDS:
            raise ValueError(f"datasheet: section [{sec:.40}] is not known; sections: {', '.join(FIELDS)}")
        if not isinstance(body, dict):
            raise ValueError(f"datasheet: [{sec}] must be a table of fields")
        for name, val in body.items():
            where = f"{sec}.{name}"
            if (sec, name) in _NOT_MODELLED:
                raise ValueError(f"{where}: {_NOT_MODELLED[(sec, name)]}; remove it (the report would ignore it)")
            if name not in FIELDS[sec]:
                raise ValueError(f"{where:.60} is not a field of [{sec}]; fields: {', '.join(FIELDS[sec])}")
            kind, lo, hi = FIELDS[sec][name]
            if kind == "text":
                if not isinstance(val, str) or len(val) > 2000:
                    raise ValueError(f"{where} must be a string of at most 2000 characters")
                if (sec, name) == ("prior", "init") and val not in ("independent", "consistent"):
                    raise ValueError(f"prior.init must be 'independent' or 'consistent', got {val!r:.40}")
                values[(sec, name)] = val
            else:
                values[(sec, name)] = parse_quantity(where, kind, val, lo, hi)
            text[(sec, name)] = str(val)
    if ("gyro", "bias_instability") not in values or ("accelerometer", "bias_instability") not in values:
        raise ValueError("datasheet: gyro.bias_instability and accelerometer.bias_instability are required")
    return Datasheet(values, text, hashlib.sha256(data).hexdigest(), path)


def datasheet_case(ds: Datasheet, latitude: float, height: float = 0.0, hours: float = 24.0, h: float = 20.0):
    """The :class:`~gravalign.case.Case` of a datasheet at a site (no attitude reference white sigma
    yet: the design solver sets it; a 1-arcsec guess).

    Parameters
    ----------
    ds : Datasheet
    latitude : float
        deg, in [-90, 90].
    height : float
        m above the sphere of the model (added to its radius), in [-1e4, 1e5].
    hours : float
        Horizon, h.
    h : float
        Measurement step, s.

    Returns
    -------
    Case
    """
    from gravalign._params import Experiment, Gnss, Sensors
    from gravalign._prior import Prior
    from gravalign.aids import Aid
    from gravalign.case import Case
    from gravalign.imu_errors import ImuErrors
    from gravalign.validation import check_range

    latitude = check_range("site latitude", latitude, -90.0, 90.0)
    height = check_range("site height", height, -1e4, 1e5)
    base = Experiment.paper(latitude=latitude, h=h)
    tg = ds.get("gyro", "correlation_time", 1.0 / base.sensors.lam_v[0])
    ta = ds.get("accelerometer", "correlation_time", 1.0 / base.sensors.lam_f[0])
    sens = Sensors(
        lam_v=(1.0 / tg,) * 3,
        sig_v=(ds.get("gyro", "bias_instability"),) * 3,
        lam_f=(1.0 / ta,) * 3,
        sig_f=(ds.get("accelerometer", "bias_instability"),) * 3,
    )
    site = base.site.__class__(
        latitude=latitude, earth_rate=base.site.earth_rate, radius=base.site.radius + height, gm=base.site.gm
    )
    exp = base.replace(site=site, sensors=sens, gnss=Gnss((ds.get("gnss", "position_sigma", 0.1),) * 3))
    tsf = ds.get("gyro", "turn_scale_factor")
    imu = ImuErrors(
        accel_scale=ds.get("accelerometer", "scale_factor", 0.0),
        gyro_scale=ds.get("gyro", "scale_factor", 0.0),
        arw=ds.get("gyro", "arw", 0.0),
        gnss_sigma=ds.get("gnss", "markov_sigma", 0.0),
        gnss_tau=ds.get("gnss", "markov_tau", 3600.0),
        gnss_velocity=ds.get("gnss", "velocity_sigma", 0.0),
        turn_scale=tsf,
    )
    ref = Aid(
        "attitude",
        ARCSEC,
        bias=ds.get("reference", "tie", 0.0),
        mount=ds.get("reference", "mount", 0.0),
        markov=ds.get("reference", "markov_sigma", 0.0),
        markov_tau=ds.get("reference", "markov_tau", 3600.0),
    )
    dflt = Prior()
    prior = Prior(
        dq=ds.get("prior", "position", dflt.dq),
        dp=ds.get("prior", "velocity", dflt.dp),
        beta=ds.get("prior", "attitude", dflt.beta),
        g=ds.get("prior", "gravity", dflt.g),
        init=ds.get("prior", "init", dflt.init),
    )
    return Case(exp=exp, aids=(ref,), imu=imu, prior=prior, hours=hours)
