"""Command line: ``python -m gravalign SUBCOMMAND``.

This module owns the command line: each subcommand parses its options and calls plain library
functions; no library module imports it.  Every subcommand accepts ``--latitude`` (deg),
``--radius`` (m), ``--earth-rate`` (rad/s), ``--variant`` and ``--dims``.  Bad values exit with
status 2 and a message naming the parameter.  Every long subcommand (filter, conditioning,
design, figures, sweep) estimates its run first, on this machine, before any heavy import or
work: a run estimated beyond :data:`CLI_TIME_LIMIT_SECONDS` (10 min; a sweep, a batch of runs
with its progress bar and ``--resume``: its own budget, :data:`gravalign.studies.BUDGET_SECONDS`,
1 h) is refused with the estimate (one line, status 2) unless ``--force`` is given, which lifts
the time limit (not the memory limit, :data:`gravalign.budget.MEMORY_LIMIT_BYTES`).  The
result is printed as a readable summary, or
with ``--json`` as strict JSON (everything; a non-finite value, such as lg mu of a singular
operator, is written as ``null``, and said: ``conditioning`` prints a ``note:`` line per kind on
stderr and lists them under ``notes``).  A reader that closes the output
early (``python -m gravalign filter | head -c 100``) is not an error: the command stops
quietly with status 141 (128 + SIGPIPE, as a shell reports a process killed by it).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from gravalign._params import Experiment
from gravalign.kalman import FORMS
from gravalign.units import EARTH_RADIUS, EARTH_RATE

__all__ = ["main", "build_parser", "CLI_TIME_LIMIT_SECONDS", "estimate_figures"]

#: a command estimated beyond this (s, on this machine) is refused unless ``--force`` is given
#: (the library's own limit, :data:`gravalign.budget.TIME_LIMIT_SECONDS`, is 1 h)
CLI_TIME_LIMIT_SECONDS = 600.0
FORCE_HINT = "pass --force to run it anyway"


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--latitude", type=float, default=45.0, help="latitude phi, deg, in [-90, 90]")
    p.add_argument("--radius", type=float, default=EARTH_RADIUS, help="Earth radius R, m, in [1e5, 1e8]")
    p.add_argument("--earth-rate", type=float, default=EARTH_RATE, help="Earth rate u, rad/s, in [1e-7, 1e-3]")
    p.add_argument("--variant", default="paper", help="model variant (see `variants`; design: derived-gradient)")
    p.add_argument("--dims", type=int, default=3, help="3 (18 states) or 2 (14 states)")
    p.add_argument(
        "--json", action="store_true", help="print the whole result as strict JSON (default: a readable summary)"
    )


def experiment_from_args(args, **extra) -> Experiment:
    """The experiment the common options describe (paper defaults otherwise).

    Parameters
    ----------
    args : argparse.Namespace
        With latitude, radius, earth_rate, variant, dims.
    **extra
        Further fields (``h``).

    Returns
    -------
    Experiment
    """
    return Experiment.paper(
        latitude=args.latitude,
        radius=args.radius,
        earth_rate=args.earth_rate,
        variant=args.variant,
        dims=args.dims,
        **extra,
    )


def _model(args):
    from gravalign._model import continuous_model

    m = continuous_model(experiment_from_args(args))
    return {
        "F": m.F,
        "H": m.H,
        "R": m.R,
        "Qc": m.Qc,
        "state_names": list(m.state_names),
        "meas_names": list(m.meas_names),
        "variant": m.variant.name,
        "dims": m.dims,
    }


def _variants(args):
    experiment_from_args(args)  # the common options are validated too
    from gravalign._variants import VARIANTS

    return [{"name": v.name, "description": v.description} for v in VARIANTS.values()]


def _observability(args):
    from gravalign.observability import observability

    if args.aid or args.rotation:  # aided / turned: the period Gramian (gravalign.observability)
        if args.tau is not None:
            raise ValueError(
                "tau is the time scale of the constant model's Krylov operator; with --aid or "
                "--rotation the period Gramian is used and tau does not apply: leave it out"
            )
        from gravalign.observability import gramian_observability

        return gramian_observability(experiment_from_args(args), args.rotation, args.aid, dps=args.dps).as_dict()
    return observability(experiment_from_args(args), dps=args.dps, tau=args.tau, warn=False).as_dict()


def _progress(label: str):
    """A ``progress(done, total)`` callable printing ``label: done/total`` to stderr (about 10 lines)."""

    def report(done, total):
        step = max(1, total // 10)
        if done == 0:
            print(f"{label}: restarting with more digits (Arb balls too wide)", file=sys.stderr, flush=True)
        elif done % step == 0 or done == total:
            print(f"{label}: {done}/{total}", file=sys.stderr, flush=True)

    return report


def _announce(label: str, seconds: float) -> None:
    if seconds > 2.0:
        print(f"{label}: estimated {seconds:.3g} s on this machine", file=sys.stderr, flush=True)


def _conditioning(args):
    from gravalign.budget import check_budget
    from gravalign.conditioning import condition_curve, estimate_cost, parse_N, spec_range
    from gravalign.validation import RANGES, check_digits, check_range

    exp = experiment_from_args(args)
    check_range("h", args.h, *RANGES["h"])
    dps = check_digits("dps", args.dps, minimum=16)
    Ns = spec_range(args.N) or parse_N(args.N)  # a range is never materialised before the budget
    est = check_budget(
        f"N up to {Ns[-1]} ({len(Ns)} values) at dps = {dps}",
        estimate_cost(Ns, dps),
        0.0,
        "ask for fewer or smaller N, or fewer digits",
    )[0]
    _announce("conditioning", est)
    res = condition_curve(exp, N=Ns, h=args.h, dps=dps, progress=_progress("conditioning N"))
    for note in res.notes:  # a null or a value beyond dps is never without a word
        print(f"note: {note}", file=sys.stderr, flush=True)
    return res.as_dict()


def case_from_args(args, **fields):
    """The :class:`~gravalign.case.Case` the case options of ``filter`` and ``design`` describe.

    Parameters
    ----------
    args : argparse.Namespace
        The common options and :data:`CASE_OPTIONS`.
    **fields
        Further fields of the case (``hours``, ``form``).

    Returns
    -------
    Case
    """
    from dataclasses import replace as dc_replace

    from gravalign._prior import Prior
    from gravalign.aids import check_aids
    from gravalign.case import Case
    from gravalign.imu_errors import parse_imu
    from gravalign.rotation import parse_rotation
    from gravalign.validation import check_positive

    sensors = {k: getattr(args, k) for k in ("sig_v", "sig_f", "sigma_q") if getattr(args, k, None) is not None}
    exp = experiment_from_args(args, h=check_positive("h", args.h), **sensors)
    prior = Prior.parse(args.sigma0) if args.sigma0 else Prior()
    if args.prior != "independent":
        prior = dc_replace(prior, init=args.prior)  # checked by Prior
    imu = parse_imu(
        args.scale_factor, args.arw, args.gnss_markov, args.gnss_velocity, turn_jumps=not args.no_turn_jumps
    )
    return Case(
        exp=exp,
        variant=exp.variant,
        rotation=parse_rotation(args.rotation, "--rotation"),
        aids=check_aids(args.aid, "--aid"),
        imu=imu,
        prior=prior,
        **fields,
    )


def _model_words(variant: str) -> dict:
    """Which model a run used and whether an INS can implement it (the simulator's mechanisations)."""
    from gravalign._variants import get_variant
    from gravalign.simulation import REALISABLE, VARIANT_OF_GRAVITY

    mech = {v: g for g, v in VARIANT_OF_GRAVITY.items()}.get(variant)
    ok = bool(mech is not None and REALISABLE[mech])
    if mech is None:
        note = (
            f"variant {variant!r} is not the flow of any INS mechanisation of the simulator (the printed paper's "
            "model is not); --variant derived-gradient is the model of an INS that computes gravity at its own "
            "position"
        )
    elif ok:
        note = f"variant {variant!r}: the flow of the {mech!r} mechanisation, which an INS can implement"
    else:
        note = (
            f"variant {variant!r}: the flow of the {mech!r} mechanisation, which needs the true attitude and so no "
            "INS can implement; --variant derived-gradient is the realisable one"
        )
    return {"variant": variant, "description": get_variant(variant).description, "realisable": ok, "note": note}


def _filter(args):
    from gravalign.budget import horizon_note
    from gravalign.kalman import prior_limits
    from gravalign.validation import check_count, check_positive

    hours = check_positive("hours", args.hours)
    every = check_count("every", args.every, minimum=0)
    case = case_from_args(args, hours=hours, form=args.form)
    steps = case.steps  # rounded up; capped at 1e18 (the budget refuses it)
    note = horizon_note(hours, case.exp.h, steps)
    est = case.check_budget(
        runs=2,
        what=f"hours = {hours:g} ({steps if steps < 10**9 else float(steps):.4g} "
        f"steps of h = {case.exp.h:g} s, form {args.form!r}; two runs, the second "
        f"for the prior-limited marks)",
    )
    _announce("filter", est)
    if note:
        print(f"note: {note}", file=sys.stderr, flush=True)
    done = case.run(progress=_progress("filter cycle"))
    # the data or the prior? (a second run, sigma0 x 10)
    P0s = case.covariance(done.model.state_names, case.prior.scaled(10.0))
    extra = {"aids": [a.label for a in case.aids], "rotation": case.rotation.label, "imu_errors": case.imu.label}
    extra.update(prior_limits(done.model, done.P0, steps, form=args.form, run=done.run, P0_scaled=P0s).as_dict())
    run = done.run
    every = every or max(1, steps // 200)
    idx = list(range(0, steps + 1, every))
    if idx[-1] != steps:
        idx.append(steps)
    model = _model_words(case.variant)
    if not model["realisable"]:
        print(f"note: {model['note']}", file=sys.stderr, flush=True)
    return {
        "t": run.t[idx],
        "state_names": list(done.model.state_names),
        "sigma": run.sigma[idx],
        "form": run.form,
        "variant": case.variant,
        "model": model,
        **extra,
        "setup": case.setup(),
        **({"note": note} if note else {}),
    }


def _practice(args):
    from gravalign.lessons.practice import write_practice

    return {"files": write_practice(args.out, args.chapter or None)}


def lab_command(folder, port: int = 8888, root: bool | None = None) -> tuple[list, dict]:
    """The JupyterLab command of ``lab``: (argv, environment additions).

    On 127.0.0.1 only, with Jupyter's own random token; ``--allow-root`` only when run as root
    (containers, CI machines); the repository's Lab settings (``.jupyter``: a MyST file opens as a
    notebook) through ``JUPYTER_CONFIG_PATH`` when the library runs from a clone.

    Parameters
    ----------
    folder : str or path
        The folder Lab opens.
    port : int
        In [1024, 65535].
    root : bool, optional
        Running as root (default: the effective user id is 0).

    Returns
    -------
    (list of str, dict)
    """
    import pathlib

    from gravalign.validation import check_count

    port = check_count("port", port, minimum=1024, maximum=65535)
    if root is None:
        root = hasattr(os, "geteuid") and os.geteuid() == 0
    argv = [sys.executable, "-m", "jupyter", "lab", str(folder), "--ip=127.0.0.1", f"--port={port}"]
    if root:
        argv.append("--allow-root")
    env = {}
    settings = pathlib.Path(__file__).resolve().parents[1] / ".jupyter"
    if (settings / "labconfig").is_dir():
        env["JUPYTER_CONFIG_PATH"] = str(settings)
    return argv, env


def _lab(args):
    import pathlib
    import subprocess

    from gravalign.output import check_output_dir
    from gravalign.validation import check_count

    check_count("port", args.port, minimum=1024, maximum=65535)  # everything checked before anything is written
    folder = pathlib.Path(args.folder)
    wrote = []
    if not folder.exists():
        check_output_dir(folder, "--folder")  # the practice notebooks, written once; a worked folder is opened as it is
        from gravalign.lessons.practice import write_practice

        wrote = write_practice(folder, None)
    elif not folder.is_dir():
        raise ValueError(f"--folder: {folder} is a file, not a folder")
    argv, env = lab_command(folder, args.port)
    if args.print:
        return {"command": argv, "environment": env, "wrote": wrote}
    from gravalign._optional import optional_import

    optional_import("jupyterlab", "the lab command")
    print(f"lab: starting JupyterLab on http://127.0.0.1:{args.port} in {folder} (Ctrl-C stops it)", file=sys.stderr)
    return {"exit_status": subprocess.call(argv, env={**os.environ, **env})}


def estimate_figures(hours, N: int, h: float = 20.0, dims: int = 3, extras: bool = True) -> tuple[float, float]:
    """Estimated time (s) and peak memory (bytes) of the ``figures`` command
    (:func:`gravalign.figures.write_figures` in this process).

    Made without importing :mod:`gravalign.figures` (matplotlib), so that a refusal answers at
    once: the Fig. 1 curve N = 2..``N`` at 50 digits (:func:`gravalign.conditioning.estimate_cost`),
    two kept covariance runs of ``hours`` (:func:`gravalign.kalman.estimate_run`), and what does
    not depend on them, measured on the reference machine of
    :func:`gravalign.conditioning.estimate_pass` and scaled by this machine's measured speed
    (:func:`gravalign.budget.arb_speed`): 8 s of imports, 3 s to draw and write each figure (PNG
    and PDF; 7, or 10 with the extras), 100 s for the extra figures' studies (observability near
    the pole, linearisation check, Schuler loop).  Memory: the kept run and ~4 (K+1, n) arrays of
    its realisation.  (Measured against the whole command: ``bench/estimates.py --cli``;
    ``write_figures`` checks a cruder sum against the library's limit itself.)

    Parameters
    ----------
    hours : float
        Kalman horizon, h, > 0.
    N : int
        Largest N of Fig. 1, in [2, 100000].
    h : float
        Measurement step, s.
    dims : {2, 3}
    extras : bool
        The extra figures too.

    Returns
    -------
    (seconds, nbytes) : tuple of float
    """
    from gravalign.budget import ARB_SPEED_FLOOR, arb_speed, current_time_limit, steps_for_hours
    from gravalign.conditioning import estimate_cost
    from gravalign.kalman import estimate_run
    from gravalign.validation import check_count, check_flag

    steps = steps_for_hours(hours, h)
    N = check_count("N", N, minimum=2, maximum=100_000)
    if not isinstance(dims, int) or isinstance(dims, bool) or dims not in (2, 3):
        raise ValueError(f"dims must be 2 or 3, got {dims!r:.40}")
    extras = check_flag("extras", extras)
    n = 18 if dims == 3 else 14
    t_k, b_k = estimate_run(n, 6, steps, "sqrt", True)
    t = estimate_cost(range(2, N + 1), 50) + 2 * t_k
    fixed = 8.0 + 3.0 * (10 if extras else 7) + (100.0 if extras else 0.0)
    nbytes = b_k + 32.0 * (steps + 1) * n
    floor = t + fixed * ARB_SPEED_FLOOR
    if floor > current_time_limit():
        return floor, nbytes
    return t + fixed * arb_speed(), nbytes


def _figures(args):
    from gravalign.budget import check_budget
    from gravalign.output import check_output_dir

    exp = experiment_from_args(args)
    check_output_dir(args.out, "out")  # a bad destination is the one line said, before any estimate
    # estimated before gravalign.figures (matplotlib) is imported: a refusal answers at once
    est = check_budget(
        f"hours = {args.hours:g} and N = {args.N}",
        *estimate_figures(args.hours, args.N, exp.h, exp.dims, extras=not args.no_extras),
        "ask for fewer hours or a smaller N",
    )[0]
    from gravalign.figures import write_figures

    started = []

    def progress(line):  # the estimate is said once write_figures has checked all it is given
        if not started:
            started.append(True)
            _announce("figures", est)
        if line.startswith("estimated "):  # the gallery's own, cruder one: one estimate is said
            return
        print(line, file=sys.stderr, flush=True)

    files = write_figures(
        args.out,
        hours=args.hours,
        N=args.N,
        exp=experiment_from_args(args),
        progress=progress,
        extras=not args.no_extras,
    )
    return {"files": files}


def _margin(text) -> float:
    """``--margin``: ``10%`` or a fraction ``0.1``, in [0, 10]."""
    t = str(text).strip()
    try:
        val = float(t[:-1]) / 100 if t.endswith("%") else float(t)
    except ValueError:
        raise ValueError(
            f"--margin must be a percentage (10%) or a fraction (0.1) in [0, 10], got {text!r:.40}"
        ) from None
    if not 0.0 <= val <= 10.0:
        raise ValueError(f"--margin must lie in [0, 10] (0 % to 1000 %), got {text!r:.40}")
    return val


def _design(args):
    from gravalign.validation import check_range

    target = check_range("target", args.target, 1e-15, 1.0)
    margin = _margin(args.margin)
    case = case_from_args(args, hours=args.hours)
    # the solver's own estimate (design_runs), checked here before the solve starts
    from gravalign.case import design_runs

    solved = case.scaled({k: 1.0 + margin for k in case.sources() if k != "reference"}) if margin else case
    est = solved.check_budget(
        runs=design_runs(len(solved.sources()) + 1, True, args.headroom),
        what=f"a design solve of {case.hours:g} h (h = {case.exp.h:g} s)",
    )
    _announce("design", est)
    from gravalign.realins import solve_attitude_sigma

    return solve_attitude_sigma(case=case, target=target, margin=margin, headroom=args.headroom).as_dict()


def _target(text) -> float:
    """``--target``: ``0.1mGal`` or m/s^2 (a plain number)."""
    t = str(text).strip()
    try:
        val = float(t[:-4]) * 1e-5 if t.lower().endswith("mgal") else float(t)
    except ValueError:
        raise ValueError(f"--target must be a number in m/s^2 or NUMBERmGal (0.1mGal), got {text!r:.40}") from None
    return val


def _site(text) -> tuple:
    """``--site LAT[,LON[,H]]``: deg, deg, m."""
    parts = str(text).split(",")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        vals = []
    if not 1 <= len(vals) <= 3 or len(vals) != len(parts):
        raise ValueError(f"--site must be LAT[,LON[,H]] (deg, deg, m), got {text!r:.60}")
    return tuple(vals) + (0.0,) * (3 - len(vals))


def _report(args):
    from gravalign.budget import check_budget
    from gravalign.case import design_runs
    from gravalign.output import check_output_dir
    from gravalign.realins import monte_carlo_cost
    from gravalign.report import datasheet_case, design_report, load_datasheet, write_report
    from gravalign.rotation import parse_rotation
    from gravalign.validation import check_count

    lat, lon, hgt = _site(args.site)
    target, margin = _target(args.target), _margin(args.margin)
    check_output_dir(args.out, "out", file_names=["report.json", "report.md", "report.html"])
    ds = load_datasheet(args.imu)
    scheds = [s.strip() for s in args.schedules.split(",") if s.strip()]
    for s in scheds:
        parse_rotation(None if s == "none" else s, "--schedules")
    seeds = check_count("seeds", args.seeds, minimum=0, maximum=100_000)
    base = datasheet_case(ds, lat, hgt, args.hours, args.h)
    run = base.check_budget(runs=1)
    n_src = len(base.sources()) + 1
    from gravalign.gridmap import workers

    # the solves run here, the seeds on the workers
    n_workers = 1 if args.scheduler == "serial" or "://" in str(args.scheduler) else workers()
    # the solves of every schedule and the Monte Carlo of one design here; the report checks the
    # Monte Carlo of every reachable design once the solves have said which are
    # per schedule: the solve with its headroom, and the trade-off (its largest value, ~12 runs, and
    # three plain solves)
    per = design_runs(n_src, True, True) + 12 + 3 * design_runs(n_src, False, False)
    est = len(scheds) * per * run + seeds * monte_carlo_cost(base) / n_workers
    est = check_budget(
        f"a report of {len(scheds)} schedules with {seeds} Monte Carlo seeds",
        est,
        0.0,
        "ask for fewer seeds (--seeds) or schedules, or a shorter horizon",
    )[0]
    _announce("report", est)
    executor = None if args.scheduler == "serial" else args.scheduler
    rep = design_report(ds, lat, lon, hgt, target, args.hours, margin, scheds, seeds, args.h, executor)
    files = write_report(rep, args.out)
    return {"headline": rep.headline, "confirmed": rep.confirmed, "files": files}


def _sweep(args):
    from gravalign.studies import estimate, parse_grid, run_study
    from gravalign.validation import check_count

    grid = parse_grid(args.grid or [])
    case = case_from_args(args, hours=args.hours)
    kw = {}
    if args.study == "design":
        kw = {"target": args.target, "margin": _margin(args.margin)}
    elif args.study == "conditioning":
        kw = {"N": args.N, "dps": args.dps}
    est = estimate(args.study, grid, case, **kw)
    executor = args.scheduler
    if executor not in ("serial", "processes") and "://" not in str(executor):
        raise ValueError(
            f"--scheduler must be serial, processes or a Dask address tcp://HOST:PORT, got {executor!r:.60}"
        )
    if args.workers is not None:
        n = check_count("workers", args.workers, minimum=1, maximum=1024)
        if executor == "processes":
            import os

            os.environ["GRAVALIGN_WORKERS"] = str(n)
    from gravalign.budget import current_time_limit

    if est > current_time_limit():  # refused before the progress lines (the budget of main)
        raise ValueError(
            f"the sweep of {grid.size} points is estimated at {est:.3g} s on this machine (serially), "
            f"over the {current_time_limit():g}-s budget: {FORCE_HINT}, run it on more workers, or on "
            "a smaller grid"
        )
    print(f"sweep: {grid.size} points, estimated {est:.3g} s serially on this machine", file=sys.stderr, flush=True)
    ds = run_study(
        args.study,
        grid,
        base=case,
        executor=executor,
        out=args.out,
        resume=args.resume,
        force=args.force,
        progress=True if sys.stderr.isatty() else _progress("sweep point"),
        **kw,
    )
    failed = int((ds["error"] != "").sum())
    out = {
        "study": args.study,
        "points": grid.size,
        "failed": failed,
        "grid": grid.as_dict(),
        "out": None if args.out is None else str(args.out),
        "estimate_seconds": est,
    }
    if args.json:
        out["variables"] = {
            k: {"dims": list(v.dims), "units": v.attrs.get("units", ""), "values": v.values.tolist()}
            for k, v in ds.data_vars.items()
            if k != "case"
        }
    return out


#: the one ``--aid`` option (every subcommand that takes aids)
AID_OPTION = (
    "--aid",
    dict(
        action="append",
        default=[],
        help="aid, repeatable: attitude:1arcsec[:tie=0.1arcsec][:mount=5arcsec]"
        "[:markov=0.1arcsec/1h] | azimuth:10arcsec (arcsec or rad; bias= is the tie, "
        "fixed in ox; mount turns with the IMU; markov: Gauss-Markov sigma/tau)",
    ),
)
#: the one ``--rotation`` option
ROTATION_OPTION = (
    "--rotation",
    dict(default=None, help="IMU indexing: z180:30min | z90:30min | z180x180:30min (s, min, h)"),
)

#: the options that describe a filter case, shared by ``filter``, ``design`` and ``sweep``
CASE_OPTIONS = [
    ("--h", dict(type=float, default=20.0, help="step h, s, in [1e-3, 86400]")),
    ("--hours", dict(type=float, default=24.0, help="horizon T, hours, > 0 (refused beyond the time/memory estimate)")),
    ("--sigma0", dict(default="", help="prior sigmas, e.g. dq=10,dp=0.1,beta=1e-3,g=1e-3")),
    ("--sig-v", dict(type=float, default=None, help="gyro sigma^v of eq. (6), rad/s (default the paper's 5e-9)")),
    ("--sig-f", dict(type=float, default=None, help="accelerometer sigma^f of eq. (6), m/s^2 (default 1e-6)")),
    ("--sigma-q", dict(type=float, default=None, help="white GNSS position sigma^q of eq. (4), m (default 0.1)")),
    (
        "--prior",
        dict(
            default="independent",
            help="independent (the paper's diagonal P0) | consistent "
            "(INS initialised at the GNSS fix: dq0 = Q beta0 + e, dp0 = -s W beta0 + s' Omega e)",
        ),
    ),
    AID_OPTION,
    ROTATION_OPTION,
    (
        "--scale-factor",
        dict(default=None, help="scale-factor sigmas per axis: accel=1ppm,gyro=1ppm (random constants)"),
    ),
    ("--arw", dict(default=None, help="gyro angle random walk: 0.001deg/rth (deg/sqrt(h)) or 1e-6rad/rts")),
    ("--gnss-markov", dict(default=None, help="correlated GNSS position error: SIGMAm:TAU, e.g. 0.3m:30min")),
    (
        "--gnss-velocity",
        dict(default=None, help="white GNSS velocity noise on J^p, m/s (default: the fixed-base assumption, none)"),
    ),
    ("--no-turn-jumps", dict(action="store_true", help="leave out the attitude jump theta S^g of each turn")),
]


#: name -> (handler, [(option, keyword arguments of add_argument)])
SUBCOMMANDS = {
    "model": (_model, "F, H, R, Qc of eqs. (3)-(6)", []),
    "variants": (_variants, "the registered model variants", []),
    "observability": (
        _observability,
        "rank, singular values, null space (50 digits)",
        [
            ("--dps", dict(type=int, default=50, help="significant digits, in [30, 2000]")),
            (
                "--tau",
                dict(
                    type=float,
                    default=None,
                    help="time scale of the Krylov operator, s, in [1e-2, 1] x min(1/u, 30/rho(F)) "
                    "(default: the top, 1/u)",
                ),
            ),
            AID_OPTION,
            ROTATION_OPTION,
        ],
    ),
    "conditioning": (
        _conditioning,
        "Fig. 1: lg mu(N) of the operator of eq. (7)",
        [
            ("--h", dict(type=float, default=100.0, help="step h, s, in [1e-3, 86400] (paper: 100)")),
            ("--N", dict(default="2:2000", help="'a:b', 'a:b:step' or a comma list, each N in [2, 1000000]")),
            ("--dps", dict(type=int, default=50, help="significant digits, in [16, 2000] (paper: 50)")),
            (
                "--force",
                dict(
                    action="store_true", help="run past the time limit (10 min, a sweep 1 h; the estimate is printed)"
                ),
            ),
        ],
    ),
    "filter": (
        _filter,
        "sigma of the Kalman filter of eq. (8) over time",
        CASE_OPTIONS
        + [
            ("--form", dict(default="sqrt", help="; ".join(f"{f.name}: {f.description}" for f in FORMS.values()))),
            ("--every", dict(type=int, default=0, help="output every n-th step, >= 0 (0: ~200 rows)")),
            (
                "--force",
                dict(
                    action="store_true", help="run past the time limit (10 min, a sweep 1 h; the estimate is printed)"
                ),
            ),
        ],
    ),
    "design": (
        _design,
        "largest attitude-reference sigma meeting a target on sigma(g1..3) at the horizon "
        "(the --aid attitude entry is the reference: its tie, mount and markov are kept, the solver "
        "sets its white sigma)",
        CASE_OPTIONS
        + [
            (
                "--target",
                dict(type=float, default=1e-6, help="target on sigma of g1, g2, g3 at T, m/s^2, in [1e-15, 1]"),
            ),
            (
                "--margin",
                dict(
                    default="0",
                    help="robust design: every stated error sigma x (1 + F) at once; 10%% or 0.1, in [0, 10]",
                ),
            ),
            (
                "--headroom",
                dict(
                    action=argparse.BooleanOptionalAction,
                    default=True,
                    help="find, per error source, the factor it alone may grow at the answer before the "
                    "target is missed; the smallest names the design's limit (default on; --no-headroom "
                    "skips it: no limit is then named, the knife edge is still tested)",
                ),
            ),
            (
                "--force",
                dict(
                    action="store_true", help="run past the time limit (10 min, a sweep 1 h; the estimate is printed)"
                ),
            ),
        ],
    ),
    "sweep": (
        _sweep,
        "a study (sigma, design, conditioning) over a grid of named parameters, serially, on all "
        "cores or on a Dask cluster, into a NetCDF file",
        CASE_OPTIONS
        + [
            ("--study", dict(default="sigma", help="sigma | design | conditioning")),
            (
                "--grid",
                dict(
                    action="append",
                    default=[],
                    help="NAME=a:b:step or NAME=v1,v2 (repeatable): latitude, h, "
                    "grade, sig_v, sig_f, sigma_q, variant, rotation, aid "
                    "('+' joins aids, 'none'), accel_scale, gyro_scale, arw, "
                    "gnss_sigma, gnss_velocity, prior, hours, form, target, margin",
                ),
            ),
            ("--target", dict(type=float, default=1e-6, help="design: target on sigma(g1..3), m/s^2")),
            ("--margin", dict(default="0", help="design: margin F, 10%% or 0.1")),
            ("--N", dict(default="2:2000:100", help="conditioning: cycle counts")),
            ("--dps", dict(type=int, default=50, help="conditioning: digits")),
            (
                "--scheduler",
                dict(
                    default="serial",
                    help="serial | processes (all cores) | tcp://HOST:PORT (a Dask "
                    "scheduler; pip install 'gravalign[scale]')",
                ),
            ),
            (
                "--workers",
                dict(type=int, default=None, help="processes of --scheduler processes (default: min(2, cores))"),
            ),
            ("--out", dict(default=None, help="NetCDF file, written whole as points finish")),
            ("--resume", dict(action="store_true", help="continue the study in --out")),
            (
                "--force",
                dict(
                    action="store_true", help="run past the time limit (10 min, a sweep 1 h; the estimate is printed)"
                ),
            ),
        ],
    ),
    "report": (
        _report,
        "the design report of a datasheet at a site: per schedule the largest reference sigma, its limit, "
        "knife edges and a nonlinear Monte Carlo, as report.json, report.md and report.html",
        [
            ("--imu", dict(required=True, help="the TOML datasheet (gravalign/report/datasheets/*.toml: examples)")),
            ("--h", dict(type=float, default=20.0, help="step h, s, in [1e-3, 86400]")),
            ("--hours", dict(type=float, default=24.0, help="horizon T, hours, > 0")),
            ("--site", dict(required=True, help="LAT[,LON[,H]]: deg, deg, m")),
            ("--target", dict(default="0.1mGal", help="sigma target on g1..3: 0.1mGal or m/s^2")),
            ("--margin", dict(default="10%", help="every stated error x (1 + F) at once: 10%% or 0.1")),
            ("--seeds", dict(type=int, default=100, help="Monte Carlo seeds per design (0: none)")),
            ("--schedules", dict(default="z180x180:30min,z180:30min,none", help="comma list ('none': fixed)")),
            (
                "--scheduler",
                dict(default="processes", help="serial, processes (all cores) or a Dask address tcp://HOST:PORT"),
            ),
            ("--out", dict(required=True, help="output folder (new, empty, or one gravalign wrote)")),
            (
                "--force",
                dict(
                    action="store_true", help="run past the time limit (10 min, a sweep 1 h; the estimate is printed)"
                ),
            ),
        ],
    ),
    "lab": (
        _lab,
        "open the practice notebooks (written first if the folder is new) in JupyterLab, on 127.0.0.1 "
        "with a token, as root too",
        [
            ("--folder", dict(default="practice", help="the folder to open (default practice/)")),
            ("--port", dict(type=int, default=8888, help="port, in [1024, 65535]")),
            ("--print", dict(action="store_true", help="print the command instead of running it")),
        ],
    ),
    "practice": (
        _practice,
        "write the practice notebooks (exercises to do: no solutions, answer and check cells)",
        [
            ("--out", dict(required=True, help="output folder (created; a folder of other files is refused)")),
            ("--chapter", dict(action="append", default=[], help="only this chapter (repeatable)")),
        ],
    ),
    "figures": (
        _figures,
        "write Figs. 1-7 and the extra figures as PNG and PDF",
        [
            ("--out", dict(required=True, help="output directory")),
            ("--hours", dict(type=float, default=24.0, help="Kalman horizon, hours")),
            ("--N", dict(type=int, default=2000, help="largest N of Fig. 1, in [2, 100000]")),
            ("--no-extras", dict(action="store_true", help="only Figs. 1-7")),
            (
                "--force",
                dict(
                    action="store_true", help="run past the time limit (10 min, a sweep 1 h; the estimate is printed)"
                ),
            ),
        ],
    ),
}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    from gravalign import __version__

    parser = argparse.ArgumentParser(
        prog="python -m gravalign", description="INS alignment with 3D gravimetry (Devyatisilny & Chislov)"
    )
    parser.add_argument("--version", action="version", version=f"gravalign {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (_, help_, options) in SUBCOMMANDS.items():
        sp = sub.add_parser(name, help=help_)
        _common(sp)
        if name in ("design", "sweep"):  # one default variant for the solver, API and CLI
            sp.set_defaults(variant="derived-gradient")
        for opt, kw in options:
            sp.add_argument(opt, **kw)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 ok, 2 bad input, a refused run (time estimate beyond
        :data:`CLI_TIME_LIMIT_SECONDS` without ``--force``, or memory) or a filter breakdown,
        130 interrupted (Ctrl-C), 141 standard output closed by its reader (no traceback).  argparse errors
        exit with 2 as well.
    """
    import signal

    import gravalign

    starting = getattr(gravalign, "_interrupted_while_starting", None)  # python -m's start-up handler
    if starting is not None and signal.getsignal(signal.SIGINT) is starting:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # from here Ctrl-C raises KeyboardInterrupt
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:
        print("interrupted: stopped by Ctrl-C; no result written", file=sys.stderr)
        return 130
    try:
        from gravalign.budget import time_limit
        from gravalign.gridmap import one_blas_thread

        one_blas_thread()  # the same arithmetic as the workers (deterministic)
        force = bool(getattr(args, "force", False))
        limit = CLI_TIME_LIMIT_SECONDS
        if args.command == "sweep":  # a batch of runs: the sweep's own budget (1 h, the book says so)
            from gravalign.studies import BUDGET_SECONDS

            limit = BUDGET_SECONDS
        with time_limit(float("inf") if force else limit, "" if force else FORCE_HINT):
            result = SUBCOMMANDS[args.command][0](args)
        clean = _finite_or_null(result)
        text = json.dumps(clean, allow_nan=False) if args.json else "\n".join(_text(clean))
    except (ValueError, ArithmeticError) as exc:  # bad input; a filter form breaking down
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:  # an optional dependency (the message names its extra)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C: one line, no traceback, nothing printed
        print(f"interrupted: {args.command} stopped by Ctrl-C; no result written", file=sys.stderr)
        return 130
    except MemoryError:
        print(f"error: {args.command} ran out of memory; ask for a smaller run", file=sys.stderr)
        return 2
    try:
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
    except BrokenPipeError:  # the reader closed the pipe (| head): not an error
        _stdout_to_devnull()
        return 141
    except KeyboardInterrupt:  # Ctrl-C while writing: the output is cut, say so
        _stdout_to_devnull()
        print(
            f"interrupted: {args.command} stopped by Ctrl-C while writing; the output above is incomplete",
            file=sys.stderr,
        )
        return 130
    return 0


def _stdout_to_devnull() -> None:
    """Point the file descriptor of stdout at os.devnull, so that the interpreter's own flush at
    exit does not raise BrokenPipeError again (the recipe of the Python docs, signal module).
    """
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a captured stdout without a descriptor
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def _finite_or_null(o):
    """JSON-ready copy: arrays to lists, numpy scalars to Python, non-finite floats to None,
    -0.0 to 0.0.
    """
    if isinstance(o, np.ndarray):
        from gravalign._precision import to_float

        return _finite_or_null(to_float(o).tolist())
    if isinstance(o, (np.floating, float)):
        o = float(o)
        return o + 0.0 if np.isfinite(o) else None
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, dict):
        return {k: _finite_or_null(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite_or_null(v) for v in o]
    return o


def _scalar_text(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _text(o, indent: str = "") -> list[str]:
    """A readable summary of a JSON-ready result: one ``key: value`` line per scalar, short lists in
    one line, long lists and tables by their size and their last row (``--json`` prints everything).
    """
    lines = []
    for k, v in o.items() if isinstance(o, dict) else enumerate(o):
        if isinstance(v, dict):
            lines.append(f"{indent}{k}:")
            lines += _text(v, indent + "  ")
        elif isinstance(v, list) and v and all(isinstance(r, list) for r in v):
            last = ", ".join(_scalar_text(x) for x in v[-1][:12]) + (", ..." if len(v[-1]) > 12 else "")
            lines.append(f"{indent}{k}: {len(v)} rows x {len(v[-1])}; last row: {last}")
        elif isinstance(v, list) and len(v) > 12:
            lines.append(f"{indent}{k}: {len(v)} values, {_scalar_text(v[0])} .. {_scalar_text(v[-1])}")
        elif isinstance(v, list) and any(isinstance(x, dict) for x in v):
            lines.append(f"{indent}{k}:")
            for i, x in enumerate(v):
                lines.append(f"{indent}  [{i}]")
                lines += _text(x, indent + "    ") if isinstance(x, dict) else [f"{indent}    {_scalar_text(x)}"]
        elif isinstance(v, list):
            lines.append(f"{indent}{k}: " + ", ".join(_scalar_text(x) for x in v))
        else:
            lines.append(f"{indent}{k}: {_scalar_text(v)}")
    if isinstance(o, dict) and isinstance(o.get("sigma"), list) and o["sigma"] and "state_names" in o:
        t = o.get("t", [None])[-1]
        lines.append(f"{indent}final sigma (SI)" + (f" at t = {_scalar_text(t)} s" if t is not None else "") + ":")
        lines += [f"{indent}  {n}: {_scalar_text(x)}" for n, x in zip(o["state_names"], o["sigma"][-1])]
    return lines
