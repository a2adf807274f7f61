"""Bridges between numpy/mpmath arrays and python-flint's Arb ball matrices.

Arb (python-flint) does 50-digit matrix arithmetic about a hundred times faster than
mpmath and returns rigorous enclosures (midpoint +/- radius).  mpmath stays the
reference API of the library: these helpers convert both ways exactly.
"""
from __future__ import annotations

import contextlib

import flint
import mpmath
import numpy as np

__all__ = ["arb_context", "to_arb_mat", "arb_mat_mid", "arb_to_mpf", "arb_mat_radius_max"]


@contextlib.contextmanager
def arb_context(dps: int, guard_bits: int = 20):
    """Set flint's working precision to ``dps`` decimal digits plus guard bits."""
    old = flint.ctx.prec
    flint.ctx.prec = int(dps * 3.3219280948873626) + guard_bits
    try:
        yield
    finally:
        flint.ctx.prec = old


def to_arb_mat(a) -> "flint.arb_mat":
    """2-D array of float / mpf -> flint.arb_mat (exact conversion of each entry)."""
    a = np.asarray(a, dtype=object)
    return flint.arb_mat([[flint.arb(x if isinstance(x, (mpmath.mpf, int)) else float(x)) for x in row]
                          for row in a])


def arb_to_mpf(x) -> mpmath.mpf:
    """Midpoint of an arb ball as an mpmath number (exact)."""
    man, exp = x.mid().man_exp()
    return mpmath.mpf((int(man), int(exp)))


def arb_mat_mid(m) -> np.ndarray:
    """flint.arb_mat -> numpy object array of mpf midpoints."""
    out = np.empty((m.nrows(), m.ncols()), dtype=object)
    for i in range(m.nrows()):
        for j in range(m.ncols()):
            out[i, j] = arb_to_mpf(m[i, j])
    return out


def arb_mat_radius_max(m) -> float:
    """Largest radius of any entry of an arb_mat (a rigorous error bound)."""
    return max(float(m[i, j].rad()) for i in range(m.nrows()) for j in range(m.ncols()))
