"""Limits (issue #23): a long command is refused with its estimate, before any heavy import or
work, unless --force; a refusal does not check a million cycle counts one by one; Fig. 1 never
answers null without a word; the smoother refuses a run of another model in one line.

No wall-clock assertion: the refusals are checked by what they did not do (modules not
imported, calibrations not run, per-item checks not made), not by how long they took.
"""

import contextlib
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import gravalign as ga
import gravalign.cli as cli
from gravalign import budget
from gravalign.conditioning import condition_curve, estimate_cost, estimate_pass
from gravalign.kalman import estimate_run


def run_cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(list(argv))
    return rc, out.getvalue(), err.getvalue()


# ------------------------------------------------------------------ refused beyond the limit, or --force
@pytest.mark.parametrize(
    "argv",
    [
        ("filter", "--hours", "1"),
        ("conditioning", "--N", "2:50"),
        ("design", "--hours", "1"),
        ("sweep", "--grid", "latitude=10,20", "--hours", "1"),
    ],
)
def test_every_long_command_is_refused_beyond_the_limit_with_its_estimate(monkeypatch, argv):
    import gravalign.studies
    import gravalign.studies._sweep

    monkeypatch.setattr(cli, "CLI_TIME_LIMIT_SECONDS", 1e-6)  # any run is over this limit
    monkeypatch.setattr(gravalign.studies, "BUDGET_SECONDS", 1e-6)  # a sweep's own budget
    monkeypatch.setattr(gravalign.studies._sweep, "BUDGET_SECONDS", 1e-6)
    ran = []
    monkeypatch.setattr(ga.kalman, "covariance_run", lambda *a, **k: ran.append(a))
    rc, out, err = run_cli(*argv)
    assert rc == 2 and out == "" and not ran
    line = err.strip()
    assert "\n" not in line and line.startswith("error: ") and "estimated" in line and "--force" in line


def test_figures_is_refused_before_matplotlib_is_imported(tmp_path):
    # 1e5 h: hours of filtering alone, over the 10 min by time on any machine (the message offers
    # --force), and 119 GiB; at 1e4 h the time estimate is near the limit on a fast machine
    code = (
        "import sys; from gravalign.cli import main; "
        f"rc = main(['figures', '--out', {str(tmp_path / 'f')!r}, '--hours', '1e5']); "
        "print(rc, 'matplotlib' in sys.modules, 'gravalign.figures' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.stdout.split() == ["2", "False", "False"], out.stderr
    assert "estimated" in out.stderr and "--force" in out.stderr
    assert not (tmp_path / "f").exists()  # nothing written


def test_design_is_refused_before_the_solver_is_imported():
    code = (
        "import sys; from gravalign.cli import main; rc = main(['design', '--hours', '1e5']); "
        "print(rc, 'gravalign.realins' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.stdout.split() == ["2", "False"], out.stderr
    assert "a design solve of 100000 h" in out.stderr and "--force" in out.stderr


def test_force_lifts_the_time_limit_not_the_memory_limit(monkeypatch):
    monkeypatch.setattr(cli, "CLI_TIME_LIMIT_SECONDS", 1e-6)
    rc, out, err = run_cli("filter", "--hours", "0.5", "--h", "600", "--force", "--json")
    assert rc == 0 and json.loads(out)["sigma"]
    rc, out, err = run_cli("conditioning", "--N", "3,5", "--force", "--json")
    assert rc == 0 and json.loads(out)["N"] == [3, 5]
    # 1e6 h at h = 20 s: 1.8e8 steps, ~27 GiB of sigmas: refused by memory even when forced
    rc, out, err = run_cli("filter", "--hours", "1e6", "--force")
    assert rc == 2 and "8 GiB" in err and "no time limit" in err and "--force" not in err


def test_a_sweep_has_its_own_budget_of_an_hour(monkeypatch):
    """A sweep is a batch of runs (progress bar, --resume, workers): its limit is the sweep's
    budget (1 h, gravalign.studies.BUDGET_SECONDS, as the book says), not the 10 min of one run."""
    import gravalign.studies

    seen = []

    def fake_run_study(*a, **k):
        seen.append(budget.current_time_limit())
        raise ValueError("stopped before the run")

    monkeypatch.setattr(gravalign.studies, "run_study", fake_run_study)
    rc, out, err = run_cli("sweep", "--grid", "latitude=10,20", "--hours", "1")
    assert rc == 2 and "stopped before the run" in err
    assert seen == [gravalign.studies.BUDGET_SECONDS]


def test_time_limit_context():
    with budget.time_limit(10.0, "say so"):
        assert budget.current_time_limit() == 10.0
        with pytest.raises(ValueError, match=r"estimated 20 s .* the limits are 10 s and 8 GiB; more; say so$"):
            budget.check_budget("x", 20.0, 0.0, "more")
        with budget.time_limit(math.inf):
            assert budget.check_budget("x", 1e9, 0.0) == (1e9, 0.0)
        assert budget.current_time_limit() == 10.0
    assert budget.current_time_limit() == budget.TIME_LIMIT_SECONDS
    for bad in (0, -1.0, float("nan"), "600", True, None):
        with pytest.raises(ValueError, match="seconds must be a real number > 0"):
            with budget.time_limit(bad):
                pass
    with pytest.raises(ValueError, match="hint must be a string"):
        budget.check_budget("x", 1.0, 0.0, hint=3)


# ------------------------------------------------------------------ a refusal does no per-item work
def _calls_of(fn_name, call):
    count = [0]

    def prof(frame, event, arg):
        if event == "call" and frame.f_code.co_name == fn_name:
            count[0] += 1

    sys.setprofile(prof)
    try:
        result = call()
    finally:
        sys.setprofile(None)
    return count[0], result


def test_a_million_cycles_are_refused_without_checking_each_or_calibrating(monkeypatch):
    """conditioning --N 2:1000000 was refused after ~4 s of per-item checks (3 x 1e6 calls of
    check_count); now neither those nor a calibration of the machine happen before the refusal."""
    monkeypatch.setattr(budget, "_CALIBRATION", {})  # nothing measured yet: a calibration would run the probe
    monkeypatch.setitem(budget._PROBES, "gram", lambda: pytest.fail("calibrated before refusing"))
    n, (rc, out, err) = _calls_of("check_count", lambda: run_cli("conditioning", "--N", "2:1000000"))
    assert rc == 2 and "estimated" in err and n < 100
    # the API with a materialised list of a million plain ints: one bound check, no per-item call
    n, _ = _calls_of(
        "check_count",
        lambda: pytest.raises(ValueError, condition_curve, ga.Experiment.paper(), N=list(range(2, 1_000_001))),
    )
    assert n < 100
    with pytest.raises(ValueError, match=r"Ns must hold integers >= 0, got -1"):
        estimate_pass([-1, 5], 120, speed=1.0)


# ------------------------------------------------------------------ Fig. 1: no null without a word
def test_values_beyond_dps_are_given_certified_and_said():
    """At dps = 16, lg mu(3) = 20.2 was answered inf (null) without a word; it is the certified
    value (that of 50 digits) and a note says it exceeds dps and what dps keeps a digit."""
    exp = ga.Experiment.paper()
    lo = condition_curve(exp, N=[2, 3, 10], dps=16)
    hi = condition_curve(exp, N=[2, 3, 10], dps=50)
    assert math.isinf(lo.original[0]) and math.isinf(hi.original[0])  # N = 2: singular at any digits
    np.testing.assert_allclose(lo.original[1:], hi.original[1:], rtol=0, atol=1e-10)
    np.testing.assert_allclose(lo.normalised[1:], hi.normalised[1:], rtol=0, atol=1e-10)
    assert lo.original[1] > 16
    beyond = [s for s in lo.notes if "exceeds dps = 16" in s]
    assert len(beyond) == 1 and "N = 3, 10" in beyond[0] and "dps = 22 keeps" in beyond[0]
    assert not any("exceeds" in s for s in hi.notes)


@pytest.mark.parametrize(
    "kw",
    [dict(N=[2, 3]), dict(N=[5, 20], latitude=90.0), dict(N=[3, 10], dims=2), dict(N=[10, 100], variant="derived")],
)
def test_every_inf_is_named_by_a_note(kw):
    N = kw.pop("N")
    r = condition_curve(ga.Experiment.paper(**kw), N=N)
    bad = [n for n, a, b in zip(r.N, r.original, r.normalised) if not (math.isfinite(a) and math.isfinite(b))]
    assert bad
    said = [s for s in r.notes if s.startswith("lg mu = inf (JSON null) at ")]
    assert len(said) == 1 and ("N = " + ", ".join(map(str, bad))) in said[0] and "dps" in said[0]


def test_cli_prints_the_notes_and_writes_them_in_the_json():
    rc, out, err = run_cli("conditioning", "--N", "2,3", "--dps", "16", "--json")
    d = json.loads(out)
    assert rc == 0 and d["original"][0] is None and d["original"][1] > 16
    assert len(d["notes"]) == 2 and all(f"note: {s}" in err for s in d["notes"])


def test_gram_midpoints_beyond_float64_are_scaled_not_inf():
    """lg mu is scale-free: a Gram matrix 2^1200 times larger (its midpoints overflow float64) has
    the same lg mu, not inf."""
    import flint

    from gravalign._arb import arb_context
    from gravalign._discretisation import discretise
    from gravalign._model import continuous_model
    from gravalign._precision import Precision
    from gravalign.conditioning._arb import _gram_steps, _lg_mu_pair

    m = continuous_model(ga.Experiment.paper(), Precision(120))
    d = discretise(m, 100.0)
    *_, (k, G) = _gram_steps(d.Phi, d.H, 10, 120, None)
    with arb_context(120):
        Gi = G.inv()
        ref = _lg_mu_pair(G, m.n, 50, Gi)
        c = flint.arb(2) ** 1200
        big = _lg_mu_pair(G * c, m.n, 50, Gi * (1 / c))
    assert all(math.isfinite(x) for x in big)
    np.testing.assert_allclose(big, ref, rtol=0, atol=1e-9)


# ------------------------------------------------------------------ the smoother's inputs
def test_smoother_refuses_a_run_of_another_model_in_one_line():
    from gravalign.kalman import covariance_run, rts_smoother

    e3, e2 = ga.Experiment.paper(), ga.Experiment.paper(dims=2)
    d3, d2 = ga.discrete_model(e3), ga.discrete_model(e2)
    r3 = covariance_run(d3, ga.Prior().covariance(e3, d3.state_names), 5, keep=True)
    r2 = covariance_run(d2, ga.Prior().covariance(e2, d2.state_names), 5, keep=True)
    for model, run in ((d2, r3), (d3, r2)):
        with pytest.raises(
            ValueError,
            match=r"^model and run do not match: the model has \d+ states, the run "
            r"\d+ states",
        ) as ei:
            rts_smoother(model, run)
        assert "\n" not in str(ei.value) and "broadcast" not in str(ei.value)
    assert rts_smoother(d3, r3).shape == (6, 18) and rts_smoother(d2, r2).shape == (6, 14)


def test_smoother_refuses_a_broken_cut_or_non_finite_run():
    import dataclasses

    from gravalign.kalman import covariance_run, rts_smoother

    e = ga.Experiment.paper()
    dm = ga.discrete_model(e)
    run = covariance_run(dm, ga.Prior().covariance(e, dm.state_names), 5, keep=True)
    for bad, msg in (
        (dataclasses.replace(run, failed_at=3), "broke down at cycle 3"),
        (dataclasses.replace(run, P_prior=run.P_prior[:2]), "one matrix per cycle, got 2 and 5"),
        (
            dataclasses.replace(run, P_post=tuple(np.full((18, 18), np.nan) for _ in run.P_post)),
            "non-finite covariances",
        ),
    ):
        with pytest.raises(ValueError, match=msg):
            rts_smoother(dm, bad)


# ------------------------------------------------------------------ probes of the public API (issue #23)
@pytest.mark.parametrize(
    "N, msg",
    [
        (range(5, 2), "at least one integer"),
        ({3: 1}, "N must be an integer, an iterable"),
        (10**30, r"N must lie in \[2, "),
    ],
)
def test_condition_curve_refuses_odd_N(N, msg):
    with pytest.raises(ValueError, match=msg):
        condition_curve(ga.Experiment.paper(), N=N)


def test_budget_refuses_odd_inputs_naming_them():
    # the form names come from the table (kalman.FORMS), the mpNN digits from its one parser
    for bad in ("bogus", "mpxx", "mp\u00b2", None):
        with pytest.raises(ValueError, match=r"form must be one of 'sqrt', 'joseph', 'conventional', 'mpNN'"):
            estimate_run(18, 6, 10, bad, False)
    with pytest.raises(ValueError, match=r"form digits \(mpNN\) must lie in \[16, 1000\]"):
        estimate_run(18, 6, 10, "mp5000", False)
    assert estimate_run(18, 6, 10, "mp", False) == estimate_run(18, 6, 10, "mp50", False)  # 'mp' is mp50
    with pytest.raises(ValueError, match="name must be 'filter' or 'gram'"):
        budget.register_probe("x", print)
    with pytest.raises(ValueError, match="fn must be callable"):
        budget.register_probe("gram", None)
    with pytest.raises(ValueError, match="dims must be 2 or 3"):
        cli.estimate_figures(1, 300, 20.0, 3.0)
    # cycle counts whose restart needs more digits than any pass carries: an estimate beyond any
    # limit (the budget's refusal), not a refusal naming an internal parameter
    assert estimate_cost([10**30], 50) == math.inf
    with pytest.raises(ValueError, match=r"estimated more than 1e12 s"):
        budget.check_budget("N", estimate_cost(range(2, 10**18), 50), 0.0)
