"""Every public callable answers a bad input with a ValueError naming the parameter (issue #18).

A property test: Hypothesis (deterministic, ``derandomize=True``) picks a public callable of the
top-level package or of a main module, one of its parameters and a wrong value for it -- a wrong
type (str, bool, complex, None), a non-finite number (nan, inf), a value out of range, a wrong
shape, or a bad element inside an array or a sequence -- replaces that one argument of a call
that is known to succeed, and asserts a ValueError whose message names the parameter.  The
expected outcome comes from the README's rules, not from the code under test.
"""
import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gravalign as ga
from gravalign import aids, budget, conditioning, observability, rotation, simulation, sweeps
from gravalign.kalman import _montecarlo as montecarlo
from gravalign.observability import _gramian as gramian


@functools.lru_cache(maxsize=None)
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
    return {"str": "P", "bool": True, "none": None, "bool_array": good.astype(bool), "complex_array": good + 1j,
            "nan_array": good * np.nan, "bool_inside": inside_bool, "str_inside": inside_str.tolist(),
            "shape": np.ones(tuple(s + 1 for s in shape)), "ragged": [[1.0, 2.0], [3.0]]}


def scalars(*extra, skip=()):
    out = {k: v for k, v in SCALAR_BAD.items() if k not in skip}
    out.update({f"value{i}": v for i, v in enumerate(extra)})
    return out


def cases():
    """(label, callable, good keyword arguments, {parameter: {kind: bad value}}, {parameter: names in the message})."""
    e, dm, P0, run = base()
    J = np.zeros((4, 6))
    return [
        ("Experiment.paper", ga.Experiment.paper, dict(latitude=45.0),
         {"latitude": scalars(91.0, -1e300), "h": scalars(0.0, -1.0, 1e9), "sigma_q": scalars(-1.0, 1e9),
          "earth_rate": scalars(0.0, 1.0), "radius": scalars(1.0, 1e300), "dims": scalars(4, 2.5),
          "variant": scalars(skip=("str",)) | {"unknown": "no-such-variant"}}, {}),
        ("Prior", ga.Prior, dict(dq=1.0),
         {k: scalars(-1.0, 1e300) for k in ("dq", "dp", "beta", "g")}, {}),
        ("Prior.covariance", lambda exp, names: ga.Prior().covariance(exp, names), dict(exp=e, names=dm.state_names),
         {"exp": {"none": None, "str": "paper", "num": 3}, "names": {"none": None, "num": 3, "str": "dq1",
                                                                       "bad": ("dq1", 7), "set": {"dq1"}}}, {}),
        ("discrete_model", ga.discrete_model, dict(exp=e), {"exp": {"none": None, "str": "paper", "num": 1.0}}, {}),
        ("covariance_run", ga.kalman.covariance_run, dict(model=dm, P0=P0, steps=3),
         {"model": {"none": None, "str": "dm", "num": 1.0},
          "P0": array_bad((18, 18)) | {"indefinite": -np.eye(18)},
          "steps": scalars(0, 2.5, -3), "form": scalars(skip=("str",)) | {"unknown": "cholesky", "mp": "mp5"},
          "keep": {"str": "yes", "num": 1, "none": None}, "health": {"str": "no", "num": 0},
          "on_failure": {"unknown": "ignore", "none": None}, "progress": {"str": "bar", "num": 3}},
         {"model": ("model",)}),
        ("filter_data", ga.kalman.filter_data, dict(model=dm, run=run, J=J),
         {"model": {"none": None, "str": "dm", "2d": ga.discrete_model(ga.Experiment.paper(dims=2))},
          "run": {"none": None, "str": "run", "num": 1}, "J": array_bad((4, 6))},
         {"model": ("model", "run")}),
        ("rts_smoother", ga.kalman.rts_smoother, dict(model=dm, run=run),
         {"model": {"none": None, "str": "dm"}, "run": {"none": None, "str": "run", "num": 1}}, {}),
        ("monte_carlo", ga.kalman.monte_carlo, dict(model=dm, P0=P0, steps=3, runs=2, seed=0),
         {"P0": array_bad((18, 18)), "steps": scalars(0, 2.5), "runs": scalars(0, 1.5),
          "seed": scalars(-1, 2 ** 64, 1.5), "form": {"unknown": "x", "none": None}}, {}),
        ("simulate_linear", montecarlo.simulate_linear, dict(model=dm, P0=P0, steps=3, runs=1, seed=0),
         {"P0": array_bad((18, 18)), "steps": scalars(0, 2.5), "runs": scalars(0), "seed": scalars(-1)}, {}),
        ("ModelSchedule", ga.ModelSchedule, dict(models=(dm,), counts=(3,)),
         {"counts": {"str_inside": ("3",), "bool_inside": (True,), "complex_inside": (1 + 0j,), "zero": (0,),
                     "frac": (1.5,), "one": 3, "str": "3", "none": None, "nan": (math.nan,)},
          "models": {"none": None, "str": "dm", "bad": ("dm",)}}, {"counts": ("counts",), "models": ("models", "model")}),
        ("state_names", ga.state_names, dict(dims=3), {"dims": scalars(4, 0)}, {}),
        ("Precision", ga.Precision, dict(dps=50), {"dps": scalars(skip=("none",)) | {"small": 3, "big": 10 ** 6}}, {}),
        ("deg_per_hour", ga.units.deg_per_hour, dict(x=1.0), {"x": scalars()}, {}),
        ("mgal", ga.units.mgal, dict(x=1.0), {"x": scalars()}, {}),
        ("micro_g", ga.units.micro_g, dict(x=1.0), {"x": scalars()}, {}),
        ("state_index", ga.state_index, dict(name="g1", dims=3),
         {"name": {"none": None, "num": 3, "unknown": "zz9"}, "dims": scalars(5)}, {}),
        ("condition_curve", conditioning.condition_curve, dict(exp=e, N=[2, 3]),
         {"N": {"none": None, "bool": True, "small": 1, "huge": 10 ** 7, "str_inside": ["2"], "bool_inside": [True, 3],
                "complex": 2 + 0j, "nan": math.nan}, "h": scalars(0.0, 1e9), "dps": scalars(5, 10 ** 6, 50.5),
          "exp": {"none": None, "str": "paper"}}, {}),
        ("float64_condition", conditioning.float64_condition, dict(exp=e, Ns=[3]),
         {"Ns": {"none": None, "str": "3", "bool_inside": [True], "neg": [-1], "huge": [10 ** 7]},
          "h": scalars(0.0)}, {}),
        ("mu_enclosure", conditioning.mu_enclosure, dict(exp=e, N=3, dps=30),
         {"N": scalars(1, 10 ** 6), "dps": scalars(3), "h": scalars(-1.0)}, {}),
        ("observability", observability.observability, dict(exp=e, dps=30),
         {"dps": scalars(5, 10 ** 5), "tau": scalars(skip=("none",)) | {"neg": -1.0, "huge": 1e12},
          "exp": {"none": None}}, {}),
        ("gramian_observability", gramian.gramian_observability, dict(exp=e, rotation="z180:1h", dps=30),
         {"periods": scalars(0, 10 ** 9, 1.5), "dps": scalars(3), "rotation": {"num": 3, "bad": "z45:1h"},
          "aids": {"num": 3, "bad": ["sextant:1arcsec"]}}, {"aids": ("aid",)}),
        ("check_aids", aids.check_aids, dict(aids=["attitude:1arcsec"]),
         {"aids": {"num": 3, "letters": "a", "bad": ["attitude:-1arcsec"], "twice": ["azimuth:1arcsec", "azimuth:2arcsec"],
                   "bool": True}}, {"aids": ("aid",)}),
        ("parse_rotation", rotation.parse_rotation, dict(spec="z90:30min"),
         {"spec": {"num": 3, "bool": True, "bad": "z90:-1s", "kind": "y90:1h", "huge": "z90:1e300s"}},
         {"spec": ("rotation", "spec")}),
        ("model_schedule", rotation.model_schedule, dict(exp=e, rotation="z90:20s"),
         {"rotation": {"num": 3, "fraction": "z90:30s"}, "exp": {"none": None}},
         {"rotation": ("rotation",)}),
        ("simulate", simulation.simulate, dict(exp=e, T=40.0),
         {"T": scalars(-1.0, 1e300), "g": {"str": "g", "short": (1.0, 2.0), "bool_inside": (True, 0, 0),
                                             "complex_inside": (1j, 0, 0), "nan_inside": (math.nan, 0, 0)},
          "seed": scalars(-1), "gravity": {"unknown": "newton", "none": None}}, {}),
        ("sigma_at_horizon", sweeps.sigma_at_horizon, dict(exp=e, hours=0.1),
         {"hours": scalars(0.0, -1.0, 1e300), "prior": {"str": "p", "num": 3}, "form": {"unknown": "x"}}, {}),
        ("run_experiment", ga.experiments.run_experiment, dict(hours=0.1),
         {"hours": scalars(0.0, 1e300), "seed": scalars(-1, 1.5), "truth": {"unknown": "x"},
          "exp": {"str": "paper", "num": 1}}, {}),
        ("steps_for_hours", budget.steps_for_hours, dict(hours=1.0, h=20.0),
         {"hours": scalars(0.0, -1.0, 1e-15), "h": scalars(0.0)}, {}),
    ]


CASES = cases()
PICKS = [(i, p, k) for i, c in enumerate(CASES) for p, kinds in c[3].items() for k in kinds]


@pytest.mark.parametrize("i", range(len(CASES)), ids=[c[0] for c in CASES])
def test_the_good_call_succeeds(i):
    label, f, good, _, _ = CASES[i]
    f(**good)          # the baseline the property perturbs: one argument at a time


@settings(derandomize=True, max_examples=200, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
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
    """Any float outside the README's range of a physical parameter (validation.RANGES), or a
    non-finite one, is refused naming it; the range is the README's table, not the code's."""
    from gravalign.validation import RANGES
    name = data.draw(st.sampled_from(sorted(k for k in RANGES if k != "gm")))
    lo, hi = RANGES[name]
    x = data.draw(st.one_of(st.floats(max_value=lo, exclude_max=True, allow_nan=False, allow_infinity=False),
                            st.floats(min_value=hi, exclude_min=True, allow_nan=False, allow_infinity=False),
                            st.sampled_from([math.nan, math.inf, -math.inf])))
    with pytest.raises(ValueError) as exc:
        ga.Experiment.paper(**{name: x})
    assert name in str(exc.value)
