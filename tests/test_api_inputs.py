"""Every public callable answers a bad input with a ValueError naming the parameter (issue #18).

A property test: Hypothesis (deterministic, ``derandomize=True``) picks a public callable of the
top-level package or of a main module, one of its parameters and a wrong value for it -- a wrong
type (str, bool, complex, None), a non-finite number (nan, inf), a value out of range, a wrong
shape, or a bad element inside an array or a sequence -- replaces that one argument of a call
that is known to succeed, and asserts a ValueError whose message names the parameter.  The
expected outcome comes from USAGE.md's rules, not from the code under test.
"""

import datetime
import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gravalign as ga
from gravalign import (
    aids,
    budget,
    conditioning,
    experiments,
    explorers,
    figures,
    gravity,
    gridmap,
    imu_errors,
    kalman,
    naive,
    observability,
    realins,
    rotation,
    simulation,
)
from gravalign.kalman import _montecarlo as montecarlo
from gravalign.observability import _gramian as gramian


@functools.cache
def base():
    e = ga.Experiment.paper()
    dm = ga.discrete_model(e)
    P0 = ga.Prior().covariance(e, dm.state_names)
    run = ga.kalman.covariance_run(dm, P0, 3, keep=True)
    return e, dm, P0, run


SCALAR_BAD = {"str": "3", "bool": True, "complex": 1 + 1j, "none": None, "nan": math.nan, "inf": math.inf}


def array_bad(shape):
    good = np.eye(*shape[-2:]) if len(shape) >= 2 else np.ones(shape)
    good = np.broadcast_to(good, shape).copy()
    inside_bool = good.tolist()
    flat = inside_bool
    while isinstance(flat[0], list):
        flat = flat[0]
    flat[0] = True
    inside_str = good.astype(object)
    inside_str.flat[0] = "1"
    return {
        "str": "P",
        "bool": True,
        "none": None,
        "bool_array": good.astype(bool),
        "complex_array": good + 1j,
        "nan_array": good * np.nan,
        "bool_inside": inside_bool,
        "str_inside": inside_str.tolist(),
        "shape": np.ones(tuple(s + 1 for s in shape)),
        "ragged": [[1.0, 2.0], [3.0]],
    }


def scalars(*extra, skip=()):
    out = {k: v for k, v in SCALAR_BAD.items() if k not in skip}
    out.update({f"value{i}": v for i, v in enumerate(extra)})
    return out


def cases():
    """(label, callable, good keyword arguments, {parameter: {kind: bad value}}, {parameter: names in the message})."""
    e, dm, P0, run = base()
    J = np.zeros((4, 6))
    return [
        (
            "Experiment.paper",
            ga.Experiment.paper,
            dict(latitude=45.0),
            {
                "latitude": scalars(91.0, -1e300),
                "h": scalars(0.0, -1.0, 1e9),
                "sigma_q": scalars(-1.0, 1e9),
                "earth_rate": scalars(0.0, 1.0),
                "radius": scalars(1.0, 1e300),
                "dims": scalars(4, 2.5),
                "variant": scalars(skip=("str",)) | {"unknown": "no-such-variant"},
            },
            {},
        ),
        ("Prior", ga.Prior, dict(dq=1.0), {k: scalars(-1.0, 1e300) for k in ("dq", "dp", "beta", "g")}, {}),
        (
            "Prior.covariance",
            lambda exp, names: ga.Prior().covariance(exp, names),
            dict(exp=e, names=dm.state_names),
            {
                "exp": {"none": None, "str": "paper", "num": 3},
                "names": {"none": None, "num": 3, "str": "dq1", "bad": ("dq1", 7), "set": {"dq1"}},
            },
            {},
        ),
        ("discrete_model", ga.discrete_model, dict(exp=e), {"exp": {"none": None, "str": "paper", "num": 1.0}}, {}),
        (
            "covariance_run",
            ga.kalman.covariance_run,
            dict(model=dm, P0=P0, steps=3),
            {
                "model": {"none": None, "str": "dm", "num": 1.0},
                "P0": array_bad((18, 18)) | {"indefinite": -np.eye(18)},
                "steps": scalars(0, 2.5, -3),
                "form": scalars(skip=("str",)) | {"unknown": "cholesky", "mp": "mp5"},
                "keep": {"str": "yes", "num": 1, "none": None},
                "health": {"str": "no", "num": 0},
                "on_failure": {"unknown": "ignore", "none": None},
                "progress": {"str": "bar", "num": 3},
            },
            {"model": ("model",)},
        ),
        (
            "filter_data",
            ga.kalman.filter_data,
            dict(model=dm, run=run, J=J),
            {
                "model": {"none": None, "str": "dm", "2d": ga.discrete_model(ga.Experiment.paper(dims=2))},
                "run": {"none": None, "str": "run", "num": 1},
                "J": array_bad((4, 6)),
            },
            {"model": ("model", "run")},
        ),
        (
            "rts_smoother",
            ga.kalman.rts_smoother,
            dict(model=dm, run=run),
            {"model": {"none": None, "str": "dm"}, "run": {"none": None, "str": "run", "num": 1}},
            {},
        ),
        (
            "monte_carlo",
            ga.kalman.monte_carlo,
            dict(model=dm, P0=P0, steps=3, runs=2, seed=0),
            {
                "P0": array_bad((18, 18)),
                "steps": scalars(0, 2.5),
                "runs": scalars(0, 1.5),
                "seed": scalars(-1, 2**64, 1.5),
                "form": {"unknown": "x", "none": None},
            },
            {},
        ),
        (
            "simulate_linear",
            montecarlo.simulate_linear,
            dict(model=dm, P0=P0, steps=3, runs=1, seed=0),
            {"P0": array_bad((18, 18)), "steps": scalars(0, 2.5), "runs": scalars(0), "seed": scalars(-1)},
            {},
        ),
        (
            "ModelSchedule",
            ga.ModelSchedule,
            dict(models=(dm,), counts=(3,)),
            {
                "counts": {
                    "str_inside": ("3",),
                    "bool_inside": (True,),
                    "complex_inside": (1 + 0j,),
                    "zero": (0,),
                    "frac": (1.5,),
                    "one": 3,
                    "str": "3",
                    "none": None,
                    "nan": (math.nan,),
                },
                "models": {"none": None, "str": "dm", "bad": ("dm",)},
            },
            {},
        ),
        ("state_names", ga.state_names, dict(dims=3), {"dims": scalars(4, 0)}, {}),
        ("Precision", ga.Precision, dict(dps=50), {"dps": scalars(skip=("none",)) | {"small": 3, "big": 10**6}}, {}),
        ("deg_per_hour", ga.units.deg_per_hour, dict(x=1.0), {"x": scalars()}, {}),
        ("mgal", ga.units.mgal, dict(x=1.0), {"x": scalars()}, {}),
        ("micro_g", ga.units.micro_g, dict(x=1.0), {"x": scalars()}, {}),
        (
            "state_index",
            ga.state_index,
            dict(name="g1", dims=3),
            {"name": {"none": None, "num": 3, "unknown": "zz9"}, "dims": scalars(5)},
            {},
        ),
        (
            "condition_curve",
            conditioning.condition_curve,
            dict(exp=e, N=[2, 3]),
            {
                "N": {
                    "none": None,
                    "bool": True,
                    "small": 1,
                    "huge": 10**7,
                    "str_inside": ["2"],
                    "bool_inside": [True, 3],
                    "complex": 2 + 0j,
                    "nan": math.nan,
                },
                "h": scalars(0.0, 1e9),
                "dps": scalars(5, 10**6, 50.5),
                "exp": {"none": None, "str": "paper"},
            },
            {},
        ),
        (
            "float64_condition",
            conditioning.float64_condition,
            dict(exp=e, Ns=[3]),
            {"Ns": {"none": None, "str": "3", "bool_inside": [True], "neg": [-1], "huge": [10**7]}, "h": scalars(0.0)},
            {},
        ),
        (
            "mu_enclosure",
            conditioning.mu_enclosure,
            dict(exp=e, N=3, dps=30),
            {"N": scalars(1, 10**6), "dps": scalars(3), "h": scalars(-1.0)},
            {},
        ),
        (
            "observability",
            observability.observability,
            dict(exp=e, dps=30),
            {
                "dps": scalars(5, 10**5),
                "tau": scalars(skip=("none",)) | {"neg": -1.0, "huge": 1e12},
                "exp": {"none": None},
            },
            {},
        ),
        (
            "gramian_observability",
            gramian.gramian_observability,
            dict(exp=e, rotation="z180:1h", dps=30),
            {
                "periods": scalars(0, 10**9, 1.5),
                "dps": scalars(3),
                "rotation": {"num": 3, "bad": "z45:1h"},
                "aids": {"num": 3, "bad": ["sextant:1arcsec"]},
            },
            {},
        ),
        (
            "check_aids",
            aids.check_aids,
            dict(aids=["attitude:1arcsec"]),
            {
                "aids": {
                    "num": 3,
                    "letters": "a",
                    "bad": ["attitude:-1arcsec"],
                    "twice": ["azimuth:1arcsec", "azimuth:2arcsec"],
                    "bool": True,
                }
            },
            {},
        ),
        (
            "parse_rotation",
            rotation.parse_rotation,
            dict(spec="z90:30min"),
            {"spec": {"num": 3, "bool": True, "bad": "z90:-1s", "kind": "y90:1h", "huge": "z90:1e300s"}},
            {},
        ),
        (
            "model_schedule",
            rotation.model_schedule,
            dict(exp=e, rotation="z90:20s"),
            {"rotation": {"num": 3, "fraction": "z90:30s"}, "exp": {"none": None}},
            {"rotation": ("rotation",)},
        ),
        (
            "simulate",
            simulation.simulate,
            dict(exp=e, T=40.0),
            {
                "T": scalars(-1.0, 1e300),
                "g": {
                    "str": "g",
                    "short": (1.0, 2.0),
                    "bool_inside": (True, 0, 0),
                    "complex_inside": (1j, 0, 0),
                    "nan_inside": (math.nan, 0, 0),
                },
                "seed": scalars(-1),
                "gravity": {"unknown": "newton", "none": None},
            },
            {},
        ),
        (
            "sigma_at_horizon",
            experiments.sigma_at_horizon,
            dict(exp=e, hours=0.1),
            {"hours": scalars(0.0, -1.0, 1e300), "prior": {"str": "p", "num": 3}, "form": {"unknown": "x"}},
            {},
        ),
        (
            "run_experiment",
            ga.experiments.run_experiment,
            dict(hours=0.1),
            {
                "hours": scalars(0.0, 1e300),
                "seed": scalars(-1, 1.5),
                "truth": {"unknown": "x"},
                "exp": {"str": "paper", "num": 1},
            },
            {},
        ),
        (
            "steps_for_hours",
            budget.steps_for_hours,
            dict(hours=1.0, h=20.0),
            {"hours": scalars(0.0, -1.0, 1e-15), "h": scalars(0.0)},
            {},
        ),
        (
            "psd_factor",
            ga.kalman.psd_factor,
            dict(Q=np.eye(3)),
            {
                "Q": {
                    "str": "Q",
                    "none": None,
                    "bool": True,
                    "complex_array": np.eye(3) + 1j,
                    "nan_array": np.eye(3) * np.nan,
                    "str_inside": [["1", 0, 0], [0, 1, 0], [0, 0, 1]],
                    "not_square": np.ones((2, 3)),
                    "vector": np.ones(3),
                }
            },
            {},
        ),
        (
            "innovation_rcond",
            ga.kalman.innovation_rcond,
            dict(S=np.eye(6)),
            {
                "S": {
                    "str": "S",
                    "none": None,
                    "bool_array": np.eye(6, dtype=bool),
                    "inf_array": np.eye(6) * np.inf,
                    "not_square": np.ones((6, 5)),
                    "empty": np.zeros((0, 0)),
                    "ragged": [[1.0, 2.0], [3.0]],
                }
            },
            {},
        ),
        (
            "gram_blocks",
            conditioning.gram_blocks,
            dict(Phi=np.eye(18), H=np.eye(6, 18), N=2, work_dps=30),
            {
                "N": scalars(-1, 2.5, 10**7),
                "work_dps": scalars(3, 10**6),
                "every": {"zero": 0, "str": "1", "frac": 1.5},
                "Phi": {"not_square": np.ones((18, 17)), "vector": np.ones(18)},
                "H": {"columns": np.ones((6, 17))},
            },
            {},
        ),
        (
            "float64_condition normalised",
            conditioning.float64_condition,
            dict(exp=e, Ns=[3], normalised=False),
            {"normalised": {"str": "yes", "num": 1, "none": None}},
            {},
        ),
    ] + more_cases(e, dm, P0, run)


FLAG_BAD = {"str": "yes", "num": 1, "none": None}
SEQ_BAD = {
    "str": "45",
    "num": 45.0,
    "none": None,
    "set": {45.0},
    "str_inside": [45.0, "1"],
    "bool_inside": [True],
    "complex_inside": [1j],
    "nan_inside": [math.nan],
    "empty": [],
}


def more_cases(e, dm, P0, run):
    """The rest of the public API (issue #18's probe): one good call each, kept fast."""
    cm = ga.continuous_model(e)
    cfg = realins.AidConfig("a", None, ("attitude:1arcsec",))
    names3 = ga.state_names(3)
    bias_names = ga.continuous_model(e, aids=("attitude:1arcsec:bias=5arcsec",)).state_names
    day0 = datetime.datetime(2020, 1, 1)
    sig = np.asarray(run.sigma)
    pts = experiments.latitude_sweep([0.0, 45.0], base=e, hours=0.1)
    return [
        # the model namespace
        ("Site", ga.Site, dict(latitude=45.0), {"latitude": scalars(91.0), "gm": scalars(1.0)}, {}),
        (
            "Sensors",
            ga.Sensors,
            dict(sig_v=5e-9),
            {
                "sig_v": scalars(-1.0) | {"short": (1e-9, 1e-9), "bool_inside": (True, 0, 0), "set": {1e-9}},
                "lam_f": scalars(2.0),
            },
            {},
        ),
        ("Gnss", ga.Gnss, dict(sigma_q=0.1), {"sigma_q": scalars(-1.0) | {"str_inside": ("1", 0.1, 0.1)}}, {}),
        (
            "discrete_model-precision",
            ga.discrete_model,
            dict(exp=e, precision=30),
            {"precision": scalars(skip=("none",)) | {"small": 3, "frac": 30.5}},
            {},
        ),
        (
            "continuous_model",
            ga.continuous_model,
            dict(exp=e),
            {
                "precision": {"str": "30", "bool": True, "small": 3},
                "dims": scalars(4, skip=("none",)),
                "aids": {"num": 3, "bad": ["sextant:1arcsec"]},
                "orientation": {"str_inside": [["1", 0, 0], [0, 1, 0], [0, 0, 1]], "shape": np.eye(4), "bool": True},
            },
            {},
        ),
        (
            "discretise",
            ga.discretise,
            dict(model=cm, h=20.0),
            {"model": {"none": None, "str": "m", "discrete": dm}, "h": scalars(0.0, 1e9)},
            {},
        ),
        (
            "expm",
            ga.expm,
            dict(A=np.eye(3) * 0.1, precision=ga.Precision()),
            {
                "A": {k: v for k, v in array_bad((3, 3)).items() if k != "shape"} | {"nonsquare": np.ones((2, 3))},
                "precision": {"none": None, "num": 50, "str": "50"},
            },
            {},
        ),
        (
            "noise_factor",
            ga.noise_factor,
            dict(F=cm.F, Gw=cm.Gw, h=20.0),
            {
                "F": array_bad((18, 18)),
                "Gw": {"none": None, "str": "G", "rows": np.ones((17, 12))},
                "h": scalars(0.0, 1e9),
                "nodes": scalars(0, 2.5),
            },
            {},
        ),
        (
            "skew",
            ga.skew,
            dict(a=(1.0, 2.0, 3.0)),
            {
                "a": {
                    "none": None,
                    "num": 3.0,
                    "str": "abc",
                    "short": (1.0, 2.0),
                    "bool_inside": (True, 0, 0),
                    "complex_inside": (1j, 0, 0),
                    "nan_inside": (math.nan, 0, 0),
                    "set": {1.0, 2.0, 3.0},
                }
            },
            {},
        ),
        (
            "fixed_base_vectors",
            ga.fixed_base_vectors,
            dict(exp=e),
            {"exp": {"none": None, "str": "paper"}, "prec": {"none": None, "num": 30}},
            {},
        ),
        (
            "check_orientation",
            ga.check_orientation,
            dict(M=np.eye(3)),
            {
                "M": {
                    "str_inside": [["1", 0, 0], [0, 1, 0], [0, 0, 1]],
                    "bool_inside": [[True, 0, 0], [0, 1, 0], [0, 0, 1]],
                    "shape": np.eye(4),
                    "none": None,
                },
                "dims": scalars(4, skip=("none",)),
            },
            {},
        ),
        (
            "pythagorean_latitude",
            ga.pythagorean_latitude,
            dict(a=3, b=4),
            {"a": scalars(2.5), "b": scalars(2.5, 5)},
            {"b": ("b", "a, b")},
        ),
        ("working_digits", ga.working_digits, dict(dps=50), {"dps": scalars(3, 2.5), "extra": scalars(-1, 2.5)}, {}),
        (
            "to_float",
            ga.to_float,
            dict(a=np.eye(2)),
            {
                "a": {
                    "none": None,
                    "str": "P",
                    "bool_inside": [[True, 0.0]],
                    "str_inside": [["1", 0.0]],
                    "complex_inside": [[1j, 0.0]],
                }
            },
            {},
        ),
        (
            "to_mp_matrix",
            ga.to_mp_matrix,
            dict(a=np.eye(2)),
            {
                "a": {
                    "none": None,
                    "str": "P",
                    "num": 3.0,
                    "bool_inside": [[True, 0.0]],
                    "vector": [1.0, 2.0],
                    "empty": [],
                }
            },
            {},
        ),
        (
            "from_mp_matrix",
            ga.from_mp_matrix,
            dict(m=ga.to_mp_matrix(np.eye(2))),
            {"m": {"none": None, "array": np.eye(2), "str": "m"}},
            {},
        ),
        (
            "Variant",
            ga.Variant,
            dict(name="probe", description="d"),
            {
                "name": {"none": None, "num": 3, "empty": ""},
                "jp_beta_sign": {"bool": True, "two": 2, "float": 1.0},
                "gravity_gradient": FLAG_BAD,
                "tilt": FLAG_BAD,
            },
            {},
        ),
        # budget
        (
            "check_budget",
            budget.check_budget,
            dict(what="run", seconds=1.0, nbytes=1e3),
            {
                "seconds": {"str": "1", "bool": True, "none": None, "nan": math.nan, "neg": -1.0, "complex": 1j},
                "nbytes": {"str": "1", "none": None, "nan": math.nan},
                "what": {"none": None, "num": 3},
            },
            {},
        ),
        (
            "estimate_run",
            kalman.estimate_run,
            dict(n=18, m=6, steps=10, form="sqrt", keep=False),
            {
                "n": scalars(0, 2.5, 1e300),
                "m": scalars(0),
                "steps": scalars(-1, 2.5),
                "form": {"none": None, "num": 3},
                "keep": FLAG_BAD,
            },
            {},
        ),
        (
            "estimate_pass",
            conditioning.estimate_pass,
            dict(Ns=[2, 3], work=30, speed=1.0),
            {
                "Ns": {
                    "none": None,
                    "num": 3,
                    "str": "2:3",
                    "str_inside": [2, "3"],
                    "bool_inside": [True],
                    "empty": [],
                },
                "work": scalars(0, 2.5),
                "speed": scalars(0.0, skip=("none",)),
            },
            {},
        ),
        (
            "horizon_note",
            budget.horizon_note,
            dict(hours=1.0, h=20.0, steps=180),
            {"hours": scalars(0.0), "h": scalars(0.0), "steps": scalars(0, 2.5)},
            {},
        ),
        # simulation
        (
            "markov_sensor_errors",
            simulation.markov_sensor_errors,
            dict(exp=e, T=100.0, dt=10.0),
            {
                "exp": {"none": None, "str": "paper"},
                "T": scalars(0.0, 1e300),
                "dt": scalars(0.0, -1.0),
                "seed": scalars(-1, 2.5),
            },
            {"T": ("T",)},
        ),
        (
            "linear_state",
            simulation.linear_state,
            dict(dq0=(0, 0, 0)),
            {"exp": {"str": "paper", "num": 3}, "dq0": {"short": (0, 0), "str_inside": ("0", 0, 0), "none": None}},
            {},
        ),
        (
            "flow_jacobian",
            simulation.flow_jacobian,
            dict(exp=e, tau=10.0),
            {"exp": {"none": None, "str": "paper"}, "tau": scalars(0.0, 1e9), "rel_step": scalars(0.0, 2.0)},
            {},
        ),
        (
            "convergence_study",
            simulation.convergence_study,
            dict(exp=e, variant="derived", eps=(1.0, 0.3), T=200.0),
            {
                "exp": {"none": None},
                "eps": SEQ_BAD | {"one": (1.0,), "same": (1.0, 1.0), "zero": (1.0, 0.0)},
                "errors": {"str": "x", "num": 3},
            },
            {},
        ),
        # kalman
        (
            "arb_run",
            kalman.arb_run,
            dict(schedule=dm, P0=P0, steps=1, form="mp30"),
            {
                "schedule": {"none": None, "str": "dm"},
                "P0": array_bad((18, 18)),
                "steps": scalars(0, 2.5),
                "form": {"unknown": "mp5", "num": 3},
                "on_failure": {"unknown": "ignore"},
            },
            {},
        ),
        (
            "marks_from_runs",
            kalman.marks_from_runs,
            dict(names=("a", "b"), sigma=[1.0, 1.0], sigma_scaled=[2.0, 2.0]),
            {
                "names": {"str": "ab", "none": None, "bad": ("a", 3)},
                "sigma": {"short": [1.0], "str_inside": ["1", 1.0], "none": None},
                "scale": scalars(0.5),
                "threshold": scalars(0.0, 100.0),
            },
            {"scale": ("scale",), "threshold": ("threshold",)},
        ),
        (
            "prior_limits",
            kalman.prior_limits,
            dict(model=dm, P0=P0, steps=2),
            {"P0": array_bad((18, 18)), "scale": scalars(1.0), "threshold": scalars(0.0, 100.0), "steps": scalars(0)},
            {},
        ),
        (
            "parse_form",
            kalman.parse_form,
            dict(form="sqrt"),
            {"form": {"none": None, "num": 3, "unknown": "x"}, "float64_only": FLAG_BAD},
            {},
        ),
        # observability
        (
            "krylov_operator",
            observability.krylov_operator,
            dict(F=cm.F, H=cm.H, tau=1000.0),
            {
                "F": array_bad((18, 18)),
                "H": {"none": None, "str": "H", "cols": np.ones((6, 17))},
                "tau": scalars(0.0, -1.0),
            },
            {"H": ("H",)},
        ),
        # realins
        (
            "AidConfig",
            realins.AidConfig,
            dict(label="a"),
            {
                "label": {"none": None, "num": 3},
                "rotation": {"num": 3, "bad": "z45:1h"},
                "aids": {"num": 3, "bad": ["sextant:1arcsec"]},
            },
            {},
        ),
        (
            "run_config",
            realins.run_config,
            dict(exp=e, variant="derived-gradient", config=cfg, hours=0.1),
            {
                "exp": {"none": None, "str": "paper"},
                "config": {"none": None, "str": "GNSS only"},
                "hours": scalars(0.0, 1e300),
                "form": {"unknown": "x"},
                "keep": FLAG_BAD,
                "prior": {"str": "p"},
            },
            {},
        ),
        (
            "g_sigma_hv",
            realins.g_sigma_hv,
            dict(exp=e, variant="derived-gradient", cfg=cfg, hours=0.1),
            {"cfg": {"none": None, "str": "a"}, "hours": scalars(0.0, 1e300)},
            {},
        ),
        (
            "design_sweep",
            realins.design_sweep,
            dict(exp=e, sigmas_arcsec=(1.0,), rotations=(None,), hours=0.1),
            {
                "exp": {"str": "paper", "num": 3},
                "sigmas_arcsec": SEQ_BAD | {"neg": [-1.0], "huge": [1e9]},
                "rotations": {"none": None, "num": 3, "str": "z180:30min", "bad": ["z45:1h"], "empty": []},
                "hours": scalars(0.0),
            },
            {},
        ),
        (
            "dwell_sweep",
            realins.dwell_sweep,
            dict(exp=e, dwells_min=(30.0,), hours=0.1),
            {
                "dwells_min": SEQ_BAD | {"zero": [0.0]},
                "kind": {"unknown": "z45", "none": None, "num": 3},
                "aids": {"num": 3, "bad": ["sextant:1arcsec"]},
                "hours": scalars(0.0),
            },
            {},
        ),
        (
            "design_grid",
            realins.design_grid,
            dict(sigmas_arcsec=(1.0,), dwells_min=(30.0,), hours=0.1, exp=e),
            {
                "sigmas_arcsec": SEQ_BAD,
                "dwells_min": SEQ_BAD,
                "kind": {"unknown": "z45", "none": None},
                "hours": scalars(0.0),
            },
            {},
        ),
        (
            "pair_study",
            realins.pair_study,
            dict(exp=e, configs=(realins.AidConfig("a"),), hours=0.1),
            {
                "exp": {"str": "paper"},
                "first": {"unknown": "zz9", "none": None, "num": 3},
                "second": {"unknown": "zz9", "none": None},
                "scale": scalars(0.0, skip=("none",)),
                "configs": {"none": None, "str": "a", "empty": (), "bad": ("a",)},
                "hours": scalars(0.0),
            },
            {"configs": ("configs",)},
        ),
        (
            "aided_truth",
            realins.aided_truth,
            dict(exp=e, variant="derived-gradient", gravity="computed", config=cfg, hours=0.1),
            {
                "exp": {"none": None},
                "gravity": {"unknown": "newton", "none": None},
                "config": {"none": None, "str": "a"},
                "hours": scalars(0.0),
                "seed": scalars(-1, 2.5),
                "prior": {"str": "p"},
            },
            {},
        ),
        (
            "inu_comparison",
            realins.inu_comparison,
            dict(hours=0.05, variants=("derived",), cases=("tilt",)),
            {
                "hours": scalars(0.0, 1e300),
                "latitude": scalars(91.0),
                "dt": scalars(0.0, 1e9),
                "every": scalars(0, 2.5),
                "variants": {"str": "derived", "none": None, "unknown": ["zz"], "empty": []},
                "cases": {"str": "tilt", "none": None, "unknown": ["zz"]},
                "height_aided": FLAG_BAD,
            },
            {},
        ),
        (
            "inu_simulator_divergence",
            realins.inu_simulator_divergence,
            dict(hours=0.05, cases=("tilt",), fields=("central",)),
            {
                "hours": scalars(0.0, 1e300),
                "latitude": scalars(91.0),
                "dt": scalars(0.0),
                "every": scalars(0),
                "cases": {"str": "tilt", "unknown": ["zz"]},
                "fields": {"str": "central", "unknown": ["zz"], "none": None},
                "tol": scalars(0.0, 2.0),
            },
            {},
        ),
        ("matched_experiment", realins.matched_experiment, dict(latitude=45.0), {"latitude": scalars(91.0)}, {}),
        (
            "longitude_null_vector",
            realins.longitude_null_vector,
            dict(exp=e, names=bias_names),
            {
                "exp": {"none": None},
                "names": {
                    "str": "dq1",
                    "none": None,
                    "num": 3,
                    "short": names3[:17],
                    "bad": (3,) + tuple(bias_names[1:]),
                },
            },
            {},
        ),
        (
            "tide_effect",
            realins.tide_effect,
            dict(exp=e, rotation=None, hours=0.1),
            {
                "exp": {"str": "paper"},
                "aids": {"num": 3, "bad": ["sextant:1arcsec"]},
                "rotation": {"bad": "z45:1h", "num": 3},
                "hours": scalars(0.0),
                "longitude": scalars(1e3),
                "start": {"str": "2020-01-01", "num": 3},
            },
            {},
        ),
        (
            "case_run",
            realins.case_run,
            dict(exp=e, key="baseline", attitude_sigma=1e-5, hours=0.1, marks=False),
            {
                "exp": {"none": None},
                "key": {"unknown": "zz", "none": None},
                "attitude_sigma": scalars(0.0, 2.0),
                "marks": FLAG_BAD,
            },
            {},
        ),
        # sweeps, naive references
        (
            "sweep",
            experiments.sweep,
            dict(experiments=[e], hours=0.1),
            {
                "experiments": {"none": None, "num": 3, "str": "paper", "bad": [e, "paper"]},
                "hours": scalars(0.0),
                "prior": {"str": "p"},
                "form": {"unknown": "x"},
            },
            {},
        ),
        (
            "latitude_sweep",
            experiments.latitude_sweep,
            dict(latitudes=[45.0], base=e, hours=0.1),
            {"latitudes": SEQ_BAD | {"out": [91.0]}, "base": {"str": "paper", "num": 3}},
            {},
        ),
        (
            "grade_sweep",
            experiments.grade_sweep,
            dict(grades={"a": {"sig_v": 5e-9}}, base=e, hours=0.1),
            {"grades": {"str": "paper", "num": 3, "list": ["paper"], "empty": {}}, "base": {"str": "paper"}},
            {},
        ),
        (
            "direct_svd_lg_mu",
            naive.direct_svd_lg_mu,
            dict(exp=e, N=2, h=100.0, dps=20),
            {
                "exp": {"none": None},
                "N": scalars(1, 2.5, 10**6),
                "h": scalars(0.0, 1e9),
                "dps": scalars(3),
                "normalised": FLAG_BAD,
            },
            {},
        ),
        (
            "mpmath_joseph_filter",
            naive.mpmath_joseph_filter,
            dict(exp=e, steps=1, dps=20),
            {"exp": {"none": None}, "steps": scalars(0, 2.5, 10**9), "dps": scalars(3), "prior": {"str": "p"}},
            {},
        ),
        # imu errors, gravity
        (
            "draw_truth",
            imu_errors.draw_truth,
            dict(imu=imu_errors.ImuErrors(accel_scale=1e-6), seed=0),
            {"imu": {"none": None, "str": "x"}, "seed": scalars(-1, 2.5, 2**63 - 1)},
            {},
        ),
        (
            "turn_between",
            imu_errors.turn_between,
            dict(M_prev=np.eye(3), M_next=np.eye(3)),
            {
                "M_prev": {
                    "none": None,
                    "str": "M",
                    "shape": np.eye(4),
                    "str_inside": [["1", 0, 0], [0, 1, 0], [0, 0, 1]],
                    "rotation": [[0.6, 0.8, 0], [-0.8, 0.6, 0], [0, 0, 1]],
                },
                "M_next": {"none": None, "bool_inside": [[True, 0, 0], [0, 1, 0], [0, 0, 1]]},
            },
            {},
        ),
        (
            "parse_imu",
            imu_errors.parse_imu,
            dict(),
            {
                "scale_factor": {"bad": "accel=x", "num": 3},
                "gnss_markov": {"bad": "1m", "num": 3},
                "gnss_velocity": {"str": "x", "bool": True, "neg": -1.0},
            },
            {},
        ),
        (
            "moon_sun_ecef",
            gravity.moon_sun_ecef,
            dict(days=[0.0, 1.0]),
            {
                "days": {
                    "none": None,
                    "str": "0",
                    "str_inside": [0.0, "1"],
                    "bool_inside": [True],
                    "nan_inside": [math.nan],
                    "2d": np.zeros((2, 2)),
                }
            },
            {},
        ),
        (
            "tide_acceleration",
            gravity.tide_acceleration,
            dict(latitude=45.0, longitude=0.0, days=[0.0]),
            {
                "latitude": scalars(91.0),
                "longitude": scalars(1e3),
                "days": {"str": "0", "none": None},
                "radius": scalars(0.0),
                "elastic": FLAG_BAD,
            },
            {},
        ),
        (
            "radial_displacement",
            gravity.radial_displacement,
            dict(latitude=45.0, longitude=0.0, days=[0.0]),
            {
                "latitude": scalars(91.0),
                "longitude": scalars(1e3),
                "days": {"str": "0", "none": None},
                "radius": scalars(0.0),
                "gravity": scalars(0.0),
            },
            {},
        ),
        (
            "tide_peaks",
            gravity.tide_peaks,
            dict(days=1.0, step_s=3600.0),
            {
                "days": scalars(0.0, 1e300),
                "latitude": scalars(91.0),
                "step_s": scalars(0.0),
                "start": {"str": "2020-01-01", "none": None},
            },
            {},
        ),
        (
            "times_utc",
            gravity.times_utc,
            dict(start=day0, hours=1.0, step_s=600.0),
            {"start": {"str": "2020-01-01", "none": None}, "hours": scalars(0.0, 1e300), "step_s": scalars(0.0)},
            {},
        ),
        # figures, explorers, gridmap
        ("caption", figures.caption, dict(exp=e), {"exp": {"none": None, "str": "paper"}}, {}),
        (
            "fig_sigmas",
            figures.fig_sigmas,
            dict(t=run.t, sigma=sig, names=dm.state_names, group="g"),
            {
                "t": {"none": None, "str": "t", "short": [0.0], "str_inside": ["0", 20.0, 40.0, 60.0]},
                "sigma": {"none": None, "shape": sig[:, :5], "str": "s", "bool": True},
                "names": {"str": "g1", "none": None, "bad": (1,) * 18},
                "group": {"unknown": "zz", "none": None},
                "exp": {"str": "paper"},
                "extra": {"str": "x", "shape": {"a": sig[:2]}},
            },
            {"extra": ("extra",)},
        ),
        (
            "fig_errors",
            figures.fig_errors,
            dict(t=run.t, err=sig, sigma=sig, names=dm.state_names, group="g"),
            {
                "t": {"none": None},
                "err": {"none": None, "shape": sig[:, :5], "str_inside": [["1"] * 18] * 4},
                "sigma": {"none": None, "shape": sig[:2]},
                "group": {"unknown": "zz"},
            },
            {},
        ),
        (
            "latitude_sweep_plot",
            figures.latitude_sweep_plot,
            dict(points_by_label={"p": pts}),
            {
                "points_by_label": {
                    "none": None,
                    "num": 3,
                    "empty": {},
                    "list": [pts],
                    "bad": {"p": [1.0]},
                    "empty_inside": {"p": []},
                    "many": {k: pts for k in "abcde"},
                },
                "names": {"unknown": ("zz",)},
                "unit": {"unknown": "furlong", "none": None},
            },
            {"names": ("names",)},
        ),
        (
            "error_budget_plot",
            figures.error_budget_plot,
            dict(cases={"all": [1e-6, 1e-6, 2e-6]}),
            {
                "cases": {
                    "none": None,
                    "num": 3,
                    "empty": {},
                    "shape": {"a": [1e-6]},
                    "str_inside": {"a": ["1", 1, 1]},
                    "nan_inside": {"a": [math.nan, 1e-6, 1e-6]},
                }
            },
            {"cases": ("cases",)},
        ),
        (
            "singular_value_vs_latitude",
            figures.singular_value_vs_latitude,
            dict(lats=[0.0, 45.0], svals=np.ones((2, 3)), variant="paper", dims=3),
            {
                "lats": SEQ_BAD | {"out": [0.0, 91.0]},
                "svals": {"none": None, "str": "s", "shape": np.ones((3, 3)), "str_inside": [["1", 1.0], [1.0, 1.0]]},
                "variant": {"none": None, "num": 3},
                "dims": scalars(4, skip=("none",)),
            },
            {},
        ),
        (
            "kalman_point",
            explorers.kalman_point,
            dict(latitude=45.0, grade="paper", variant="paper", hours=0.05),
            {"grade": {"unknown": "zz", "none": None, "num": 3}, "latitude": scalars(91.0), "hours": scalars(0.0)},
            {},
        ),
        (
            "log_indices",
            explorers.log_indices,
            dict(n=100, count=10),
            {"n": scalars(1, 2.5, 1e300), "count": scalars(0, 2.5), "first": scalars(0, 2.5)},
            {},
        ),
        (
            "f32",
            explorers.f32,
            dict(a=[1.0, 2.0]),
            {"a": {"none": None, "str": "a", "str_inside": ["1", 2.0], "bool_inside": [True], "complex_inside": [1j]}},
            {},
        ),
        (
            "Control",
            explorers.Control,
            dict(name="x", label="X", values=(1.0, 2.0)),
            {
                "name": {"none": None, "num": 3, "empty": ""},
                "values": {
                    "none": None,
                    "num": 3.0,
                    "set": {1.0},
                    "complex_inside": (1j,),
                    "nan_inside": (math.nan,),
                    "empty": (),
                },
            },
            {},
        ),
        (
            "grid_map",
            gridmap.grid_map,
            dict(fn=dict, points=[{"x": 1}], executor="serial"),
            {
                "fn": {"none": None, "str": "dict"},
                "points": {"none": None, "num": 3, "str": "x", "bad": [1]},
                "executor": {"unknown": "threads", "num": 3},
            },
            {},
        ),
    ]


CASES = cases()
PICKS = [(i, p, k) for i, c in enumerate(CASES) for p, kinds in c[3].items() for k in kinds]


@pytest.mark.parametrize("i", range(len(CASES)), ids=[c[0] for c in CASES])
def test_the_good_call_succeeds(i):
    label, f, good, _, _ = CASES[i]
    f(**good)  # the baseline the property perturbs: one argument at a time


@settings(
    derandomize=True, max_examples=200, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(st.sampled_from(PICKS))
def test_every_bad_argument_is_a_value_error_naming_it(pick):
    check_pick(pick)


@pytest.mark.parametrize("pick", PICKS, ids=[f"{CASES[i][0]}-{p}-{k}" for i, p, k in PICKS])
def test_each_pick_once(pick):
    """The sampled property above, made exhaustive: each (callable, parameter, wrong value) once."""
    check_pick(pick)


def check_pick(pick):
    i, param, kind = pick
    label, f, good, bad, names = CASES[i]
    kw = dict(good, **{param: bad[param][kind]})
    with pytest.raises(ValueError) as exc:
        f(**kw)
    msg = str(exc.value)
    assert any(n in msg for n in names.get(param, (param,))), f"{label}({param}={kind}): {msg}"
    assert "\n" not in msg.strip() and "Traceback" not in msg


@settings(derandomize=True, max_examples=300, deadline=None, database=None)
@given(st.data())
def test_out_of_range_physical_parameters_name_themselves(data):
    """Any float outside USAGE.md's range of a physical parameter (validation.RANGES), or a
    non-finite one, is refused naming it; the range is USAGE.md's table, not the code's."""
    from gravalign.validation import RANGES

    name = data.draw(st.sampled_from(sorted(k for k in RANGES if k != "gm")))
    lo, hi = RANGES[name]
    x = data.draw(
        st.one_of(
            st.floats(max_value=lo, exclude_max=True, allow_nan=False, allow_infinity=False),
            st.floats(min_value=hi, exclude_min=True, allow_nan=False, allow_infinity=False),
            st.sampled_from([math.nan, math.inf, -math.inf]),
        )
    )
    with pytest.raises(ValueError) as exc:
        ga.Experiment.paper(**{name: x})
    assert name in str(exc.value)


def test_experiment_takes_and_shows_the_site_and_sensor_fields():
    """Experiment(latitude=...) as a user writes it; exp.latitude read back; a misspelt name refused."""
    import gravalign as ga

    e = ga.Experiment(latitude=30.0, sig_f=2e-6, sigma_q=0.2, h=60.0)
    assert (e.latitude, e.sig_f, e.sigma_q, e.h) == (30.0, (2e-6,) * 3, (0.2,) * 3, 60.0)
    assert e == ga.Experiment.paper(latitude=30.0, sig_f=2e-6, sigma_q=0.2, h=60.0)
    assert ga.Experiment() == ga.Experiment.paper() and ga.Experiment().radius == ga.units.EARTH_RADIUS
    with pytest.raises(ValueError, match="lattitude"):
        ga.Experiment(lattitude=30.0)
    with pytest.raises(ValueError, match="latitude"):
        ga.Experiment(latitude=95.0)
    with pytest.raises(AttributeError, match="nonsense"):
        e.nonsense  # noqa: B018


def test_a_missing_optional_package_names_its_extra(monkeypatch):
    import sys

    from gravalign.lessons.practice import write_practice

    monkeypatch.setitem(sys.modules, "jupytext", None)  # import jupytext now raises ModuleNotFoundError
    with pytest.raises(ImportError, match=r"pip install 'gravalign\[book\]'"):
        write_practice("/nonexistent-never-written", None)
