"""Initial standard deviations of the filter of eq. (8) (the paper gives none)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gravalign._frames import columns, fixed_base_vectors, skew
from gravalign._params import Experiment
from gravalign._variants import get_variant
from gravalign.validation import check_finite, check_names, check_range

_GROUPS = ("dq", "dp", "beta", "g", "v", "f")
PRIOR_INITS = ("independent", "consistent")  #: the two priors (see :class:`Prior`, ``init``)

#: allowed range of each prior sigma (SI): generous, bounded so that sigma^2 cannot overflow
#: and the small-angle model of eq. (3) keeps its meaning (beta <= 1 rad)
PRIOR_RANGES = {
    "dq": (0.0, 1e7),
    "dp": (0.0, 1e4),
    "beta": (0.0, 1.0),
    "g": (0.0, 1.0),
    "v": (0.0, 1e-2),
    "f": (0.0, 1.0),
}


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
    init : {"independent", "consistent"}
        ``"independent"`` (default, the paper's reproduction): a diagonal P0, every group
        independent.  ``"consistent"``: the INS is initialised at the GNSS fix of t = 0, so the
        residuals (4) at t = 0 are GNSS noise only, J(0) = E e with e ~ N(0, diag(sigma_q^2))
        the GNSS error of that epoch.  With J^q = dq - Q beta + eps^q and
        J^p = dp + s W beta + eps^p, eps^p = s' Omega eps^q (s, s' the variant's
        ``jp_beta_sign``, ``epsp_sign``), that is::

            dq0 = Q beta0 + e,      dp0 = -s W beta0 + s' Omega e,

        with beta0 ~ N(0, beta^2 I) and e independent: a correlated P0 of rank 6 in
        (dq, dp, beta).  The sigmas ``dq`` and ``dp`` are not used (the GNSS sigma_q of the
        experiment replaces them); ``beta``, ``g``, ``v``, ``f`` are.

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
    init: str = "independent"

    def __post_init__(self) -> None:
        if self.init not in PRIOR_INITS:
            raise ValueError(f"prior init must be one of {PRIOR_INITS}, got {self.init!r}")
        for k in _GROUPS:
            val = getattr(self, k)
            if val is None and k not in ("v", "f"):  # only v, f default to the sensors' sigmas
                raise ValueError(f"sigma0[{k}] must be a number in {list(PRIOR_RANGES[k])}, got None")
            if val is not None:
                object.__setattr__(self, k, check_range(f"sigma0[{k}]", val, *PRIOR_RANGES[k]))

    @classmethod
    def parse(cls, spec: str) -> Prior:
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

    def scaled(self, factor: float) -> Prior:
        """The same prior with the initial-condition sigmas dq, dp, beta, g times ``factor``
        (the analyst's free choices; v, f, the sensor model, kept): what
        :func:`gravalign.kalman.prior_limits` compares against.

        Parameters
        ----------
        factor : float
            Factor on the sigmas, > 0 (the prior covariance scales by factor^2).

        Returns
        -------
        Prior
            Sigmas clipped to :data:`PRIOR_RANGES`; same ``init``.
        """
        factor = check_range("prior factor", factor, 1e-6, 1e6)
        kw = {k: min(getattr(self, k) * factor, PRIOR_RANGES[k][1]) for k in ("dq", "dp", "beta", "g")}
        return Prior(**kw, v=self.v, f=self.f, init=self.init)

    def covariance(self, exp: Experiment, names, variant=None) -> np.ndarray:
        """Prior covariance for the named states (diagonal, or correlated for ``init="consistent"``).

        Parameters
        ----------
        exp : Experiment
            Gives sigma^v, sigma^f where ``v``, ``f`` are None; the site and sigma_q for the
            consistent prior.
        names : sequence of str
            State names, e.g. the model's ``state_names`` (``"dq1"`` .. ``"f3"``).
        variant : str or Variant, optional
            The model's variant, for the signs of the consistent prior (default ``exp.variant``).

        Returns
        -------
        (n, n) array
            SI units squared.
        """
        if self.init == "consistent":
            return self._consistent(exp, names, variant)
        if not isinstance(exp, Experiment):
            raise ValueError(f"exp must be an Experiment, got {type(exp).__name__}")
        if isinstance(names, str):
            raise ValueError(f"names must be a sequence of state names, got the string {names!r}")
        names = check_names("names", names)
        s = exp.sensors
        out = []
        for nm in names:
            if not isinstance(nm, str) or len(nm) < 2 or nm[-1] not in "123" or nm[:-1] not in _GROUPS:
                raise ValueError(
                    f"state names must be a group ({', '.join(_GROUPS)}) and an axis 1-3, e.g. 'dq1', got {nm!r}"
                )
            grp, i = nm[:-1], int(nm[-1]) - 1
            val = getattr(self, grp, None) if grp in _GROUPS else None
            if grp in ("v", "f") and val is None:
                val = s.sig_v[i] if grp == "v" else s.sig_f[i]
            if val is None:
                raise ValueError(f"Prior has no sigma for state {nm!r}")
            out.append(val**2)
        return np.diag(out)

    def _consistent(self, exp: Experiment, names, variant=None) -> np.ndarray:
        """P0 of an INS initialised at the GNSS fix (see ``init`` in the class docstring)."""
        if isinstance(names, str):
            raise ValueError(f"names must be a sequence of state names, got the string {names!r}")
        names = list(names)
        diag = np.diag(Prior(**{k: getattr(self, k) for k in _GROUPS}).covariance(exp, names)).copy()
        var = get_variant(variant if variant is not None else exp.variant)
        w, q, _ = fixed_base_vectors(exp)
        Q, Om = skew(q), -skew(w)
        W = skew(Q @ w)
        # x0[dq, dp, beta] = T z, z = (beta0, e), cov z = diag(beta^2 I, sigma_q^2)
        T = np.zeros((9, 6))
        T[0:3, 0:3], T[0:3, 3:6] = Q, np.eye(3)
        T[3:6, 0:3], T[3:6, 3:6] = -var.jp_beta_sign * W, var.epsp_sign * Om
        T[6:9, 0:3] = np.eye(3)
        Cz = np.diag([self.beta**2] * 3 + [float(s) ** 2 for s in exp.gnss.sigma_q])
        C9 = T @ Cz @ T.T
        full = [f"{b}{i}" for b in ("dq", "dp", "beta") for i in (1, 2, 3)]
        P = np.diag(diag)
        shared = [nm for nm in names if nm in full]
        idx = list(zip(columns(names, shared), columns(full, shared)))
        for a, ia in idx:
            for b, ib in idx:
                P[a, b] = C9[ia, ib]
        return P
