"""Aids to the GNSS residuals, as data like the variants: an attitude or azimuth reference.

An :class:`Aid` adds measurement rows to eq. (4) and, when it has a bias, random-constant
error states to eq. (6):

``attitude``  J^a = beta + b^a + eps^a: an external attitude reference (star tracker, an
              astro-inertial or GNSS-attitude unit) measures the three components of the small
              angle beta of eq. (3), with white noise eps^a (sigma per sample, rad) and a
              constant bias b^a (its mounting misalignment), states ``ba1, ba2, ba3``;
``azimuth``   J^z = beta3 + b^z + eps^z: only the component of beta about the local vertical
              ox3 (optical azimuth transfer, a GNSS antenna baseline); bias state ``bz3``.

The bias is a random constant (b' = 0) whose prior sigma is ``bias``; it is taken in ox (the
reference's mount is fixed to the base, not to a turning IMU).  :func:`aid_rows` returns what
:func:`gravalign.model.continuous_model` appends; :func:`aided_prior` composes the filter's P0.

The command-line grammar (:func:`parse_aid`)::

    attitude:SIGMA[:bias=BIAS]      azimuth:SIGMA[:bias=BIAS]      units: arcsec | rad

e.g. ``attitude:1arcsec``, ``attitude:1arcsec:bias=5arcsec``, ``azimuth:1e-5rad``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from gravalign.params import check_choice, check_range

__all__ = ["ARCSEC", "AID_KINDS", "AID_GRAMMAR", "Aid", "parse_aid", "aid_rows", "aided_prior", "check_aids"]

ARCSEC = math.pi / 180 / 3600            #: one second of arc, rad
AID_KINDS = ("attitude", "azimuth")
AID_GRAMMAR = ("'attitude:SIGMA' or 'attitude:SIGMA:bias=BIAS' or 'azimuth:SIGMA[:bias=BIAS]', "
               "SIGMA and BIAS a positive number with unit arcsec or rad, e.g. 'attitude:1arcsec:bias=5arcsec'")
_UNITS = {"arcsec": ARCSEC, "rad": 1.0}


@dataclass(frozen=True)
class Aid:
    """One attitude-type aid.

    Parameters
    ----------
    kind : {"attitude", "azimuth"}
        What it measures: beta1..beta3 (attitude) or beta3 (azimuth).
    sigma : float
        White-noise standard deviation of each measured component per sample, rad, > 0.
    bias : float
        Prior sigma of the constant bias, rad, >= 0 (0: no bias states).

    Attributes
    ----------
    kind : str
        As given (checked).
    sigma : float
        rad.
    bias : float
        rad.
    """

    kind: str
    sigma: float
    bias: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", check_choice("aid kind", self.kind, AID_KINDS))
        # 1e-12 rad (2e-7 arcsec) to 1 rad: beyond, the aided filter's S leaves float64's range
        # (1e300 overflowed, 1e-300 gave round-off as information)
        object.__setattr__(self, "sigma", check_range("aid sigma", self.sigma, 1e-12, 1.0))
        object.__setattr__(self, "bias", check_range("aid bias", self.bias, 0.0, 1.0))

    @property
    def components(self) -> tuple:
        """Indices (0-based) of the beta components it measures."""
        return (0, 1, 2) if self.kind == "attitude" else (2,)

    @property
    def meas_names(self) -> tuple:
        """Names of its measurements (``Ja1..Ja3`` or ``Jz3``)."""
        p = "Ja" if self.kind == "attitude" else "Jz"
        return tuple(f"{p}{i + 1}" for i in self.components)

    @property
    def bias_names(self) -> tuple:
        """Names of its bias states (empty without a bias)."""
        if self.bias == 0:
            return ()
        p = "ba" if self.kind == "attitude" else "bz"
        return tuple(f"{p}{i + 1}" for i in self.components)

    @property
    def label(self) -> str:
        """Its spec in the command-line grammar (arcsec)."""
        s = f"{self.kind}:{self.sigma / ARCSEC:g}arcsec"
        return s + (f":bias={self.bias / ARCSEC:g}arcsec" if self.bias else "")


def _angle(text: str, what: str) -> float:
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(arcsec|rad)\s*", text)
    if not m:
        raise ValueError(f"aid {what} must be a positive number with unit arcsec or rad, got {text!r}; "
                         f"accepted: {AID_GRAMMAR}")
    return float(m.group(1)) * _UNITS[m.group(2)]


def parse_aid(spec: str) -> Aid:
    """An :class:`Aid` from its command-line spec (grammar in the module docstring).

    Parameters
    ----------
    spec : str or Aid
        E.g. ``"attitude:1arcsec:bias=5arcsec"``; an :class:`Aid` is returned as is.

    Returns
    -------
    Aid
        sigma and bias in rad.

    Examples
    --------
    >>> parse_aid("attitude:1arcsec:bias=5arcsec").bias / ARCSEC
    5.0
    """
    if isinstance(spec, Aid):
        return spec
    parts = str(spec).split(":")
    if len(parts) not in (2, 3) or parts[0] not in AID_KINDS:
        raise ValueError(f"aid must be {AID_GRAMMAR}; got {spec!r}")
    bias = 0.0
    if len(parts) == 3:
        if not parts[2].startswith("bias="):
            raise ValueError(f"aid must be {AID_GRAMMAR}; got {spec!r}")
        bias = _angle(parts[2][5:], "bias")
    sigma = _angle(parts[1], "sigma")
    if sigma <= 0:
        raise ValueError(f"aid sigma must be > 0, got {parts[1]!r}; accepted: {AID_GRAMMAR}")
    return Aid(parts[0], sigma, bias)


def check_aids(aids) -> tuple:
    """A tuple of :class:`Aid` (specs parsed); at most one aid of each kind.

    Parameters
    ----------
    aids : sequence of Aid or str, or None
        Aids or their specs.

    Returns
    -------
    tuple of Aid
        In the given order.
    """
    out = tuple(parse_aid(a) for a in (aids or ()))
    kinds = [a.kind for a in out]
    if len(set(kinds)) != len(kinds):
        raise ValueError(f"aids: at most one aid of each kind {AID_KINDS}, got {[a.label for a in out]}")
    return out


def aid_rows(aids, prec, beta_col: int, n: int):
    """What the aids add to a model of ``n`` states whose beta1 is column ``beta_col``.

    Parameters
    ----------
    aids : sequence of Aid
        Checked aids (:func:`check_aids`).
    prec : Precision
        Working type of the entries.
    beta_col : int
        Column of beta1 in the model's state vector.
    n : int
        Number of states of the model without aids.

    Returns
    -------
    names : tuple of str
        New (bias) states, appended after the n states.
    meas : tuple of str
        New measurement names.
    H : (k, n + nb) array
        Rows of J^a / J^z.
    sig : list
        Their white-noise sigmas (rad), in the working type.
    """
    names = tuple(nm for a in aids for nm in a.bias_names)
    meas = tuple(nm for a in aids for nm in a.meas_names)
    H = prec.zeros(len(meas), n + len(names))
    sig, r, b = [], 0, n
    for a in aids:
        for i in a.components:
            H[r, beta_col + i] = prec.num(1)
            if a.bias:
                H[r, b] = prec.num(1)
                b += 1
            sig.append(prec.num(a.sigma))
            r += 1
    return names, meas, H, sig


def aided_prior(exp, names, prior=None, aids=()) -> np.ndarray:
    """Diagonal P0 for a model's ``state_names``: :class:`~gravalign.prior.Prior` for the states of
    eq. (3), each aid's ``bias`` squared for its bias states (SI^2).

    Parameters
    ----------
    exp : Experiment
        Site, sensors, variant.
    names : sequence of str
        The model's state names, bias states included.
    prior : Prior, optional
        Prior of the states of eq. (3) (default ``Prior()``).
    aids : sequence of Aid or str
        The aids whose bias states appear in ``names``.

    Returns
    -------
    (n, n) array
        Diagonal covariance, SI^2, in the order of ``names``.
    """
    from gravalign.prior import Prior
    prior = prior or Prior()
    bias = {nm: a.bias for a in check_aids(aids) for nm in a.bias_names}
    base = [nm for nm in names if nm not in bias]
    Pb = np.diag(prior.covariance(exp, base))
    it = iter(Pb)
    return np.diag([bias[nm] ** 2 if nm in bias else next(it) for nm in names])
