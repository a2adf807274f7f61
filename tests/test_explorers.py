"""The static explorers: each grid point shows the library's values, the switch data are
consistent, and the HTML is deterministic and self-contained (no CDN, no plotly.js inside)."""

import json
import re

import numpy as np
import pytest

pytest.importorskip("plotly")

import gravalign as ga
from gravalign import explorers as X
from gravalign.explorers import _core as explorers_core  # the inline-plotly.js flag the tests reset
from gravalign.explorers._kalman import _KALMAN  # the cache of Kalman runs the test clears
from gravalign.units import ARCSEC, MGAL

LATS = (30.0, 45.0)
GRADES = ("paper", "tactical")


def _y(trace):
    return np.asarray(trace.y, dtype=float)


@pytest.fixture(scope="module")
def kalman():
    return {
        "errors": X.errors_explorer(latitudes=LATS, grades=GRADES, variants=("paper",)),
        "sigmas": X.sigma_explorer(latitudes=LATS, grades=GRADES, variants=("paper",)),
    }


@pytest.fixture(scope="module")
def fig1():
    return X.fig1_explorer(latitudes=LATS, steps=(100.0, 200.0), variants=("paper",), Ns=(3, 5, 10, 100, 1000))


@pytest.fixture(scope="module")
def obs():
    return X.observability_explorer(variants=("paper", "derived"), dims=(3, 2), latitudes=(0.0, 45.0, 90.0))


def test_sigma_trace_is_the_covariance_run(kalman):
    ex = kalman["sigmas"]
    pt = dict(latitude=30.0, grade="tactical", variant="paper", quantity="beta")
    tr = ex.traces(**pt)
    exp = ga.Experiment.paper(latitude=30.0, **ga.SENSOR_GRADES["tactical"])
    dm = ga.discrete_model(exp)
    run = ga.kalman.covariance_run(dm, ga.Prior().covariance(exp, dm.state_names), 4320, form="sqrt")
    assert [t.name for t in tr] == ["1", "2", "3"]
    for i, t in zip((1, 2, 3), tr):
        idx = np.rint(np.asarray(t.x, dtype=float) * 3600 / exp.h).astype(int)
        assert idx[0] >= 1 and idx[-1] == 4320 and np.all(np.diff(idx) > 0)
        # drawn in arcsec (the book's unit for beta), the run's sigma in rad
        np.testing.assert_allclose(_y(t) * ARCSEC, run.sigma[idx, dm.state_names.index(f"beta{i}")], rtol=1e-6)
    # another grid point differs (the explorer switches to something else)
    other = ex.traces(latitude=30.0, grade="paper", variant="paper", quantity="beta")
    assert np.max(np.abs(np.log(_y(other[0]) / _y(tr[0])))) > 0.1


def test_errors_trace_is_the_seeded_experiment(kalman):
    ex = kalman["errors"]
    tr = ex.traces(latitude=45.0, grade="paper", variant="paper", quantity="g")
    exp = ga.Experiment.paper(latitude=45.0, **ga.SENSOR_GRADES["paper"])
    r = ga.experiments.run_experiment(exp, hours=24.0, seed=20)
    names = list(r.state_names)
    assert len(tr) == 9  # error, +sigma, -sigma for g1, g2, g3
    for i in (1, 2, 3):
        err, up, lo = tr[3 * (i - 1) : 3 * i]
        n = len(_y(err))
        idx = np.arange(n) * 60
        assert idx[-1] <= len(r.t) - 1 < idx[-1] + 60
        assert err.dx == pytest.approx(60 * exp.h / 3600)
        j = names.index(f"g{i}")
        # drawn in mGal (the book's unit for g), the run's in m/s²
        np.testing.assert_allclose(_y(err) * MGAL, r.err[idx, j], rtol=1e-6, atol=1e-30)
        np.testing.assert_allclose(_y(up) * MGAL, r.sigma[idx, j], rtol=1e-6)
        np.testing.assert_allclose(_y(lo) * MGAL, -r.sigma[idx, j], rtol=1e-6)
    # y ranges as the library's fig_errors: +-4 median sigma after the first 10 %
    p = ex.index(dict(latitude=45.0, grade="paper", variant="paper", quantity="g"))
    s = r.sigma[np.arange(0, len(r.t), 60), names.index("g2")]
    assert ex.relayout[p]["yaxis2.range"][1] * MGAL == pytest.approx(4 * np.median(s[len(s) // 10 :]))
    assert ex.relayout[p]["yaxis2.title.text"] == "g_2 [mGal]"
    q = ex.index(dict(latitude=45.0, grade="paper", variant="paper", quantity="beta"))
    assert ex.relayout[q]["yaxis3.title.text"] == "beta_3 [arcsec]"


def test_fig1_trace_is_the_50_digit_curve_and_agrees_with_float64_qr(fig1):
    from gravalign.conditioning import condition_curve, float64_condition

    tr = fig1.traces(latitude=30.0, h=200.0, variant="paper")
    exp = ga.Experiment.paper(latitude=30.0)
    ref = condition_curve(exp, N=(3, 5, 10, 100, 1000), h=200.0, dps=50)
    np.testing.assert_allclose(_y(tr[0]), ref.original, rtol=1e-6)
    np.testing.assert_allclose(_y(tr[1]), ref.normalised, rtol=1e-6)
    # an independent algorithm: float64 QR of the stacked operator, safe for N >= 5
    qr = float64_condition(exp, (5, 10, 100, 1000), h=200.0)
    qr = qr["qr"] if isinstance(qr, dict) else qr.qr
    np.testing.assert_allclose(_y(tr[0])[1:], qr, atol=0.02)


def test_observability_ranks_match_exact_arithmetic(obs):
    from gravalign.observability import exact_rank

    for variant in ("paper", "derived"):
        for dims in (3, 2):
            rank = _y(obs.traces(variant=variant, dims=dims)[0])
            for k, lat in ((0, 0.0), (2, 90.0)):
                exact = exact_rank(ga.Experiment.paper(latitude=lat, variant=variant, dims=dims)).rank
                assert rank[k] == exact, (variant, dims, lat)
    sv = obs.traces(variant="paper", dims=3)[2]  # sigma_min of the printed 3D model
    assert _y(sv)[0] > 1e-8 and np.isnan(_y(sv)[2])  # positive away from the pole, 0 (not drawn) at it
    assert sv.y.dtype == np.float64  # not float32: they span 1e-45..1


def test_switch_data_are_consistent(kalman, fig1, obs):
    for ex in (kalman["errors"], kalman["sigmas"], fig1, obs):
        assert len(ex.points) == int(np.prod([len(c.values) for c in ex.controls]))
        assert ex.starts[0] == 0 and ex.starts[-1] + ex.counts[-1] == len(ex.figure.data)
        assert all(a + n == b for a, n, b in zip(ex.starts, ex.counts, ex.starts[1:]))
        vis = [bool(t.visible) for t in ex.figure.data]
        p = ex.initial
        assert vis == [ex.starts[p] <= k < ex.starts[p] + ex.counts[p] for k in range(len(vis))]
        lay = ex.figure.layout
        sliders = [c for c in ex.controls if c.kind == "slider"]
        rows = [c for c in ex.controls if c.kind == "buttons"]
        assert [s.name for s in lay.sliders] == [c.name for c in sliders]
        assert [len(s.steps) for s in lay.sliders] == [len(c.values) for c in sliders]
        assert [len(m.buttons) for m in lay.updatemenus] == [len(c.values) for c in rows]
        assert all(st.method == "skip" for s in lay.sliders for st in s.steps)
        assert lay.title.text == ex.titles[p]
    assert fig1.points[fig1.initial] == dict(latitude=45.0, h=100.0, variant="paper")


def test_html_is_deterministic_and_self_contained(kalman):
    a = kalman["sigmas"].to_html()
    _KALMAN.clear()  # recompute every point from scratch
    b = X.sigma_explorer(latitudes=LATS, grades=GRADES, variants=("paper",)).to_html()
    assert a == b
    assert re.findall(r"https?://", a) == []  # no CDN, no remote resource of any kind
    assert "<script src" not in a and "plotly.js v" not in a
    assert 'id="gravalign-sigmas"' in a and "gravalign-explorer-caption" in a
    grid = json.loads(re.search(r"var G = (\{.*?\});", a).group(1))
    assert grid["ntraces"] == len(kalman["sigmas"].figure.data)
    assert len(a) < 400_000


def test_notebook_display_carries_plotly_js_once(monkeypatch, obs):
    monkeypatch.delenv("GRAVALIGN_STATIC_BOOK", raising=False)
    monkeypatch.setattr(explorers_core, "_INLINE_DONE", False)
    first, second = obs._repr_html_(), obs._repr_html_()
    assert "plotly.js v" in first and "plotly.js v" not in second
    monkeypatch.setenv("GRAVALIGN_STATIC_BOOK", "1")
    monkeypatch.setattr(explorers_core, "_INLINE_DONE", False)
    assert "plotly.js v" not in obs._repr_html_()


def test_control_validation_and_helpers():
    with pytest.raises(ValueError, match="default"):
        X.Control("a", "a", (1, 2), default=3)
    with pytest.raises(ValueError, match="widget"):
        X.Control("a", "a", (1, 2), widget="knob")
    assert X.Control("a", "a", (1.0, 2.0)).kind == "slider"
    assert X.Control("a", "a", ("x", "y")).kind == "buttons"
    assert X.Control("a", "a", (3, 2), widget="buttons").kind == "buttons"
    idx = X.log_indices(4321, 60)
    assert idx[0] == 1 and idx[-1] == 4320 and np.all(np.diff(idx) > 0) and 40 <= len(idx) <= 60
    with pytest.raises(ValueError, match="distinct"):
        X.make_explorer("k", [X.Control("a", "a", (1,)), X.Control("a", "b", (2,))], None, None, title=str, caption="")


def test_worker_processes_use_one_blas_thread():
    from gravalign import gridmap

    assert gridmap.shared_pool().submit(gridmap.one_blas_thread).result() >= 1
    # grid_map keeps the order of the points, on the pool and serially
    pts = [dict(n=n) for n in (5, 3, 8, 1)]
    assert gridmap.grid_map(_square, pts) == gridmap.grid_map(_square, pts, "serial") == [25, 9, 64, 1]


def _square(n):
    return n * n


def test_design_point_is_the_library_value():
    """One point of the design explorer against a direct square-root run of the realisable model."""
    from gravalign.explorers import design_point
    from gravalign.realins import AidConfig, run_config

    d = design_point(45.0, "z180", 5.0)
    run = run_config(
        ga.Experiment.paper(), "derived-gradient", AidConfig("", "z180:30min", ("attitude:1arcsec:bias=5arcsec",)), 24.0
    )[2]
    g = [run.sigma[-1, list(run.state_names).index(f"g{i}")] / 1e-5 for i in (1, 2, 3)]
    k = d["x"].index(1.0)
    assert d["h"][k] == pytest.approx(max(g[0], g[1]), rel=1e-12)
    assert d["v"][k] == pytest.approx(g[2], rel=1e-12)
    # the flip-free schedule cannot separate the vertical anomaly from f3: sigma(g3) stays near sigma^f
    assert 0.5 * d["sig_f"] < d["v"][k] < 1.5 * d["sig_f"]


def test_observability_page_shares_one_grid(obs):
    """The observability page computes each case once (lessons.observability_grid) and its rank
    table, singular-value figure and explorer read it: the same as each computing its own."""
    from gravalign.lessons import observability as lesson
    from gravalign.observability import smallest_singular_values

    lats = (0.0, 45.0, 90.0)
    pts = [(v, d, a) for v in ("paper", "derived") for d in (3, 2) for a in lats]
    grid = lesson.observability_grid(pts + pts[:2])  # repeated points are computed once
    assert list(grid) == pts
    shared = X.observability_explorer(variants=("paper", "derived"), dims=(3, 2), latitudes=lats, results=grid)
    assert shared.to_html() == obs.to_html()
    table = lesson.rank_table(latitudes=lats, variants=("paper", "derived"), grid=grid)
    assert table.markdown() == lesson.rank_table(latitudes=lats, variants=("paper", "derived")).markdown()
    two = ("paper", "derived")
    assert lesson.exact_table((0.0, 90.0), two, grid=grid).markdown() == lesson.exact_table((0.0, 90.0), two).markdown()
    sv = lesson.smallest_from_grid(grid, "paper", 3, (0.0, 45.0))
    np.testing.assert_array_equal(sv, smallest_singular_values(ga.Experiment.paper(), (0.0, 45.0)))
    with pytest.raises(ValueError, match="not in the grid"):
        lesson.smallest_from_grid(grid, "paper", 3, (30.0,))
    with pytest.raises(ValueError, match="they lack"):
        X.observability_explorer(variants=("paper",), dims=(3,), latitudes=(30.0,), results=grid)
    low = lesson.observability_grid(pts[:1], dps=30)
    with pytest.raises(ValueError, match="50 digits"):
        X.observability_explorer(variants=("paper",), dims=(3,), latitudes=(0.0,), results=low)
    with pytest.raises(ValueError, match="lacks"):
        lesson.rank_table(latitudes=(30.0,), grid=grid)


@pytest.mark.parametrize(
    "call",
    [
        lambda L: L.observability_grid("x"),
        lambda L: L.observability_grid([]),
        lambda L: L.observability_grid([("paper", 3)]),
        lambda L: L.observability_grid([("paper", "three", 0.0)]),
        lambda L: L.observability_grid([("paper", 2.5, 0.0)]),
        lambda L: L.observability_grid([("paper", 3, "north")]),
        lambda L: L.observability_grid([("nope", 3, 0.0)]),
        lambda L: L.rank_table(grid="x"),
        lambda L: L.exact_table((0.0,), grid=[1]),
        lambda L: L.smallest_from_grid({"a": 1}, "paper", 3, [0.0]),
        lambda L: X.observability_explorer(results=[1]),
    ],
)
def test_observability_grid_refuses_what_it_cannot_read(call):
    from gravalign.lessons import observability as lesson

    with pytest.raises(ValueError, match="points|grid|results|variant"):
        call(lesson)
