"""Observability claims of the paper, tested against closed forms and independent paths."""

import warnings

import numpy as np
import pytest
import scipy.linalg

import gravalign as ga
from gravalign import fixed_base_vectors, pythagorean_latitude, skew
from gravalign.observability import PoleWarning, exact_rank, observability


def quiet(exp, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PoleWarning)
        return observability(exp, **kw)


@pytest.mark.parametrize("lat", [45.0, 0.0, -30.0, 89.0])
def test_paper_3d_full_rank_away_from_pole(lat):
    r = quiet(ga.Experiment.paper(latitude=lat))
    assert r.rank == 18 and all(r.g_estimable.values())


@pytest.mark.parametrize("lat", [90.0, -90.0])
def test_pole_reports_loss_explicitly(lat):
    with pytest.warns(PoleWarning, match="geographic pole"):
        r = observability(ga.Experiment.paper(latitude=lat))
    ex = exact_rank(ga.Experiment.paper(latitude=lat))
    assert r.rank == ex.rank < 18 and len(r.null_space) == 18 - ex.rank
    assert all(r.g_estimable.values())


LATS_EXACT = [0.0, pythagorean_latitude(4, 3), -pythagorean_latitude(24, 7), 90.0]


@pytest.mark.parametrize("variant", ["paper", "derived", "derived-tilt", "derived-gradient"])
@pytest.mark.parametrize("dims", [3, 2])
def test_numerical_rank_equals_exact_rational_rank(variant, dims):
    """Independent proof: exact rational Krylov rank (sympy) at latitudes with rational cos, sin."""
    for lat in LATS_EXACT:
        e = ga.Experiment.paper(latitude=lat, variant=variant, dims=dims)
        assert quiet(e).rank == exact_rank(e).rank, (variant, dims, lat)


def test_exact_pole_null_space_is_the_physical_one():
    """At the pole p = 0: tilt + position pairs, azimuth, and all three gyro errors."""
    ns = exact_rank(ga.Experiment.paper(latitude=90.0)).null_space
    assert {"dq2": "6371000", "beta1": "1"} in ns and {"dq1": "-6371000", "beta2": "1"} in ns
    assert {"beta3": "1"} in ns and {"v1": "1"} in ns and {"v2": "1"} in ns and {"v3": "1"} in ns


def test_exact_precision_rejects_irrational_latitudes():
    with pytest.raises(ValueError, match="no rational cosine and sine"):
        exact_rank(ga.Experiment.paper(latitude=45.0))


def test_rank_does_not_depend_on_digits():
    for var in ("paper", "derived"):
        e = ga.Experiment.paper(variant=var, latitude=33.0)
        assert quiet(e, dps=40).rank == quiet(e, dps=80).rank


@pytest.mark.parametrize("var,lat", [("paper", 90.0), ("derived", 45.0), ("derived-tilt", 10.0)])
def test_null_vectors_give_zero_residuals(var, lat):
    """Independent path: H expm(F t) x = 0 for every reported null vector, t up to a day."""
    e = ga.Experiment.paper(variant=var, latitude=lat)
    r = quiet(e)
    m = ga.continuous_model(e)
    assert r.null_space
    for vec in r.null_space:
        x = np.array([vec.get(nm, 0.0) for nm in m.state_names])
        for t in (300.0, 7200.0, 86400.0):
            E = scipy.linalg.expm(m.F * t)
            y = m.H @ E @ x
            # measured against the sizes of the terms summed, |H| |E| |x|: the vector is rounded
            # to double, and expm(F t) carries it through lever arms up to R = 6.4e6 m and, in the
            # tilt variant, through the unstable vertical channel (growth e^(t/tau), tau ~ 10 min),
            # which multiplies that rounding in E x; a vector not in the null space gives O(1)
            # (the control below).  Seen: at most 4.4e-11 (derived-tilt, 10 deg, 24 h, AMD EPYC);
            # the former scale |H| |E x| ignored that growth and reached 1.2e-6 there.
            scale = (np.abs(m.H) @ (np.abs(E) @ np.abs(x))).max()
            assert np.abs(y).max() <= 1e-9 * scale
        # control: a generic perturbation of the vector is seen at once
        xr = x + 0.1 * np.abs(x).max() * np.sign(np.arange(m.n) % 3 - 1)
        P = scipy.linalg.expm(m.F * 7200.0)
        assert np.abs(m.H @ P @ xr).max() > 1e4 * np.abs(m.H @ P @ x).max()


def test_derived_unobservable_direction_closed_form():
    """Rotation of the whole INS solution about the Earth's axis (beta || w, dq = q x beta,
    dp = -W beta, g = (w x p) x beta) is invisible to consistent residuals: g1 not estimable."""
    e = ga.Experiment.paper(variant="derived", latitude=52.0)
    m = ga.continuous_model(e)
    w, q, p = fixed_base_vectors(e)
    beta = w / np.linalg.norm(w)
    W = skew(np.cross(q, w))
    x = np.concatenate([np.cross(q, beta), -W @ beta, beta, np.cross(np.cross(w, p), beta), np.zeros(6)])
    for t in (0.0, 1000.0, 50000.0):
        y = m.H @ scipy.linalg.expm(m.F * t) @ x
        assert np.abs(y).max() < 1e-9 * np.linalg.norm(q) * np.linalg.norm(beta)
    # the same direction is *seen* by the printed model
    mp_ = ga.continuous_model(e.replace(variant="paper"))
    assert np.abs(mp_.H @ x).max() > 1.0
    r = quiet(e)
    assert r.rank == 16 and r.g_estimable == {"g1": False, "g2": True, "g3": True}


def test_consistency_identity_Hp_equals_HqF_minus_Omega_Hq():
    """J^p = dJ^q/dt - Omega J^q on noise-free data: holds for 'derived', fails for 'paper'."""
    for var, ok in (("derived", True), ("paper", False)):
        m = ga.continuous_model(ga.Experiment.paper(variant=var, latitude=40.0))
        w, _, _ = fixed_base_vectors(ga.Experiment.paper(latitude=40.0))
        Hq, Hp = m.H[:3], m.H[3:]
        lhs = Hq @ m.F - (-skew(w)) @ Hq
        assert np.allclose(lhs, Hp, rtol=1e-12, atol=1e-12 * np.abs(Hp).max()) == ok


def test_cli_observability_json():
    import json
    import subprocess
    import sys

    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "gravalign",
            "observability",
            "--latitude",
            "90",
            "--variant",
            "paper",
            "--dims",
            "3",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    d = json.loads(out.stdout)
    assert d["rank"] == exact_rank(ga.Experiment.paper(latitude=90.0)).rank and len(d["singular_values"]) == 18
    assert set(d["g_estimable"]) == {"g1", "g2", "g3"}
    assert all(isinstance(v, dict) for v in d["null_space"])


def test_paper_claim_proved_symbolically():
    """A maximal minor of the printed 3D model equals K cos^8(phi): rank 18 wherever cos != 0."""
    import sympy as sp

    from gravalign.observability import latitude_minor
    from gravalign.observability._exact import _exact_krylov

    e = ga.Experiment.paper()
    r = latitude_minor(e)
    assert r["rank"] == 18 and r["zeros_deg"] == [-90.0, 90.0]
    assert r["trig"]["sin_power"] == 0 and r["trig"]["cos_power"] == 8
    # independent check of the closed form at a point not used by the interpolation
    tv = sp.Rational(5, 7)
    O = _exact_krylov(e, tv)[0]
    idx = [ga.state_names(3).index(c) for c in r["cols"]]
    det = O.extract(r["rows"], idx).det(method="berkowitz")
    cos = (1 - tv**2) / (1 + tv**2)
    assert float(det) == pytest.approx(float(r["trig"]["constant"]) * float(cos) ** 8, rel=1e-6)


@pytest.mark.parametrize("variant,dims", [("paper", 2), ("derived", 3)])
def test_minor_zeros_are_where_exact_rank_drops(variant, dims):
    from gravalign.observability import latitude_minor

    e = ga.Experiment.paper(variant=variant, dims=dims)
    r = latitude_minor(e)
    assert set(r["zeros_deg"]) <= {-90.0, 0.0, 90.0}
    assert exact_rank(e.replace(latitude=pythagorean_latitude(4, 3))).rank == r["rank"]
    assert exact_rank(e.replace(latitude=90.0)).rank < r["rank"]


# ------------------------------------------------------------------ issue #10
@pytest.mark.parametrize("tau", [1e8, 1e300, 1e-8, 0.0, -1.0])
def test_time_scales_that_would_change_the_rank_are_refused(tau):
    """tau = 1e8 s once gave rank 12 at 45 deg, 1e300 rank 6: now refused, naming the range."""
    from gravalign.observability import tau_range

    lo, hi = tau_range(ga.Experiment.paper())
    assert hi == pytest.approx(1 / ga.Experiment.paper().site.earth_rate)
    with pytest.raises(ValueError, match=r"tau must lie in \["):
        observability(ga.Experiment.paper(), tau=tau)


@pytest.mark.parametrize(
    "variant,dims,lat",
    [
        ("paper", 3, 45.0),
        ("paper", 2, 90.0),
        ("derived", 3, 10.0),
        ("derived-gradient", 3, 30.0),
        ("derived-tilt", 2, -60.0),
    ],
)
def test_rank_does_not_depend_on_the_time_scale(variant, dims, lat):
    """Across the whole allowed range of tau the rank is the same, and equals the exact rational
    rank (sympy) at a nearby latitude with rational cos and sin (the rank is constant away from
    0 and the poles, see test_minor_zeros_are_where_exact_rank_drops)."""
    from gravalign.observability import tau_range

    e = ga.Experiment.paper(variant=variant, dims=dims, latitude=lat)
    lo, hi = tau_range(e)
    ranks = {observability(e, tau=t, dps=30, warn=False).rank for t in (lo, np.sqrt(lo * hi), hi)}
    exact_lat = 90.0 if lat == 90.0 else np.sign(lat) * pythagorean_latitude(4, 3)
    assert ranks == {exact_rank(e.replace(latitude=exact_lat)).rank}


def test_unresolvable_time_scales_get_more_digits_or_are_refused(monkeypatch):
    """Earth rate 1e-7 with gyro correlation 1 s: time scales 1e7 apart, beyond 30 digits (rank
    15 instead of 16) -- the cross-check with the block-balanced operator catches it, the
    computation is repeated with more digits and gives the exact rational rank; with the retry
    disabled it is refused instead of a wrong rank."""
    import gravalign.observability._krylov as obs

    e = ga.Experiment.paper(earth_rate=1e-7, lam_v=1.0, variant="derived", latitude=pythagorean_latitude(4, 3))
    r = observability(e, dps=30, warn=False)
    assert r.rank == exact_rank(e).rank == 16 and r.dps == 60
    monkeypatch.setattr(obs, "RETRY_DPS_MAX", 30)
    with pytest.raises(ValueError, match="the rank is not resolved at tau"):
        observability(e, dps=30, warn=False)


def test_smallest_singular_values_emit_no_warning_and_check_k():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # PoleWarning would fail the test
        s = ga.observability.smallest_singular_values(ga.Experiment.paper(), [90.0], k=2, dps=30)
    assert s.shape == (1, 2) and np.all(s >= 0)
    with pytest.raises(ValueError, match=r"k must lie in \[1, 18\]"):
        ga.observability.smallest_singular_values(ga.Experiment.paper(), [0.0], k=0)


@pytest.mark.parametrize(
    "kw,needle",
    [
        (dict(dps=29), "dps must lie in [30, 2000]"),
        (dict(dps=2001), "dps must lie in [30, 2000]"),
        (dict(dps=True), "dps must be an integer"),
        (dict(tau="1"), "tau must be a real number"),
        (dict(warn=1), "warn must be True or False"),
    ],
)
def test_observability_refuses_bad_arguments(kw, needle):
    with pytest.raises(ValueError) as ei:
        observability(ga.Experiment.paper(), **kw)
    assert needle in str(ei.value)


def test_observability_accepts_numpy_integer_digits():
    assert observability(ga.Experiment.paper(), dps=np.int64(30), warn=False).dps == 30


def test_gramian_krylov_in_arb_is_the_krylov_operator():
    """The Gramian's Krylov blocks, formed in Arb, are krylov_operator's rows (mpmath products of
    the same model at the same digits) to the working precision."""
    import mpmath

    from gravalign._arb import arb_context, arb_to_mpf
    from gravalign._precision import Precision
    from gravalign.observability import krylov_operator
    from gravalign.observability._gramian import _arb_krylov

    exp = ga.Experiment.paper(variant="derived-gradient", latitude=30.0)
    prec = Precision(120)
    m = ga.continuous_model(exp, prec, aids=("attitude:1arcsec:mount=5arcsec",))
    with mpmath.workdps(120), arb_context(120):
        tau = mpmath.mpf(1) / prec.num(exp.site.earth_rate)
        ref = krylov_operator(m.F, m.H, tau)
        got = _arb_krylov(m.F, m.H, tau)
        assert (got.nrows(), got.ncols()) == (len(ref), m.n)
        worst = max(
            abs(arb_to_mpf(got[i, j]) - ref[i][j]) / max(abs(x) for x in ref[i]) if any(ref[i]) else 0
            for i in range(len(ref))
            for j in range(m.n)
        )
    assert worst < mpmath.mpf(10) ** -100


def test_exact_null_space_is_sympys():
    """exact_rank's null space (python-flint RREF) is the basis sympy's Matrix.nullspace gives,
    on rank-deficient rational matrices and on the model's own Krylov matrix."""
    import sympy as sp

    from gravalign.observability._exact import _exact_krylov, _fmpq_mat, _rref_null_space

    rng = np.random.default_rng(3)
    mats = []
    for rows, cols, rank in ((6, 5, 3), (4, 7, 2), (5, 5, 5), (3, 4, 0)):
        A = rng.integers(-4, 5, (rows, rank)) @ rng.integers(-3, 4, (rank, cols)) if rank else np.zeros((rows, cols))
        mats.append(sp.Matrix(A.tolist()) / 3)
    mats.append(_exact_krylov(ga.Experiment.paper(latitude=90.0))[0])
    for M in mats:
        assert _rref_null_space(_fmpq_mat(M)) == [list(v) for v in M.nullspace()]
    assert _fmpq_mat(sp.Matrix([[sp.sqrt(2)]])) is None
