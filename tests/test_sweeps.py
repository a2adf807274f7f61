"""Sweeps give the same numbers serially, on threads and on processes."""

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np

import gravalign as ga
from gravalign.experiments import grade_sweep, latitude_sweep, sigma_at_horizon
from gravalign.experiments._sweeps import as_array


def test_executors_agree_with_serial_and_with_a_direct_run():
    lats = [0.0, 30.0, 60.0]
    serial = latitude_sweep(lats, hours=2.0)
    with ThreadPoolExecutor(2) as ex:
        threads = latitude_sweep(lats, hours=2.0, executor=ex)
    with ProcessPoolExecutor(2) as ex:
        procs = latitude_sweep(lats, hours=2.0, executor=ex)
    names = ["g1", "g2", "g3", "dq1"]
    a, b, c = (as_array(p, names) for p in (serial, threads, procs))
    assert np.array_equal(a, b) and np.array_equal(a, c)
    e = ga.Experiment.paper(latitude=30.0)
    dm = ga.discrete_model(e)
    run = ga.kalman.covariance_run(dm, ga.Prior().covariance(e, dm.state_names), 360)
    assert np.allclose(a[1], run.sigma[-1][[dm.state_names.index(n) for n in names]], rtol=1e-12)


def test_better_sensors_give_better_gravity():
    g = grade_sweep(hours=6.0)
    s = [g[k]["g1"] for k in ("strategic", "paper", "navigation", "tactical")]
    assert all(x < y for x, y in zip(s, s[1:]))


def test_point_has_every_state():
    p = sigma_at_horizon(ga.Experiment.paper(dims=2), hours=1.0)
    assert set(p.sigma) == set(ga.state_names(2))
