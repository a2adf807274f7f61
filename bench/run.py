"""Benchmarks (run on demand: `python bench/run.py`); prints times and ratios, asserts nothing.

Targets from the issues: Fig. 1 (both curves, N = 2..2000, 50 digits) <= 10 s; 50-digit
filter over 24 h at h = 20 s <= 30 s; float64 square-root filter over 72 h <= 1 s;
Monte Carlo 1000 runs x 4320 steps <= 10 s.
"""
import time


import gravalign as ga
from gravalign import filters as fl
from gravalign.conditioning import condition_curve, float64_condition


def timed(f, *a, **k):
    t = time.perf_counter()
    out = f(*a, **k)
    return out, time.perf_counter() - t


def main():
    exp = ga.Experiment.paper()
    _, t_fig1 = timed(condition_curve, exp, N=range(2, 2001))
    print(f"Fig. 1, both curves, N = 2..2000, 50 digits (Arb block update): {t_fig1:.1f} s (target 10 s)")
    # naive: a fresh 50-digit mpmath SVD of the stacked matrix per N; measure a few N, extrapolate
    import sys
    sys.path.insert(0, "tests")
    from test_conditioning import direct_mp_svd_lg_mu
    ts = {}
    for N in (3, 6, 12):
        _, ts[N] = timed(direct_mp_svd_lg_mu, exp, N, 100.0, 50)
    per_row = ts[12] / 13
    naive = sum(per_row * (N + 1) for N in range(2, 2001)) * 2
    print(f"  naive mpmath SVD per N: {ts} s -> extrapolated (linear in N) {naive / 3600:.1f} h; ratio {naive / t_fig1:.0f}x")
    _, t64 = timed(float64_condition, exp, list(range(2, 2001, 20)))
    print(f"  float64 SVD/QR/normal per N, every 20th N: {t64:.1f} s -> all N ~{t64 * 20:.0f} s")
    dm = fl.setup(exp)
    P0 = fl.Prior().covariance(exp, dm.state_names)
    _, t_mp = timed(fl.covariance_run, dm, P0, 4320, form="mp50")
    print(f"50-digit Arb filter, 24 h, 4320 steps: {t_mp:.1f} s (target 30 s)")
    _, t_sq = timed(fl.covariance_run, dm, P0, 3 * 4320, form="sqrt")
    print(f"float64 square-root filter, 72 h: {t_sq:.2f} s (target 1 s)")
    _, t_mc = timed(fl.monte_carlo, dm, P0, 4320, runs=1000, seed=0)
    print(f"Monte Carlo 1000 runs x 4320 steps (with NEES/NIS): {t_mc:.1f} s (target 10 s)")
    run = fl.covariance_run(dm, P0, 4320, keep=True)
    x, J = fl.simulate_linear(dm, P0, 4320, runs=1000, seed=0)
    _, t_batch = timed(fl.filter_data, dm, run, J)
    print(f"  the filtering alone, vectorised batch: {t_batch:.1f} s")


if __name__ == "__main__":
    main()
