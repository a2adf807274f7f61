"""A design answer that survives its error budget (issue #22): one case for every entry point,
every aid field reaching the filter, the solver's root checked through the ``filter`` entry point,
the margin and the headroom checked by runs built by hand, the attribution by removing the source,
the Gauss-Markov reference against its closed form and an augmented-state Monte Carlo."""

import json
import math

import numpy as np
import pytest

import gravalign as ga
from gravalign.aids import aided_prior
from gravalign.case import Case
from gravalign.cli import main
from gravalign.kalman import covariance_run, filter_data
from gravalign.realins import AidConfig, round_down, run_config, solve_attitude_sigma
from gravalign.rotation import model_schedule
from gravalign.units import ARCSEC

EXP = ga.Experiment.paper(h=60.0)  # a coarse step keeps the tests short; nothing here depends on it
ROT = "z180:30min"
HOURS = 6.0
TARGET = 1.2e-6


def hand_sigma_g(exp, aid, rotation=ROT, hours=HOURS):
    """sigma(g1..3) at the horizon from the model, prior and run put together by hand (no Case)."""
    m = model_schedule(exp, rotation, (aid,), variant="derived-gradient")
    P0 = aided_prior(exp, m.state_names, ga.Prior(), (aid,), variant="derived-gradient")
    run = covariance_run(m, P0, int(round(hours * 3600 / exp.h)))
    names = list(run.state_names)
    return np.array([run.sigma[-1, names.index(n)] for n in ("g1", "g2", "g3")])


def cli_filter_sigma_g(capsys, aid, rotation=ROT, hours=HOURS):
    rc = main(
        [
            "filter",
            "--variant",
            "derived-gradient",
            "--h",
            "60",
            "--hours",
            str(hours),
            "--aid",
            aid,
            "--rotation",
            rotation,
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    return np.array([out["sigma"][-1][out["state_names"].index(n)] for n in ("g1", "g2", "g3")]), out


@pytest.mark.parametrize(
    "extra",
    [
        ":tie=0.1arcsec",
        ":mount=5arcsec",
        ":markov=0.2arcsec/1h",
        ":tie=0.05arcsec:mount=3arcsec:markov=0.1arcsec/30min",
    ],
)
def test_every_aid_field_reaches_every_entry_point(capsys, extra):
    spec = f"attitude:1.5arcsec{extra}"
    aid = ga.aids.parse_aid(spec)
    ref = hand_sigma_g(EXP, aid)
    plain = hand_sigma_g(EXP, ga.aids.parse_aid("attitude:1.5arcsec"))
    assert np.max(np.abs(ref / plain - 1)) > 1e-3  # the field matters here
    via_config = run_config(EXP, "derived-gradient", AidConfig("", ROT, (spec,)), HOURS)[2]
    names = list(via_config.state_names)
    assert np.allclose([via_config.sigma[-1, names.index(n)] for n in ("g1", "g2", "g3")], ref, rtol=1e-12)
    case = Case(exp=EXP, rotation=ROT, aids=(spec,), hours=HOURS)
    assert np.allclose(case.run().sigma_g, ref, rtol=1e-12)
    cli, out = cli_filter_sigma_g(capsys, spec)
    assert np.allclose(cli, ref, rtol=1e-12)
    assert out["setup"]["aids"] == [aid.label]
    # the solver keeps the field: its run at a chosen reference sigma equals the hand-built one
    sol = solve_attitude_sigma(case=case, target=TARGET, attribute=False)
    assert sol.setup["aids"] == [aid.label]
    chk = sol.inside if sol.reachable else sol.floor  # a run the solver made
    hand_in = hand_sigma_g(
        EXP, ga.aids.Aid("attitude", chk.attitude_sigma, aid.bias, aid.mount, aid.markov, aid.markov_tau)
    )
    assert np.allclose(chk.sigma_g, hand_in, rtol=1e-10)


def test_solver_root_checked_through_the_filter_entry_point(capsys):
    spec = "attitude:1arcsec:mount=5arcsec"
    sol = solve_attitude_sigma(case=Case(exp=EXP, rotation=ROT, aids=(spec,), hours=HOURS), target=TARGET)
    plain = solve_attitude_sigma(
        case=Case(exp=EXP, rotation=ROT, aids=("attitude:1arcsec",), hours=HOURS), target=TARGET
    )
    assert (
        sol.reachable and sol.attitude_sigma < 0.99 * plain.attitude_sigma
    )  # the mount costs (2.5 % here, 12 % at 24 h, h = 20 s)
    for f, meets in ((0.99, True), (1.01, False)):
        g, _ = cli_filter_sigma_g(capsys, f"attitude:{sol.attitude_sigma * f!r}rad:mount=5arcsec")
        assert bool(g.max() <= TARGET) is meets
    # z180 never reverses the vertical instrument axis: the vertical mount acts as a tie on beta3
    # and feeds g1 -- removing the mount gives back a share of sigma(g1)^2
    assert sol.limiting == "g1" and sol.removal_share["mount"] > 0.02  # 0.046 here, 0.20 at 24 h


def test_stated_answer_rounds_down():
    for s in (1.5845369 * ARCSEC, 0.999999 * ARCSEC, 12.3456 * ARCSEC, 1e-3 * ARCSEC):
        r = round_down(s)
        assert r <= s and r / s > 0.99
        assert len(f"{r / ARCSEC:.10g}".replace(".", "").lstrip("0")) <= 3


@pytest.fixture(scope="module")
def robust():
    case = Case(exp=EXP, rotation="z180x180:30min", aids=("attitude:1arcsec:mount=5arcsec",), hours=HOURS)
    return case, solve_attitude_sigma(case=case, target=TARGET, margin=0.1, headroom=True)


def scaled_by_hand(f, s_ref, mount=5 * ARCSEC, fg=1.0, fa=1.0, fq=1.0, fm=1.0):
    """The experiment and the reference with every stated error scaled by hand (no Case.scaled)."""
    exp = EXP.replace(sig_v=5e-9 * f * fg, sig_f=1e-6 * f * fa, sigma_q=0.1 * f * fq)
    return exp, ga.aids.Aid("attitude", s_ref, mount=mount * f * fm)


def test_margin_meets_with_every_error_grown(robust):
    case, sol = robust
    assert sol.reachable and sol.margin == pytest.approx(0.1)
    exp, aid = scaled_by_hand(1.1, sol.stated_sigma)
    assert hand_sigma_g(exp, aid, "z180x180:30min").max() <= TARGET
    exp, aid = scaled_by_hand(1.1, sol.attitude_sigma * 1.01)
    assert hand_sigma_g(exp, aid, "z180x180:30min").max() > TARGET
    plain = solve_attitude_sigma(case=case, target=TARGET, attribute=False)
    assert plain.attitude_sigma > sol.attitude_sigma


@pytest.mark.parametrize("src,kw", [("gyro", "fg"), ("accelerometer", "fa"), ("gnss", "fq")])
def test_headroom_is_the_factor_one_source_may_grow(robust, src, kw):
    _, sol = robust
    k = sol.headroom[src]
    assert k > 1.1  # the margin of 10 % on everything leaves room on each
    if k >= 1e3:
        exp, aid = scaled_by_hand(1.0, sol.stated_sigma, **{kw: 1e3})
        assert hand_sigma_g(exp, aid, "z180x180:30min").max() <= TARGET
        return
    exp, aid = scaled_by_hand(1.0, sol.stated_sigma, **{kw: k})
    assert hand_sigma_g(exp, aid, "z180x180:30min").max() <= TARGET
    exp, aid = scaled_by_hand(1.0, sol.stated_sigma, **{kw: k * 1.01})
    assert hand_sigma_g(exp, aid, "z180x180:30min").max() > TARGET


def test_the_limit_is_the_source_whose_growth_breaks_the_design_first(robust):
    """The named limit, grown by its headroom x 1.01 alone, misses; every other source grown by that
    same factor alone still meets (it has more room) -- runs built by hand, not by Case.scaled."""
    _, sol = robust
    room = {k: v for k, v in sol.headroom.items() if k != "reference"}
    lim = sol.limiting_source
    assert lim == min(room, key=room.get) and room[lim] < 1e3
    kws = {"gyro": "fg", "accelerometer": "fa", "gnss": "fq", "mount": "fm"}
    k = room[lim] * 1.01
    exp, aid = scaled_by_hand(1.0, sol.stated_sigma, **{kws[lim]: k})
    assert hand_sigma_g(exp, aid, "z180x180:30min").max() > TARGET
    for src in room:
        if src != lim and room[src] > k * 1.01:
            exp, aid = scaled_by_hand(1.0, sol.stated_sigma, **{kws[src]: k})
            assert hand_sigma_g(exp, aid, "z180x180:30min").max() <= TARGET
    assert sol.knife_edge is (room[lim] < 1.1)
    assert f"its limit is {lim}" in sol.note


def test_knife_edge_without_headroom_is_evaluated_not_assumed():
    """Without the headroom, knife_edge comes from one run per source at x1.1 (True for z180 here:
    sigma(g3) sits at sigma^f), and the limit is not named; with attribute=False it is None."""
    case = Case(exp=EXP, rotation="z180:30min", hours=HOURS)
    sol = solve_attitude_sigma(case=case, target=1e-6)
    assert sol.limiting_source is None and "not found" in sol.limiting_reason
    for src in ("gyro", "accelerometer", "gnss"):
        grown = hand_sigma_g(
            scaled_by_hand(
                1.0, sol.stated_sigma, mount=0.0, **{{"gyro": "fg", "accelerometer": "fa", "gnss": "fq"}[src]: 1.1}
            )[0],
            ga.aids.Aid("attitude", sol.stated_sigma),
            "z180:30min",
        )
        assert (src in sol.knife_edges) is bool(grown.max() > 1e-6)
    assert sol.knife_edge is bool(sol.knife_edges)
    quick = solve_attitude_sigma(case=case, target=1e-6, attribute=False)
    assert quick.knife_edge is None and quick.as_dict()["knife_edge"] is None


def test_deprecated_attribution_warns_with_the_new_spelling():
    sol = solve_attitude_sigma(case=Case(exp=EXP, rotation=ROT, hours=HOURS), target=TARGET)
    with pytest.warns(DeprecationWarning, match="removal_share"):
        assert sol.attribution == sol.removal_share


def test_knife_edge_is_said(capsys):
    # z180, no margin: sigma(g3) sits at the accelerometers' floor, just under a 0.1 mGal target
    rc = main(
        ["design", "--rotation", "z180:30min", "--h", "60", "--hours", "6", "--target", "1e-6", "--headroom", "--json"]
    )
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["setup"]["variant"] == "derived-gradient"
    if out["reachable"]:
        assert out["knife_edge"] is True and "knife edge" in out["note"]
        assert min(v for k, v in out["headroom"].items() if k != "reference") < 1.1


def test_tie_out_of_reach_names_the_tie():
    case = Case(exp=EXP, rotation="z180x180:30min", aids=("attitude:1arcsec:tie=0.1arcsec",), hours=HOURS)
    sol = solve_attitude_sigma(case=case, target=1e-6)
    assert not sol.reachable and sol.limiting_source == "tie"
    assert sol.limiting in ("g1", "g2")
    # removing the tie by hand: the floor falls by the reported share
    i = ("g1", "g2", "g3").index(sol.limiting)
    g = hand_sigma_g(EXP, ga.aids.Aid("attitude", 1e-12, 0.1 * ARCSEC * 1e-3), "z180x180:30min")
    assert sol.removal_share["tie"] == pytest.approx(1 - g[i] ** 2 / sol.floor.sigma_g[i] ** 2, abs=1e-9)


def test_loose_target_is_flagged_as_the_prior():
    sol = solve_attitude_sigma(case=Case(exp=EXP, hours=HOURS), target=2e-5)
    assert sol.attitude_sigma == 1.0 and sol.prior == "independent"
    assert sol.prior_limited["g1"] and sol.limiting_source == "prior" and "rests on the prior" in sol.note


def test_markov_reference_discretisation_closed_form():
    tau, sg = 1800.0, 0.1 * ARCSEC
    dm = ga.discrete_model(
        EXP, aids=[ga.aids.Aid("attitude", ARCSEC, markov=sg, markov_tau=tau)], variant="derived-gradient"
    )
    n = list(dm.state_names)
    for c in ("ca1", "ca2", "ca3"):
        i = n.index(c)
        assert dm.Phi[i, i] == pytest.approx(math.exp(-EXP.h / tau), rel=1e-13)
        assert dm.Qd[i, i] == pytest.approx(sg**2 * (1 - math.exp(-2 * EXP.h / tau)), rel=1e-10)
        assert np.count_nonzero(dm.Phi[i]) == 1  # decoupled from everything else
    assert ga.aids.parse_aid("attitude:1arcsec:markov=0.1arcsec/1h").markov_tau == 3600.0


def test_markov_reference_against_an_augmented_state_monte_carlo():
    """The filter with the Gauss-Markov states against truths drawn here: the 18-state truth of the
    plain model, its J from H, the reference's correlated error as an AR(1) drawn by this test;
    the normalised errors of g must be N(0, 1)."""
    exp = ga.Experiment.paper(h=60.0)
    tau, sm = 1800.0, 2 * ARCSEC
    aid = ga.aids.Aid("attitude", 0.5 * ARCSEC, markov=sm, markov_tau=tau)
    dm = ga.discrete_model(exp, aids=[aid], variant="derived-gradient")
    plain = ga.discrete_model(exp, aids=[ga.aids.Aid("attitude", 0.5 * ARCSEC)], variant="derived-gradient")
    P0 = aided_prior(exp, dm.state_names, ga.Prior(), (aid,), variant="derived-gradient")
    K, runs = 120, 300
    run = covariance_run(dm, P0, K, keep=True)
    rng = np.random.default_rng(22)
    n0 = plain.Phi.shape[0]
    P0p = P0[:n0, :n0]
    w, V = np.linalg.eigh(plain.Qd)
    Sq = V * np.sqrt(np.clip(w, 0, None))
    w0, V0 = np.linalg.eigh(P0p)
    S0 = V0 * np.sqrt(np.clip(w0, 0, None))
    wr, Vr = np.linalg.eigh(plain.R)
    Sr = Vr * np.sqrt(np.clip(wr, 0, None))
    gi = [list(dm.state_names).index(n) for n in ("g1", "g2", "g3")]
    phi = math.exp(-exp.h / tau)
    nees = []
    for _ in range(runs):
        x = S0 @ rng.standard_normal(n0)
        c = sm * rng.standard_normal(3)
        J = np.empty((K + 1, plain.H.shape[0]))
        xs = [x]
        J[0] = plain.H @ x + Sr @ rng.standard_normal(len(wr))
        J[0, 6:9] += c
        for k in range(1, K + 1):
            x = plain.Phi @ x + Sq @ rng.standard_normal(n0)
            c = phi * c + sm * math.sqrt(1 - phi**2) * rng.standard_normal(3)
            J[k] = plain.H @ x + Sr @ rng.standard_normal(len(wr))
            J[k, 6:9] += c
            xs.append(x)
        xhat = filter_data(dm, run, J)
        e = xhat[-1, gi] - xs[-1][9:12]
        nees.append(e / run.sigma[-1, gi])
    z = np.array(nees)
    # mean of z^2 per component: chi^2 with `runs` dof / runs, 99.9 % interval ~ 1 +- 3.3 sqrt(2/runs)
    band = 3.3 * math.sqrt(2 / runs)
    assert np.all(np.abs(np.mean(z**2, axis=0) - 1) < band), np.mean(z**2, axis=0)
    # the same data through a filter that ignores the correlation is overconfident on some component
    run_w = covariance_run(plain, P0p, K, keep=True)
    assert np.all(run_w.sigma[-1, 9:12] < run.sigma[-1, gi])


def test_truth_nees_over_seeds():
    from scipy.stats import chi2

    from gravalign.realins import TRUTH_CASES, truth_nees

    exp = ga.Experiment.paper(h=60.0)
    c = TRUTH_CASES["tilt-flip-att1"]
    ok = truth_nees(exp, c.variant, c.gravity, c.config, 1.0, seeds=12, names=("g1", "g3", "beta2"))
    assert ok.interval == pytest.approx((chi2.ppf(0.005, 12) / 12, chi2.ppf(0.995, 12) / 12))
    assert len(set(ok.seeds)) == 12 and all(ok.consistent.values()), ok.mean_z2
    c = TRUTH_CASES["gradient-gnss"]  # gravity at the computed position: open vertical channel
    var, grav, cfg = c.variant, c.gravity, c.config
    bad = truth_nees(exp, var, grav, cfg, 2.0, seeds=4, names=("g3",))
    assert not bad.consistent["g3"] and bad.mean_z2["g3"] > 10
    with pytest.raises(ValueError, match="names must be states"):
        truth_nees(exp, var, grav, cfg, 1.0, seeds=2, names=("zz",))
