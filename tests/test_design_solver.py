"""The design solver (issue #16): its root against an independent bisection, the +-1 % checks,
the out-of-reach floor, bad input."""

import math

import pytest

import gravalign as ga
from gravalign.cli import main
from gravalign.realins import AidConfig, run_config, solve_attitude_sigma
from gravalign.units import ARCSEC

EXP = ga.Experiment.paper(h=60.0)  # a coarser step keeps the test short; the solver is step-agnostic
HOURS = 6.0
ROT = "z180x180:30min"
TARGET = 2e-6


def max_sigma_g(s):
    run = run_config(EXP, "derived-gradient", AidConfig("", ROT, (f"attitude:{s!r}rad",)), HOURS)[2]
    names = list(run.state_names)
    return max(run.sigma[-1, names.index(n)] for n in ("g1", "g2", "g3"))


@pytest.fixture(scope="module")
def solution():
    return solve_attitude_sigma(EXP, rotation=ROT, hours=HOURS, target=TARGET)


def test_root_agrees_with_an_independent_bisection(solution):
    # plain bisection on sigma (geometric midpoint), from a bracket checked here, to 0.05 %
    lo, hi = 1e-3 * ARCSEC, 1e3 * ARCSEC
    assert max_sigma_g(lo) < TARGET < max_sigma_g(hi)
    while hi / lo > 1.0005:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if max_sigma_g(mid) <= TARGET else (lo, mid)
    assert solution.reachable
    assert solution.attitude_sigma == pytest.approx(math.sqrt(lo * hi), rel=2e-3)


def test_root_checked_inside_and_outside(solution):
    assert solution.inside.attitude_sigma == pytest.approx(0.99 * solution.attitude_sigma)
    assert solution.outside.attitude_sigma == pytest.approx(1.01 * solution.attitude_sigma)
    assert solution.inside.meets and not solution.outside.meets
    assert max(solution.inside.sigma_g) <= TARGET < max(solution.outside.sigma_g)
    assert max(solution.sigma_g) <= TARGET
    assert solution.limiting == ("g1", "g2", "g3")[max(range(3), key=lambda i: solution.sigma_g[i])]
    d = solution.as_dict()
    assert d["attitude_sigma_arcsec"] == pytest.approx(solution.attitude_sigma / ARCSEC)
    assert d["inside"]["meets"] is True and d["outside"]["meets"] is False


def test_out_of_reach_names_the_floor_and_its_source():
    # a fixed IMU cannot tell g3 from f3 (both enter dp3' with coefficient 1): a target far below
    # the accelerometer sigma 1e-6 m/s^2 is out of reach, and the source is the accelerometer
    sol = solve_attitude_sigma(EXP, rotation=None, hours=2.0, target=1e-8)
    assert not sol.reachable and sol.attitude_sigma is None
    assert sol.floor.attitude_sigma == 1e-12 and not sol.floor.meets
    assert max(sol.floor.sigma_g) > 1e-8
    assert sol.limiting == "g3" and sol.limiting_source == "accelerometer"
    # the attribution, checked by a run built by hand with sigma^f 1000x smaller
    exp = EXP.replace(sig_f=1e-9)
    run = run_config(exp, "derived-gradient", AidConfig("", None, ("attitude:1e-12rad",)), 2.0)[2]
    g3 = run.sigma[-1, list(run.state_names).index("g3")]
    assert sol.removal_share["accelerometer"] == pytest.approx(1 - g3**2 / sol.floor.sigma_g[2] ** 2, abs=1e-9)
    assert sol.removal_share["accelerometer"] > 0.99


@pytest.mark.parametrize(
    "kw,needle",
    [
        (dict(target=0.0), "target must lie in"),
        (dict(target=-1.0), "target must lie in"),
        (dict(hours=0.0), "hours must be > 0"),
        (dict(rtol=0.5), "rtol must lie in"),
        (dict(rotation="z45:3min"), "rotation must be a rotation"),
        (dict(aids=("foo",)), "aid must be"),
        (dict(errors={"warp": 1}), "errors: an option is not known"),
        (dict(margin=-0.1), "margin must lie in"),
        (dict(margin="10%"), "margin must"),
        (dict(headroom="yes"), "headroom must"),
    ],
)
def test_bad_input_is_a_value_error(kw, needle):
    args = dict(rotation=ROT, hours=0.5, target=TARGET)
    args.update(kw)
    with pytest.raises(ValueError, match=needle):
        solve_attitude_sigma(EXP, **args)


@pytest.mark.parametrize("argv", [("--target", "0"), ("--hours", "-1"), ("--h", "0"), ("--aid", "azimuth:x")])
def test_cli_bad_input_exits_2(capsys, argv):
    rc = main(["design", "--variant", "derived-gradient", "--hours", "1", *argv, "--json"])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ") and "Traceback" not in err


def test_cli_design_json_matches_the_library(capsys, solution):
    import json

    rc = main(
        [
            "design",
            "--variant",
            "derived-gradient",
            "--rotation",
            ROT,
            "--hours",
            str(HOURS),
            "--h",
            "60",
            "--target",
            str(TARGET),
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["reachable"] is True
    assert out["attitude_sigma_arcsec"] == pytest.approx(solution.attitude_sigma / ARCSEC, rel=1e-12)
    assert out["inside"]["meets"] is True and out["outside"]["meets"] is False
    assert out["setup"]["rotation"] == solution.setup["rotation"]
