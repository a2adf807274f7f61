"""The nonlinear simulator: exact fixed-base solution, integrator accuracy, linearisation checks."""

import math

import numpy as np
import pytest
import scipy.linalg

import gravalign as ga
from gravalign.simulation import (
    REFERENCE_ERRORS,
    VARIANT_OF_GRAVITY,
    convergence_study,
    flow_jacobian,
    markov_sensor_errors,
    simulate,
)

EXP = ga.Experiment.paper()


@pytest.mark.parametrize("form", ["error", "physical"])
def test_error_free_run_stays_on_the_fixed_base_solution(form):
    r = simulate(EXP, 86400.0, h=200.0, dt=10.0, gnss_noise=False, form=form)
    assert np.abs(r.J_clean).max() <= 1e-9
    assert np.abs(r.x).max() <= 1e-9


def test_physical_and_error_forms_agree():
    a = simulate(EXP, 7200.0, h=100.0, gnss_noise=False, **REFERENCE_ERRORS)
    b = simulate(EXP, 7200.0, h=100.0, gnss_noise=False, form="physical", **REFERENCE_ERRORS)
    scale = np.abs(a.J_clean).max(axis=0)
    # the physical form carries the rounding of |q| = 6.4e6 m and |G| = 9.8 m/s^2 (eps ~ 1e-16)
    assert np.all(np.abs(a.J_clean - b.J_clean).max(axis=0) <= 1e-9 * scale + 1e-9)


def test_rk4_is_fourth_order():
    kw = dict(T=7200.0, h=100.0, gnss_noise=False, gravity="computed", **REFERENCE_ERRORS)
    ref = simulate(EXP, dt=1.25, **kw).J_clean
    e1 = np.abs(simulate(EXP, dt=20.0, **kw).J_clean - ref).max()
    e2 = np.abs(simulate(EXP, dt=10.0, **kw).J_clean - ref).max()
    assert 12 < e1 / e2 < 20  # 2^4 = 16


@pytest.mark.parametrize("gravity", list(VARIANT_OF_GRAVITY))
def test_linearisation_error_is_quadratic(gravity):
    c = convergence_study(EXP, VARIANT_OF_GRAVITY[gravity], gravity)
    assert 1.8 <= c.slope <= 2.2


def test_printed_residuals_are_first_order_wrong():
    c = convergence_study(EXP, "paper", "true-position")
    assert 0.9 <= c.slope <= 1.1


@pytest.mark.parametrize("gravity", list(VARIANT_OF_GRAVITY))
def test_flow_and_residual_jacobians_match_the_linear_model(gravity):
    tau = 200.0
    A, Hn = flow_jacobian(EXP, tau, gravity=gravity)
    m = ga.continuous_model(EXP, variant=VARIANT_OF_GRAVITY[gravity])
    Phi = scipy.linalg.expm(m.F * tau)
    # central differences: truncation O(d^2) ~ 1e-6 relative, round-off |x| eps / d ~ 1e-10
    col = np.abs(Phi).max(axis=0)
    assert np.all(np.abs(A - Phi).max(axis=0) <= 1e-6 * col)
    hcol = np.maximum(np.abs(m.H).max(axis=0), 1.0)
    assert np.all(np.abs(Hn - m.H).max(axis=0) <= 1e-9 * hcol)


def test_gnss_noise_enters_as_derived():
    """J^p noise = -Omega eps^q, i.e. w x n for q_gnss = q + n."""
    r = simulate(EXP, 200.0, h=20.0, seed=5)
    n = -(r.J - r.J_clean)[:, :3]  # = +n
    w = ga.fixed_base_vectors(EXP)[0]
    np.testing.assert_allclose(-(r.J - r.J_clean)[:, 3:], np.cross(w, n), rtol=1e-12, atol=1e-20)
    assert np.std(n) == pytest.approx(0.1, rel=0.3)


def test_filter_accepts_simulator_output_unchanged():
    exp = ga.Experiment.paper(variant="derived")
    prior = ga.Prior(dq=3.0, dp=0.01, beta=1e-5, g=1e-4)
    dm = ga.discrete_model(exp)
    P0 = prior.covariance(exp, dm.state_names)
    steps = 360
    rng = np.random.default_rng(7)
    x0 = np.sqrt(np.diag(P0)) * rng.standard_normal(18)
    sens = markov_sensor_errors(exp, steps * exp.h, 5.0, seed=3, v0=x0[12:15], f0=x0[15:18])
    sim = simulate(exp, steps * exp.h, dq0=x0[:3], dp0=x0[3:6], beta0=x0[6:9], g=x0[9:12], sensors=sens, seed=4)
    run = ga.kalman.covariance_run(dm, P0, steps, keep=True)
    xh = ga.kalman.filter_data(dm, run, sim.residuals(3))
    z = (xh[-1] - sim.x[-1]) / run.sigma[-1]
    names = dm.state_names
    for nm in ("g2", "g3", "dq3", "dp1", "beta2"):
        assert abs(z[names.index(nm)]) < 4, (nm, z[names.index(nm)])


@pytest.mark.parametrize(
    "kw,needle",
    [
        (dict(T=10.0, h=20.0), "T must be >= h"),
        (dict(T=100.0, dt=0.0), "dt must be > 0"),
        (dict(T=100.0, dt=7.0), "dt must divide h"),
        (dict(T=100.0, h=-1.0), "h must be > 0"),
        (dict(T=math.nan), "T must be finite"),
        (dict(T=100.0, beta0=(0, math.inf, 0)), "beta0 must be finite"),
        (dict(T=100.0, dq0=(1, 2)), "dq0 must have 3 components"),
        (dict(T=100.0, gravity="flat"), "gravity must be one of"),
    ],
)
def test_simulator_rejects_bad_input(kw, needle):
    with pytest.raises(ValueError, match=needle):
        simulate(EXP, **kw)


def test_cross3_is_numpys_cross_bit_for_bit():
    """The simulator's 3-vector cross product (gravalign._frames.cross3) against numpy.cross:
    the same bits (signs of zeros, infinities and NaNs included) over magnitudes from 1e-300 to
    1e300, so that replacing one with the other changes no simulated number."""
    from gravalign._frames import cross3

    rng = np.random.default_rng(3)
    with np.errstate(all="ignore"):
        for _ in range(20000):
            a = rng.normal(size=3) * 10.0 ** rng.uniform(-300, 300, 3)
            b = rng.normal(size=3) * 10.0 ** rng.uniform(-300, 300, 3)
            x, y = np.cross(a, b), cross3(a, b)
            assert np.array_equal(x, y, equal_nan=True) and np.array_equal(np.signbit(x), np.signbit(y)), (a, b)
        for a, b in (([0.0, -0.0, 1.0], [-0.0, 0.0, 2.0]), ([np.inf, 1.0, 0.0], [1.0, np.nan, 2.0])):
            a, b = np.array(a), np.array(b)
            x, y = np.cross(a, b), cross3(a, b)
            assert np.array_equal(x, y, equal_nan=True) and np.array_equal(np.signbit(x), np.signbit(y))


def test_a_simulation_beyond_the_limit_is_refused_with_the_cost_the_simulator_declares():
    # T = 1e8 s at h = 20 s, dt = 5 s: K = 5e6 steps of 4 RK4 substeps, 4 right-hand sides of
    # ~50 us each: 4000 s = 66.7 min; 30 doubles a stored step: 8 x 30 x (5e6 + 1) B = 1.12 GiB
    with pytest.raises(ValueError, match=r"^T = 1e\+08 s \(h = 20 s, dt = 5 s\): estimated 66.7 min and 1.12 GiB"):
        simulate(EXP, T=1e8)


def test_simulate_from_prior_starts_at_its_draw_and_refuses_a_wrong_length():
    """The one truth both filters' nonlinear checks draw: the simulated error state starts at the
    returned x0 (the recorded state read back, not the draw), x0 / sd is standard normal of the
    seed, and a prior of the wrong length is refused naming ``sd``."""
    import numpy as np

    import gravalign as ga
    from gravalign.simulation import simulate_from_prior

    e = ga.Experiment.paper()
    sd = np.r_[[3.0] * 3, [0.01] * 3, [1e-5] * 3, [1e-4] * 3, [1e-9] * 3, [1e-4] * 3]
    sim, x0 = simulate_from_prior(e, sd, 200.0, seed=4, gravity="true-position")
    np.testing.assert_allclose(sim.x[0], x0, rtol=1e-12, atol=0)
    np.testing.assert_allclose(x0 / sd, np.random.default_rng(4).standard_normal(18), rtol=1e-15, atol=0)
    with pytest.raises(ValueError, match="sd must hold 18"):
        simulate_from_prior(e, sd[:17], 200.0, seed=4, gravity="true-position")
