"""Initial standard deviations of the filter of eq. (8) (the paper gives none)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gravalign.params import Experiment
from gravalign.validation import check_finite, check_range

__all__ = ["Prior", "PRIOR_RANGES"]

_GROUPS = ("dq", "dp", "beta", "g", "v", "f")

#: allowed range of each prior sigma (SI): generous, bounded so that sigma^2 cannot overflow
#: and the small-angle model of eq. (3) keeps its meaning (beta <= 1 rad)
PRIOR_RANGES = {"dq": (0.0, 1e7), "dp": (0.0, 1e4), "beta": (0.0, 1.0), "g": (0.0, 1.0),
                "v": (0.0, 1e-2), "f": (0.0, 1.0)}


@dataclass(frozen=True)
class Prior:
    """Initial standard deviations of the state groups of eq. (3).

    Parameters
    ----------
    dq : float
        Position error, m, in [0, 1e7] (default 10).
    dp : float
        Velocity-like error p, m/s, in [0, 1e4] (default 0.1).
    beta : float
        Attitude error, rad, in [0, 1] (default 1e-3).
    g : float
        Gravity anomaly, m/s^2, in [0, 1] (default 1e-3, the anomaly size of the paper's motivation).
    v, f : float or None
        Gyro (rad/s, [0, 1e-2]) and accelerometer (m/s^2, [0, 1]) errors; None (default) means
        their stationary sigma of eq. (6) (``exp.sensors.sig_v``, ``sig_f``).

    Examples
    --------
    >>> import gravalign as ga
    >>> ga.Prior.parse("dq=3,g=1e-4").dq
    3.0
    """

    dq: float = 10.0
    dp: float = 0.1
    beta: float = 1e-3
    g: float = 1e-3
    v: float | None = None
    f: float | None = None

    def __post_init__(self) -> None:
        for k in _GROUPS:
            val = getattr(self, k)
            if val is not None:
                object.__setattr__(self, k, check_range(f"sigma0[{k}]", val, *PRIOR_RANGES[k]))

    @classmethod
    def parse(cls, spec: str) -> "Prior":
        """``"dq=10,dp=0.1,beta=1e-3,g=1e-3,v=5e-9,f=1e-6"`` -> Prior (SI units).

        Parameters
        ----------
        spec : str
            Comma-separated ``name=value``, names among dq, dp, beta, g, v, f, each at most once,
            values in :data:`PRIOR_RANGES`.

        Returns
        -------
        Prior
        """
        if not isinstance(spec, str):
            raise ValueError(f"sigma0 must be a string of name=value entries, got {spec!r}")
        kw = {}
        for part in filter(None, (p.strip() for p in str(spec).split(","))):
            if "=" not in part:
                raise ValueError(f"sigma0 entries must be name=value (names {', '.join(_GROUPS)}), got {part!r}")
            k, v = (s.strip() for s in part.split("=", 1))
            if k not in _GROUPS:
                raise ValueError(f"sigma0 names must be among {', '.join(_GROUPS)}; got {k!r}")
            if k in kw:
                raise ValueError(f"sigma0 gives {k!r} twice")
            lo, hi = PRIOR_RANGES[k]
            try:
                kw[k] = check_finite(f"sigma0[{k}]", float(v))
            except (ValueError, OverflowError):
                raise ValueError(f"sigma0[{k}] must be a number in [{lo}, {hi}], got {v!r}") from None
        return cls(**kw)

    def covariance(self, exp: Experiment, names) -> np.ndarray:
        """Diagonal prior covariance for the named states.

        Parameters
        ----------
        exp : Experiment
            Gives sigma^v, sigma^f where ``v``, ``f`` are None.
        names : sequence of str
            State names, e.g. the model's ``state_names`` (``"dq1"`` .. ``"f3"``).

        Returns
        -------
        (n, n) array
            Diagonal, SI units squared.
        """
        if not isinstance(exp, Experiment):
            raise ValueError(f"exp must be an Experiment, got {type(exp).__name__}")
        if isinstance(names, str):
            raise ValueError(f"names must be a sequence of state names, got the string {names!r}")
        s = exp.sensors
        out = []
        for nm in names:
            if not isinstance(nm, str) or len(nm) < 2 or nm[-1] not in "123" or nm[:-1] not in _GROUPS:
                raise ValueError(f"state names must be a group ({', '.join(_GROUPS)}) and an axis 1-3, "
                                 f"e.g. 'dq1', got {nm!r}")
            grp, i = nm[:-1], int(nm[-1]) - 1
            val = getattr(self, grp, None) if grp in _GROUPS else None
            if grp in ("v", "f") and val is None:
                val = s.sig_v[i] if grp == "v" else s.sig_f[i]
            if val is None:
                raise ValueError(f"Prior has no sigma for state {nm!r}")
            out.append(val ** 2)
        return np.diag(out)
