"""Case.run keeps its latest runs: the same frozen case is run once, a kept run cannot be changed
by its users, and a run that keeps gains (keep=True) is never shared."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import gravalign as ga
from gravalign import case as case_module
from gravalign.case import Case
from gravalign.kalman import covariance_run


def _case(hours=0.5, sigma="1arcsec"):
    return Case(exp=ga.Experiment.paper(), aids=(f"attitude:{sigma}",), rotation="z180:10min", hours=hours)


def test_the_same_case_is_run_once_and_is_the_filters_run():
    c = _case()
    a = c.run()
    assert _case().run() is a  # an equal case, built anew, meets the kept run
    m = c.model()
    fresh = covariance_run(m, c.covariance(m.state_names), c.steps, form=c.form)
    np.testing.assert_array_equal(a.run.sigma, fresh.sigma)
    with pytest.raises(ValueError, match="read-only"):
        a.run.sigma[0, 0] = 0.0
    assert _case(sigma="2arcsec").run() is not a
    assert c.run(keep=True) is not a and c.run(keep=True) is not c.run(keep=True)


def test_kept_runs_are_bounded_and_threads_share_them():
    case_module._RUNS.clear()
    cases = [_case(hours=0.1, sigma=f"{1 + k / 10:g}arcsec") for k in range(case_module._RUNS_KEPT + 3)]
    for c in cases:
        c.run()
    assert len(case_module._RUNS) == case_module._RUNS_KEPT
    assert cases[0] not in case_module._RUNS and cases[-1] in case_module._RUNS
    with ThreadPoolExecutor(4) as ex:
        got = list(ex.map(lambda c: c.run().sigma_g, cases[:8] * 3))
    for k in range(8):
        np.testing.assert_array_equal(got[k], got[k + 8])
        np.testing.assert_array_equal(got[k], got[k + 16])
