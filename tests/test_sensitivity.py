"""The sensitivity of the recommended design (issue #16): each bar against a direct run_config call
built independently (aid specs as strings, ImuErrors from the CLI grammar), the baseline against
the design solver's check value, the accelerometer scale factor against its exact floor; the
error options reaching the design solver and the CLI."""

import json

import numpy as np
import pytest

import gravalign as ga
from gravalign.cli import main
from gravalign.imu_errors import ImuErrors, parse_imu
from gravalign.realins import AidConfig, run_config, sensitivity, solve_attitude_sigma
from gravalign.units import ARCSEC, PPM

EXP = ga.Experiment.paper(h=60.0)  # a coarser step keeps the test short
HOURS = 6.0
ROT = "z180x180:30min"
TARGET = 2e-6


@pytest.fixture(scope="module")
def result():
    return sensitivity(EXP, rotation=ROT, hours=HOURS, target=TARGET, marks=False, tide=False)


def direct(s, aid_extra="", prior=None, imu=None, exp=EXP):
    run = run_config(
        exp, "derived-gradient", AidConfig("", ROT, (f"attitude:{s!r}rad{aid_extra}",)), HOURS, prior, imu=imu
    )[2]
    names = list(run.state_names)
    return np.array([run.sigma[-1, names.index(n)] for n in ("g1", "g2", "g3")])


def test_baseline_is_the_solver_check_value(result):
    sol = solve_attitude_sigma(EXP, rotation=ROT, hours=HOURS, target=TARGET)
    assert result.attitude_sigma == sol.attitude_sigma
    b = result.bar("baseline")
    assert b.sigma_h == pytest.approx(max(sol.sigma_g[:2]), rel=1e-12)
    assert b.sigma_v == pytest.approx(sol.sigma_g[2], rel=1e-12)
    assert max(b.sigma_h, b.sigma_v) <= TARGET


@pytest.mark.parametrize(
    "key,kw",
    [
        ("consistent", dict(prior=ga.Prior(init="consistent"))),
        ("dq0x10", dict(prior=ga.Prior.parse("dq=100"))),
        ("accel_sf", dict(imu=parse_imu("accel=1ppm"))),
        ("gyro_sf", dict(imu=parse_imu("gyro=1ppm"))),
        ("gyro_sf_nojump", dict(imu=parse_imu("gyro=1ppm", turn_jumps=False))),
        ("gyro_sf_turn", dict(imu=parse_imu("gyro=1ppm,turn=1ppm"))),
        ("mount", dict(aid_extra=":mount=5arcsec")),
        ("tie", dict(aid_extra=":tie=0.1arcsec")),
        ("arw", dict(imu=parse_imu(arw="0.001deg/rth"))),
        ("gnss_markov", dict(imu=parse_imu(gnss_markov="0.3m:30min"))),
        ("gnss_velocity", dict(imu=parse_imu(gnss_velocity=0.01))),
    ],
)
def test_each_bar_is_a_direct_run(result, key, kw):
    s = direct(result.attitude_sigma, **kw)
    b = result.bar(key)
    assert b.sigma_h == pytest.approx(max(s[:2]), rel=1e-10)
    assert b.sigma_v == pytest.approx(s[2], rel=1e-10)


def test_wgs84_bar_is_a_direct_run(result):
    from gravalign.gravity import normal_experiment

    exp = normal_experiment(45.0, h=60.0)
    s = direct(result.attitude_sigma, exp=exp)
    assert result.bar("wgs84").sigma_v == pytest.approx(s[2], rel=1e-10)


def test_accel_scale_factor_floor(result):
    # S_z F3 lies along the vertical in every orientation of z180x180 (F3 = G - w^2 R cos^2 phi, the
    # vertical specific force on the rotating sphere): no schedule separates it, sigma(g3) ~ F3 sigma(S_z)
    site = EXP.site
    F3 = site.gm / site.radius**2 - site.earth_rate**2 * site.radius * np.cos(np.radians(site.latitude)) ** 2
    assert result.bar("accel_sf").sigma_v == pytest.approx(F3 * 1 * PPM, rel=1e-3)
    assert result.bar("baseline").sigma_v < 0.1 * F3 * PPM


def test_errors_reach_the_solver_and_the_cli(capsys):
    # with a 1-ppm accelerometer scale factor the vertical is out of reach of 0.1 mGal (floor ~ 0.98 mGal)
    imu = ImuErrors(accel_scale=1 * PPM)
    sol = solve_attitude_sigma(EXP, rotation=ROT, hours=2.0, target=1e-6, errors={"imu": imu})
    assert not sol.reachable and sol.limiting == "g3" and sol.limiting_source == "accel_scale"
    rc = main(
        [
            "design",
            "--variant",
            "derived-gradient",
            "--rotation",
            ROT,
            "--hours",
            "2",
            "--h",
            "60",
            "--target",
            "1e-6",
            "--scale-factor",
            "accel=1ppm",
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["reachable"] is False and out["limiting_source"] == "accel_scale"
    assert out["sigma_g"][2] == pytest.approx(sol.sigma_g[2], rel=1e-12)


def test_cli_design_prior_option(capsys):
    rc = main(
        [
            "design",
            "--variant",
            "derived-gradient",
            "--rotation",
            ROT,
            "--hours",
            "1",
            "--h",
            "60",
            "--prior",
            "wrong",
            "--json",
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and "prior init must be one of" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "kw,needle",
    [(dict(imu="accel=1ppm"), "imu must be an ImuErrors"), (dict(prior="consistent"), "prior must be a Prior")],
)
def test_run_config_bad_input(kw, needle):
    with pytest.raises(ValueError, match=needle):
        run_config(EXP, "derived-gradient", AidConfig("x"), 0.1, **kw)


@pytest.mark.parametrize(
    "kw,needle", [(dict(hours=0.0), "hours must be > 0"), (dict(attitude_sigma=2.0), "attitude_sigma must lie in")]
)
def test_sensitivity_bad_input(kw, needle):
    with pytest.raises(ValueError, match=needle):
        sensitivity(EXP, **{"attitude_sigma": ARCSEC, **kw})


def test_prior_echo_scales_with_the_prior():
    # GNSS alone: sigma(g_h) is the echo G sigma0(dq) / R of the position prior (closed form, G = GM/R^2)
    # for a wide prior, and G sigma0(beta) of the attitude prior for an INS set at the GNSS fix
    from gravalign.realins import prior_echo

    site = EXP.site
    G = site.gm / site.radius**2
    e = prior_echo(EXP, dq0=(10.0, 100.0), beta0=(1e-5,))
    for d, s in zip(e.dq0, e.independent):
        assert s == pytest.approx(G * d / site.radius, rel=0.03)
    assert e.consistent[0] == pytest.approx(G * 1e-5, rel=0.03)
    assert "| consistent, σ0(β) | 1e-05 rad |" in e.markdown()
