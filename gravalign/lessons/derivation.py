"""Studies of the chapter "Deriving the error model"."""

from __future__ import annotations

import numpy as np
import scipy.linalg

from gravalign._model import continuous_model
from gravalign._params import Experiment
from gravalign.derivation import block_latex, compare_with_variant
from gravalign.simulation import VARIANT_OF_GRAVITY, flow_jacobian
from gravalign.table import Table

__all__ = ["PRINTED_BLOCKS", "block_table", "difference_table", "flow_map_table", "oscillations"]

#: the blocks of eqs. (3)-(4) as printed, in LaTeX
PRINTED_BLOCKS = {
    ("F", "dq", "dq"): r"\Omega",
    ("F", "dq", "dp"): "I",
    ("F", "dq", "v"): "Q",
    ("F", "dp", "dp"): r"\Omega",
    ("F", "dp", "g"): "I",
    ("F", "dp", "f"): "I",
    ("F", "dp", "v"): "P",
    ("F", "beta", "beta"): r"\Omega",
    ("F", "beta", "v"): "I",
    ("H", "J^q", "dq"): "I",
    ("H", "J^q", "beta"): "-Q",
    ("H", "J^p", "dp"): "I",
    ("H", "J^p", "beta"): "-W",
}


def block_table(gravity: str = "true-position") -> Table:
    """The sympy-derived blocks of eqs. (3)-(4) beside the printed ones (sensor blocks left out).

    Parameters
    ----------
    gravity : str
        Gravity mechanisation of the derivation.

    Returns
    -------
    Table
        Equation / state, derived block (LaTeX), printed block.
    """
    rows = []
    for key, tex in block_latex(gravity).items():
        if key[1] in ("v", "f") and key[2] in ("v", "f"):
            continue
        lhs = f"{key[1]}'" if key[0] == "F" else key[1]
        rows.append(
            (f"${lhs}$ ← ${key[2].replace('beta', chr(92) + 'beta')}$", f"${tex}$", f"${PRINTED_BLOCKS.get(key, '?')}$")
        )
    return Table(("equation ← state", "derived (sympy, $w_1 = 0$)", "printed"), rows)


def difference_table(exp: Experiment, variants=("derived", "derived-gradient", "derived-tilt", "paper")) -> Table:
    """Entries of each variant that differ from the sympy derivation of its gravity mechanisation.

    Parameters
    ----------
    exp : Experiment
        Site, sensors.
    variants : sequence of str
        Model variants compared.

    Returns
    -------
    Table
        One row per variant.
    """
    rows = []
    for var in variants:
        d = compare_with_variant(exp, var)
        txt = "; ".join(f"{k}: " + ", ".join(f"({r}, {c})" for r, c, *_ in v) for k, v in d.items() if v) or "none"
        rows.append((f"`{var}`", txt))
    return Table(("variant", "entries that differ from the sympy derivation"), rows)


def flow_map_table(exp: Experiment, tau: float = 200.0) -> Table:
    """Central-difference flow map and residual map of the simulator vs expm(F tau) and H.

    Parameters
    ----------
    exp : Experiment
        Site, sensors.
    tau : float
        Flow-map horizon, s.

    Returns
    -------
    Table
        Column-relative errors per gravity mechanisation.
    """
    rows = []
    for grav, var in VARIANT_OF_GRAVITY.items():
        A, Hn = flow_jacobian(exp, tau, gravity=grav)
        m = continuous_model(exp, variant=var)
        Phi = scipy.linalg.expm(m.F * tau)
        ef = np.max(np.abs(A - Phi).max(axis=0) / np.abs(Phi).max(axis=0))
        eh = np.max(np.abs(Hn - m.H).max(axis=0) / np.maximum(np.abs(m.H).max(axis=0), 1.0))
        rows.append((grav, f"`{var}`", ef, eh))
    return Table(
        ("gravity mechanisation", "variant", "flow map vs $e^{F\\tau}$ (column-relative)", "residual map vs $H$"),
        rows,
        ("", "", ".1e", ".1e"),
    )


def oscillations(exp: Experiment, variants=("derived", "derived-gradient")) -> dict:
    """{variant: (sorted oscillation frequencies of F, rad/s; max real part of its eigenvalues, 1/s)}.

    Parameters
    ----------
    exp : Experiment
        Site, sensors.
    variants : sequence of str
        Model variants.

    Returns
    -------
    dict
        Variant -> (list of frequencies, rad/s; max real part, 1/s).
    """
    out = {}
    for var in variants:
        ev = np.linalg.eigvals(continuous_model(exp, variant=var).F)
        out[var] = (sorted({round(float(abs(z.imag)), 9) for z in ev if abs(z.imag) > 0}), float(ev.real.max()))
    return out
