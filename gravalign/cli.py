"""Command line: ``python -m gravalign SUBCOMMAND``.

Every subcommand accepts ``--latitude`` (deg), ``--radius`` (m) and ``--earth-rate``
(rad/s).  Bad values exit with status 2 and the ValueError's message.  ``--json`` output is
strict JSON: a non-finite value (lg mu of a singular operator) is written as ``null``.
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Callable

import numpy as np

from .params import EARTH_RADIUS, EARTH_RATE, Experiment
from .precision import to_float

__all__ = ["main", "SUBCOMMANDS", "subcommand"]

SUBCOMMANDS: dict[str, tuple[Callable, Callable]] = {}


def subcommand(name: str, configure: Callable[[argparse.ArgumentParser], None]):
    """Register ``func(args) -> dict | str`` as a subcommand (later chapters add more)."""
    def deco(func):
        SUBCOMMANDS[name] = (configure, func)
        return func
    return deco


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--latitude", type=float, default=45.0, help="latitude phi, deg, in [-90, 90]")
    p.add_argument("--radius", type=float, default=EARTH_RADIUS, help="Earth radius R, m")
    p.add_argument("--earth-rate", type=float, default=EARTH_RATE, help="Earth rate u, rad/s")
    p.add_argument("--variant", default="paper", help="model variant (see `variants`)")
    p.add_argument("--dims", type=int, default=3, help="3 (18 states) or 2 (14 states)")
    p.add_argument("--json", action="store_true", help="print JSON")


def experiment_from_args(args, **extra) -> Experiment:
    """Build the experiment the common options describe (paper defaults otherwise)."""
    return Experiment.paper(latitude=args.latitude, radius=args.radius,
                            earth_rate=args.earth_rate, variant=args.variant,
                            dims=args.dims, **extra)


def _lists(a) -> list:
    return (to_float(a) + 0.0).tolist()      # + 0.0 turns -0.0 into 0.0


def _cfg_model(p):
    pass


@subcommand("model", _cfg_model)
def _model(args):
    from .model import continuous_model
    m = continuous_model(experiment_from_args(args))
    return {"F": _lists(m.F), "H": _lists(m.H), "R": _lists(m.R), "Qc": _lists(m.Qc),
            "state_names": list(m.state_names), "meas_names": list(m.meas_names),
            "variant": m.variant.name, "dims": m.dims}


@subcommand("variants", _cfg_model)
def _variants(args):
    from .variants import VARIANTS
    return [{"name": v.name, "description": v.description} for v in VARIANTS.values()]


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    _load_plugins()
    parser = argparse.ArgumentParser(prog="python -m gravalign",
                                     description="INS alignment with 3D gravimetry (Devyatisilny & Chislov)")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (configure, _) in SUBCOMMANDS.items():
        sp = sub.add_parser(name)
        _common(sp)
        configure(sp)
    args = parser.parse_args(argv)
    try:
        result = SUBCOMMANDS[args.command][1](args)
    except (ValueError, ArithmeticError) as exc:    # bad input; a float64 filter form breaking down
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if getattr(args, "json", False) or not isinstance(result, str):
        # strict JSON: a non-finite number (e.g. lg mu of a singular operator) is written as null
        print(json.dumps(_finite_or_null(result), default=_json_default, allow_nan=False))
    else:
        print(result)
    return 0


def _finite_or_null(o):
    if isinstance(o, float):
        return o if np.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _finite_or_null(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite_or_null(v) for v in o]
    if isinstance(o, np.ndarray):
        return _finite_or_null(to_float(o).tolist())
    return o


def _json_default(o):
    if isinstance(o, np.ndarray):
        return to_float(o).tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return float(o)


def _load_plugins() -> None:
    """Import the modules that register further subcommands."""
    import importlib
    for mod in ("observability", "conditioning", "filters", "figures"):
        try:
            importlib.import_module(f"gravalign.{mod}")
        except ModuleNotFoundError as exc:  # a module not written yet
            if exc.name != f"gravalign.{mod}":
                raise
