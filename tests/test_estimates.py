"""Estimates that hold (issue #18): calibrated costs, every array counted, bounded loops, fast refusals.

No wall-clock assertion here (bench/estimates.py compares estimates with measured runs); these
check the arithmetic of the estimates against their documented cost models, the memory of the
schedule index with tracemalloc, and the refusals' messages.
"""

import tracemalloc

import numpy as np
import pytest

import gravalign as ga
from gravalign import budget
from gravalign.conditioning import condition_curve, estimate_cost, spec_range
from gravalign.kalman import estimate_run
from gravalign.observability import gramian_observability


def test_filter_estimate_is_the_calibrated_cost(monkeypatch):
    monkeypatch.setitem(budget._CALIBRATION, ("sqrt", False), (1e-3, 0.25))
    monkeypatch.setitem(budget._CALIBRATION, ("mp", False), (4e-3, 0.5))
    assert estimate_run(18, 6, 1000, "sqrt", False)[0] == pytest.approx(1000 * 1e-3 + 0.25)
    # Arb at 200 digits: (1 + 200/100) / 1.5 = 2 times the 50-digit cost
    assert estimate_run(18, 6, 100, "mp200", False)[0] == pytest.approx(2 * (100 * 4e-3 + 0.5))


def test_calibration_is_measured_once_per_process(monkeypatch):
    monkeypatch.delitem(budget._CALIBRATION, ("joseph", False), raising=False)
    a = budget.step_calibration(("joseph", False), "joseph", 200, False)
    assert a is budget.step_calibration(("joseph", False), "joseph", 200, False) and a[0] > 0 and a[1] >= 0


def test_runs_no_machine_could_do_are_refused_without_calibrating(monkeypatch):
    def boom(*a):
        raise AssertionError("calibrated for a run that is over the limit at the floor")

    monkeypatch.setattr(budget, "_CALIBRATION", {})  # nothing measured yet: a calibration would run a probe
    monkeypatch.setitem(budget._PROBES, "filter", boom)
    monkeypatch.setitem(budget._PROBES, "gram", boom)
    with pytest.raises(ValueError, match="estimated"):
        ga.kalman.covariance_run(ga.discrete_model(ga.Experiment.paper()), np.eye(18), 10**12)
    with pytest.raises(ValueError, match="N up to 1000000"):
        condition_curve(ga.Experiment.paper(), N=range(2, 1_000_001))


def test_conditioning_estimate_includes_one_restart_and_no_more(monkeypatch):
    monkeypatch.setitem(budget._CALIBRATION, "gram", 1.0)

    def one_pass(ns, work, upto):  # the documented reference cost model
        evals = sum(1 for k in ns if k <= upto)
        return 2e-7 * work**2 + upto * 6e-6 * work + evals * (3e-3 + 2e-5 * work)

    ns = list(range(2, 100_001, 10))
    work = 2 * 50 + 20
    reach = int((work - 105) / 3e-3)  # 15 spare digits at 3 per 1000 cycles
    need = int(np.ceil(1.5 * 3e-3 * ns[-1])) + 20
    want = one_pass(ns, work, reach) + one_pass(ns, work + need, ns[-1])
    assert estimate_cost(ns, 50) == pytest.approx(want, rel=1e-12)
    short = list(range(2, 2001))  # within reach: one pass
    assert estimate_cost(short, 50) == pytest.approx(one_pass(short, work, 2000), rel=1e-12)


def test_schedule_index_is_o_steps_not_o_period():
    dm = ga.discrete_model(ga.Experiment.paper())
    s = ga.ModelSchedule((dm, dm, dm, dm), (32_000_000,) * 4)  # z90 with a 3.2e7-step dwell
    tracemalloc.start()
    seq = s.segments(10)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 1 << 20  # was 2 GB: an index over the period
    assert seq.tolist() == [s.segment(k) for k in range(1, 11)] == [0] * 10
    t = ga.ModelSchedule((dm, dm, dm), (2, 3, 1))
    assert t.segments(14).tolist() == [t.segment(k) for k in range(1, 15)]  # the scalar rule


def test_gramian_periods_bounded_and_budgeted():
    from gravalign.validation import LOOP_RANGES

    e = ga.Experiment.paper()
    assert LOOP_RANGES["periods"] == (1, 100_000)
    with pytest.raises(ValueError, match=r"periods must lie in \[1, 100000\]"):
        gramian_observability(e, rotation="z180:1h", periods=100_001)
    # 4 x 100 000 blocks: over the limit even at the fastest Arb speed seen (refused at once)
    with pytest.raises(ValueError, match="periods = 100000 at dps = 50: estimated"):
        gramian_observability(e, rotation="z180x180:1h", periods=100_000)


def test_spec_range_checks_as_parse_N_does():
    from gravalign.conditioning import parse_N

    for spec in ("2:10", "2:10:3", "5:5", "2:1000000:250000"):
        assert list(spec_range(spec)) == parse_N(spec)
    for spec in ("1:10", "2:10:0", "10:2", "2:1000001", "2,3", "a:b", "2:3:4:5"):
        assert spec_range(spec) is None


def test_rotation_dwell_beyond_1e9_steps_names_the_dwell():
    from gravalign.rotation import model_schedule

    with pytest.raises(ValueError, match="rotation dwell must be at most 1e9 steps"):
        model_schedule(ga.Experiment.paper(h=1e-3), "z90:3.2e7s")
