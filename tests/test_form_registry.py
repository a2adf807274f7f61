"""A filter form is one module + one row (issue #26): a toy form, registered with its run function
and its cost, is dispatched to, estimated and refused through the public paths (the budget uses the
cost the row declares), and the command line takes its name; then it is gone again.
"""

import contextlib
import io
import json

import numpy as np
import pytest

import gravalign as ga
import gravalign.cli as cli
from gravalign.kalman import FORMS, FilterRun, Form, covariance_run, estimate_run, parse_form, register_form

CALLS = []


def _toy_run(sch, segs, seq, P0, steps, keep, health, on_failure, progress):
    """The toy form's run: no update at all, the prior's sigma at every step."""
    CALLS.append(steps)
    sigma = np.tile(np.sqrt(np.diag(P0)), (steps + 1, 1))
    return FilterRun(t=sch.h * np.arange(steps + 1), sigma=sigma, state_names=sch.state_names, form="toy")


def _toy_cost(n, m, steps, keep, digits):
    """The toy form's cost: 0.25 s a step, 1 KiB a state a step (numbers that are exact in binary)."""
    return 0.25 * steps, 1024.0 * n * steps


@pytest.fixture
def toy():
    CALLS.clear()
    row = register_form(Form("toy", "a toy form: the prior, never updated", True, _toy_run, _toy_cost))
    try:
        yield row
    finally:
        del FORMS["toy"]
    with pytest.raises(ValueError, match="form must be one of"):  # gone: no state left for other tests
        parse_form("toy")


def test_a_registered_form_has_the_budget_its_row_declares(toy):
    assert parse_form("toy") == (toy, None)
    # 0.25 s x 100 steps; 1024 B x 18 states x 100 steps
    assert estimate_run(18, 6, 100, "toy", False) == (25.0, 1_843_200.0)
    assert estimate_run(14, 4, 8, "toy", True) == (2.0, 114_688.0)


def test_covariance_run_dispatches_to_it_and_refuses_it_by_its_own_cost(toy):
    exp = ga.Experiment.paper()
    dm = ga.discrete_model(exp)
    P0 = ga.Prior().covariance(exp, dm.state_names)
    run = covariance_run(dm, P0, 10, form="toy")
    assert run.form == "toy" and CALLS == [10]
    np.testing.assert_array_equal(run.sigma, np.tile(np.sqrt(np.diag(P0)), (11, 1)))
    # 1e5 steps: 25 000 s by the toy's cost (the square-root form's would be well within the hour)
    with pytest.raises(ValueError, match=r"^steps = 100000 with form 'toy': estimated 6.94 h"):
        covariance_run(dm, P0, 100_000, form="toy")
    assert CALLS == [10]  # refused before it ran


def test_the_command_line_takes_its_name_and_its_cost(toy):
    def run_cli(*argv):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli.main(list(argv))
        return rc, out.getvalue(), err.getvalue()

    rc, out, err = run_cli("filter", "--hours", "0.5", "--form", "toy", "--json")
    assert rc == 0, err
    assert json.loads(out)["form"] == "toy" and CALLS == [90, 90]  # the run and the prior-limited marks' run
    # 10 h at h = 20 s: 1800 steps, two runs of 450 s by the toy's cost: over the command line's 10 min
    rc, out, err = run_cli("filter", "--hours", "10", "--form", "toy")
    assert rc == 2 and out == "" and "form 'toy'" in err and "estimated 15 min" in err and "--force" in err
    assert CALLS == [90, 90]


def test_register_form_refuses_a_bad_row_naming_what_is_wrong(toy):
    def row(**kw):
        fields = dict(name="toy2", description="x", float64=True, run=_toy_run, cost=_toy_cost)
        fields.update(kw)
        return Form(**fields)

    for bad, msg in [
        ("sqrt", "form must be a Form"),
        (row(name="sqrt"), "form 'sqrt' is already registered"),
        (row(name="toy"), "form 'toy' is already registered"),
        (row(name="mp7"), r"form 'mp7' is already registered \(or names the Arb family mpNN\)"),
        (row(name="to y"), "form.name must be a name"),
        (row(float64=False), "form.float64 must be True"),
        (row(cost=None), "form.cost must be callable"),
        (row(run=3), "form.run must be callable"),
    ]:
        with pytest.raises(ValueError, match=msg):
            register_form(bad)
    assert "toy2" not in FORMS
