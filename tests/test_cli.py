"""The command line prints the documented JSON."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import gravalign as ga
from gravalign.cli import main


def cli_json(*args):
    r = subprocess.run([sys.executable, "-m", "gravalign", *args, "--json"], capture_output=True, text=True, check=True)
    return json.loads(r.stdout)


def test_model_json_matches_library():
    out = cli_json(
        "model",
        "--latitude",
        "30",
        "--variant",
        "derived",
        "--dims",
        "3",
        "--json",
        "--radius",
        "6378137",
        "--earth-rate",
        "7.2921151467e-5",
    )
    e = ga.Experiment.paper(latitude=30, variant="derived", radius=6378137, earth_rate=7.2921151467e-5)
    m = ga.continuous_model(e)
    assert set(out) >= {"F", "H", "R", "state_names"}
    assert out["state_names"] == list(ga.state_names(3))
    np.testing.assert_array_equal(np.array(out["F"]), m.F)
    np.testing.assert_array_equal(np.array(out["H"]), m.H)
    np.testing.assert_array_equal(np.array(out["R"]), m.R)


def test_model_json_2d():
    out = cli_json("model", "--dims", "2", "--json")
    assert np.array(out["F"]).shape == (14, 14)
    assert np.array(out["H"]).shape == (4, 14)


def test_variants_json_lists_every_variant():
    out = cli_json("variants", "--json")
    assert [v["name"] for v in out] == list(ga.VARIANTS)
    assert all(v["description"] for v in out)


# ------------------------------------------------------------------ issue #10: the command line

LEAKS = (
    "Traceback",
    "man_exp",
    "Numerical result out of range",
    "Eigenvalues did not converge",
    "invalid literal",
    "got 20020",
    "got 10020",
)


def run_main(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize(
    "argv,needle",
    [
        (("conditioning", "--h", "1e300", "--N", "2,5"), "h must lie in [0.001, 86400.0]"),  # was man_exp
        (("filter", "--sigma0", "dq=1e300", "--hours", "1"), "sigma0[dq] must lie in [0.0, 10000000.0]"),  # errno 34
        (("filter", "--earth-rate", "1e300", "--hours", "1"), "earth_rate must lie in [1e-07, 0.001]"),  # LAPACK
        (("filter", "--radius", "1e300", "--hours", "1"), "radius must lie in"),
        (("filter", "--form", "mp\u00b2", "--hours", "0.1"), "form must be one of"),  # int('²')
        (("observability", "--dps", "5000"), "dps must lie in [30, 2000] decimal digits, got 5000"),  # 'got 10020'
        (("conditioning", "--dps", "10000", "--N", "2,3"), "dps must lie in [16, 2000] decimal digits, got 10000"),
        (("observability", "--tau", "1e8"), "tau must lie in ["),
        (("observability", "--tau", "1e300"), "tau must lie in ["),
        (("filter", "--every", "-1", "--hours", "1"), "every must lie in [0, inf], got -1"),
        (("filter", "--form", "bogus", "--hours", "1"), "form must be one of"),
        (("variants", "--latitude", "100"), "latitude must lie in [-90.0, 90.0]"),
        (("variants", "--dims", "4"), "dims must be 2 or 3"),
        (("conditioning", "--N", "2:10:0"), "N must be 'a:b', 'a:b:step' (step >= 1)"),
        (("conditioning", "--N", "99999999999"), "N must lie in [2, 1000000]"),
        (("observability", "--rotation", "z180:30min", "--tau", "1e8"), "tau does not apply"),  # was ignored
    ],
)
def test_bad_values_are_refused_naming_the_parameter(capsys, argv, needle):
    rc, out, err = run_main(capsys, *argv)
    assert rc == 2 and out == ""
    assert needle in err and err.startswith("error: ") and len(err.strip().splitlines()) == 1
    assert not any(leak in err for leak in LEAKS)


# Each run is over the time limit by far more than machines differ (4x and more): 1000 h at
# 1000 digits, the earlier case, was estimated at 3050 s on a fast machine, under the 3600 s
# limit, and then ran for real; 20000 h is estimated at ~18 h there, N up to 1e6 at ~17 h.
@pytest.mark.parametrize(
    "argv,needle",
    [
        (("filter", "--hours", "1e9"), "hours = 1e+09"),
        (("filter", "--hours", "1e300"), "hours = 1e+300"),
        (("filter", "--hours", "20000", "--form", "mp1000"), "hours = 20000"),
        (("conditioning", "--N", "2:1000000"), "N up to 1000000"),
    ],
)
def test_runs_this_machine_cannot_do_are_refused_with_the_estimate(capsys, argv, needle):
    rc, out, err = run_main(capsys, *argv)  # how fast it answers: bench/refusals.py
    assert rc == 2 and out == ""
    assert needle in err and "estimated" in err and "limits are" in err
    assert not any(leak in err for leak in LEAKS)


def test_progress_is_shown_on_stderr_and_stdout_stays_json(capsys):
    rc, out, err = run_main(capsys, "filter", "--hours", "2", "--json")
    assert rc == 0 and "filter cycle: 360/360" in err
    json.loads(out)
    rc, out, err = run_main(capsys, "conditioning", "--N", "2:41", "--json")
    assert rc == 0 and "conditioning N: 40/40" in err
    assert json.loads(out)["N"] == list(range(2, 42))


def test_ctrl_c_in_process_gives_130_and_one_line(capsys, monkeypatch):
    import gravalign.cli as cli

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setitem(cli.SUBCOMMANDS, "model", (interrupted,) + cli.SUBCOMMANDS["model"][1:])
    rc, out, err = run_main(capsys, "model")
    assert rc == 130 and out == "" and err.startswith("interrupted:") and len(err.strip().splitlines()) == 1


def test_ctrl_c_stops_a_long_run_cleanly():
    """A real SIGINT during a long conditioning run: exit 130, one line, no traceback."""
    p = subprocess.Popen(
        [sys.executable, "-m", "gravalign", "conditioning", "--N", "2:20000:1000"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 60
    line = ""
    while time.time() < deadline and "estimated" not in line:  # the run has started
        line = p.stderr.readline()
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert out == "" and "Traceback" not in err and err.strip().splitlines()[-1].startswith("interrupted:")


def test_filter_with_all_zero_prior_sigmas_runs_in_every_form(capsys):
    """--sigma0 all zeros (a rank-deficient prior; the sqrt form once failed with a broadcasting
    error): the square-root form agrees with the Arb reference (different algorithm, 50 digits)."""
    res = {}
    for form in ("sqrt", "mp50"):
        rc, out, err = run_main(
            capsys, "filter", "--hours", "1", "--form", form, "--sigma0", "dq=0,dp=0,beta=0,g=0,v=0,f=0", "--json"
        )
        assert rc == 0, err
        res[form] = np.array(json.loads(out)["sigma"], dtype=float)
    assert np.all(res["sqrt"] >= 0) and np.all(np.isfinite(res["sqrt"]))
    # a state with zero prior and no process noise (g) is known exactly: sigma 0 in the reference,
    # round-off (~1e-11 m/s^2) in float64; absolute tolerance 1e-7 of the default prior sigma
    e = ga.Experiment.paper()
    scale = np.sqrt(np.diag(ga.Prior().covariance(e, ga.state_names(3))))
    assert np.all(np.abs(res["sqrt"] - res["mp50"]) <= 1e-4 * res["mp50"] + 1e-7 * scale)


def test_figures_refuses_before_computing_anything(capsys, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    for out_dir, needle in ((str(f), "exists and is not one"), ("/proc/gravalign-x", "cannot write into")):
        rc, out, err = run_main(capsys, "figures", "--out", out_dir, "--hours", "1", "--N", "5")
        assert rc == 2 and needle in err  # how fast: bench/refusals.py
    target = tmp_path / "figs"
    for argv, needle in (
        (("--hours", "1e9"), "hours = 1e+09"),
        (("--hours", "-1"), "hours must be > 0"),
        (("--N", "1"), "N must lie in [2, 100000]"),
        (("--latitude", "91"), "latitude must lie in"),
    ):
        rc, out, err = run_main(capsys, "figures", "--out", str(target), *argv)
        assert rc == 2 and needle in err
        assert not target.exists()  # validated before writing anything


def test_figures_passes_the_common_options_to_the_experiment(capsys, monkeypatch, tmp_path):
    import gravalign.figures as gallery

    seen = {}

    def fake(out, hours, N, exp, progress, extras):
        seen.update(exp=exp, hours=hours, N=N, extras=extras)
        return []

    monkeypatch.setattr(gallery, "write_figures", fake)
    rc, out, err = run_main(
        capsys,
        "figures",
        "--out",
        str(tmp_path),
        "--latitude",
        "30",
        "--radius",
        "6378137",
        "--earth-rate",
        "7.3e-5",
        "--dims",
        "2",
        "--variant",
        "derived",
        "--N",
        "7",
    )
    assert rc == 0
    e = seen["exp"]
    assert (e.site.latitude, e.site.radius, e.site.earth_rate, e.dims, e.variant) == (
        30.0,
        6378137.0,
        7.3e-5,
        2,
        "derived",
    )
    assert seen["N"] == 7


def test_a_reader_that_closes_stdout_early_gets_no_traceback():
    """``python -m gravalign filter ... | head -c 100``: the output (1.7 MB here) does not fit the
    pipe, the reader closes it after 100 bytes; the command stops quietly with 141."""
    p = subprocess.Popen(
        [sys.executable, "-m", "gravalign", "filter", "--hours", "24", "--every", "1", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    head = p.stdout.read(100)
    p.stdout.close()  # as head -c 100 does
    err = p.stderr.read().decode()
    rc = p.wait(timeout=120)
    assert head.startswith(b'{"t": [0.0, 20.0')
    assert "Traceback" not in err and "BrokenPipeError" not in err and "Exception ignored" not in err, err
    if rc == 0 and not _closed_pipe_raises():
        pytest.skip(
            "this machine's kernel accepts writes into a pipe whose reader closed (no EPIPE): nothing to handle"
        )
    assert rc == 141


def _closed_pipe_raises() -> bool:
    """Whether a write of 8 MB into a pipe whose reader has closed raises BrokenPipeError here."""
    code = (
        "import sys\ntry:\n    sys.stdout.write('x' * 8_000_000); sys.stdout.flush(); print('ok', file=sys.stderr)\n"
        "except BrokenPipeError:\n    print('epipe', file=sys.stderr)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.read(10)
    p.stdout.close()
    err = p.stderr.read().decode()
    p.wait(timeout=60)
    return "epipe" in err


def test_json_flag_chooses_json_and_the_default_is_a_readable_summary(capsys):
    rc, out, err = run_main(capsys, "filter", "--hours", "1")
    assert rc == 0 and not out.lstrip().startswith("{")
    assert "form: sqrt" in out and "final sigma (SI) at t = 3600 s:" in out
    rc, js, err = run_main(capsys, "filter", "--hours", "1", "--json")
    d = json.loads(js)
    g2 = d["sigma"][-1][d["state_names"].index("g2")]
    final = out.split("final sigma (SI) at t = 3600 s:")[1]
    line = next(ln for ln in final.splitlines() if ln.strip().startswith("g2:"))
    assert float(line.split(":")[1]) == pytest.approx(g2, rel=1e-5)  # the summary shows 6 digits


@pytest.mark.parametrize(
    "variant,realisable,needle",
    [("paper", False, "not the flow"), ("derived", False, "no INS can"), ("derived-gradient", True, "can implement")],
)
def test_filter_says_which_model_it_ran_and_whether_an_ins_can_implement_it(capsys, variant, realisable, needle):
    rc = main(["filter", "--variant", variant, "--hours", "0.1", "--h", "60", "--json"])
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert rc == 0 and out["model"]["variant"] == variant and out["model"]["realisable"] is realisable
    assert needle in out["model"]["note"]
    assert ("note: " in cap.err) is (not realisable)
