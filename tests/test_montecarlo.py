"""The nonlinear Monte Carlo of a design (#32): the closed loop, the statistics, the engines."""

import numpy as np
import pytest

import gravalign as ga
from gravalign.case import Case
from gravalign.imu_errors import ImuErrors
from gravalign.realins import monte_carlo_point, summarise
from gravalign.report import confirm_design
from gravalign.units import DEG_PER_RTH

EXP = ga.Experiment.paper(h=60.0)
FINE = ga.Prior(beta=1e-4)  # after a coarse alignment: 20 arcsec
CASE = Case(exp=EXP, rotation="z180x180:30min", aids=("attitude:1.4arcsec:mount=5arcsec",), hours=4.0, prior=FINE)


def test_default_rk4_step_and_a_quarter_of_it_agree_to_a_few_hundredths_of_sigma():
    a = monte_carlo_point(CASE, 7)  # dt = 20 s (h = 60 s)
    b = monte_carlo_point(CASE, 7, dt=5.0)
    for n in ("g1", "g2", "g3"):
        assert abs(a[f"error_{n}"] - b[f"error_{n}"]) < 0.03 * a[f"sigma_{n}"]


def test_every_error_source_reaches_the_truth_and_the_filter_stays_consistent():
    """NEES of g over 40 seeds inside its 99 % interval with scale factors, ARW, correlated GNSS and
    GNSS velocity noise on top of the reference's mount: the truth realises what the filter models."""
    imu = ImuErrors(gyro_scale=2e-7, accel_scale=2e-8, arw=2e-4 * DEG_PER_RTH, gnss_sigma=0.05, gnss_velocity=1e-3)
    mc = confirm_design(CASE.replace(imu=imu), seeds=40)
    lo, hi = mc.nees_interval
    assert all(lo <= x <= hi for x in mc.nees), mc.nees
    assert mc.confirmed and mc.verdict() == "confirmed"


def test_a_one_milliradian_start_is_caught_the_linear_claim_fails_on_g3():
    """With the library's default prior (beta 1 mrad) the tilt's second-order term G beta^2 / 2
    (~5e-6 m/s^2) reaches the vertical before the first reset: g3's actual error exceeds its claim."""
    mc = confirm_design(CASE.replace(prior=ga.Prior()), seeds=24)
    assert mc.exceeds[2] and not mc.confirmed and "g3" in mc.verdict()
    assert mc.nees[2] > 3 * mc.nees_interval[1]


def test_serial_and_process_pool_give_the_same_numbers():
    a = confirm_design(CASE, seeds=4)
    b = confirm_design(CASE, seeds=4, executor="processes")
    assert np.array_equal(a.errors, b.errors) and a.as_dict() == b.as_dict()


def test_statistics_against_their_definitions():
    rng = np.random.default_rng(3)
    e = rng.standard_normal((200, 3)) * np.array([1.0, 2.0, 0.5])
    mc = summarise(range(200), e, (1.0, 1.0, 1.0), 24.0)
    assert mc.rms == pytest.approx(tuple(np.sqrt(np.mean(e**2, axis=0))), rel=1e-12)
    assert mc.exceeds == (False, True, False)  # sigma 2 against a claim of 1: caught
    assert mc.rms_interval[1][0] > 1.0 and mc.rms_interval[0][0] < 1.0 < mc.rms_interval[0][1]
    e[5, 1] = np.nan
    assert "fewer" not in mc.verdict()


@pytest.mark.parametrize(
    "case,needle",
    [
        (Case(exp=EXP, variant="paper", hours=1.0), "variant"),
        (Case(exp=EXP.replace(dims=2), hours=1.0), "dims"),
    ],
)
def test_what_has_no_monte_carlo_is_refused_by_name(case, needle):
    with pytest.raises(ValueError, match=needle):
        monte_carlo_point(case, 1)


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True])
def test_bad_seeds_are_refused(seed):
    with pytest.raises(ValueError, match="seed"):
        monte_carlo_point(CASE, seed)
