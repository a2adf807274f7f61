"""Estimate against measured time of a few runs, on this machine, now (run on demand; asserts nothing).

The estimates (each beside its work: gravalign.kalman.estimate_run, gravalign.conditioning.estimate_cost,
gravalign.observability.estimate_gramian) are what the refusals and the progress lines use; issue #18
asks them to agree with measured runs within 2x.  Each row: the estimate (the calibration it
triggers is timed apart), the measured wall time of the same call, and measured / estimate.
The last rows (issue #23) are whole commands of the command line, each estimated by the command
itself (the estimate it refuses beyond CLI_TIME_LIMIT_SECONDS) and timed as a whole, import
excluded: filter, conditioning (one with the restart at more digits), design, figures.
``--cli`` runs only those.
"""

import contextlib
import io
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import gravalign as ga  # noqa: E402
from gravalign import working_digits
from gravalign.conditioning import condition_curve, estimate_cost
from gravalign.kalman import estimate_run
from gravalign.observability import estimate_gramian, gramian_observability


def row(label, estimate, run):
    t = time.perf_counter()
    est = estimate()
    t_est = time.perf_counter() - t
    t = time.perf_counter()
    run()
    meas = time.perf_counter() - t
    print(
        f"{label:<48s} estimate {est:8.2f} s  measured {meas:8.2f} s  ratio {meas / est:5.2f}  "
        f"(estimating took {t_est:.2f} s)",
        flush=True,
    )
    return meas / est


def cli_row(*argv):
    """One command in-process: its own estimate (what it announces or would refuse beyond) and
    the measured time of the whole command."""
    import gravalign.cli as cli

    seen = []
    announce = cli._announce
    cli._announce = lambda label, seconds: seen.append(seconds)
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()) as err:
            t = time.perf_counter()
            rc = cli.main(list(argv))
            meas = time.perf_counter() - t
    finally:
        cli._announce = announce
    if rc != 0 or not seen:
        print(f"{' '.join(argv):<48s} exit {rc}: {err.getvalue().strip()[-200:]}")
        return None
    est = seen[0]
    print(f"{' '.join(argv):<48s} estimate {est:8.2f} s  measured {meas:8.2f} s  ratio {meas / est:5.2f}", flush=True)
    return meas / est


def cli_rows():
    ratios = []
    with tempfile.TemporaryDirectory() as d:
        for argv in (
            ("filter", "--hours", "24"),
            ("filter", "--hours", "200"),
            ("filter", "--hours", "48", "--h", "5"),
            ("conditioning", "--N", "2:3000"),
            ("conditioning", "--N", "2:8000:50"),
            ("conditioning", "--N", "2:2000", "--dps", "100"),
            ("design", "--hours", "6"),
            ("figures", "--out", os.path.join(d, "f"), "--hours", "2", "--N", "300"),
        ):
            r = cli_row(*argv)
            if r is not None:
                ratios.append(r)
    return ratios


def main():
    if "--cli" in sys.argv:
        ratios = cli_rows()
        print(f"measured / estimate: min {min(ratios):.2f}, max {max(ratios):.2f} (target: within [0.5, 2])")
        return
    exp = ga.Experiment.paper()
    dm = ga.discrete_model(exp)
    P0 = ga.Prior().covariance(exp, dm.state_names)
    ratios = []
    for form, keep, steps in (
        ("sqrt", False, 4320),
        ("sqrt", True, 4320),
        ("joseph", False, 4320),
        ("conventional", False, 400),
        ("mp50", False, 200),
        ("mp200", False, 50),
    ):
        ratios.append(
            row(
                f"covariance_run {form} keep={keep} K={steps}",
                lambda: estimate_run(18, 6, steps, form, keep)[0],
                lambda: ga.kalman.covariance_run(dm, P0, steps, form=form, keep=keep),
            )
        )
    sched = ga.rotation.model_schedule(exp, "z90:30min")
    ratios.append(
        row(
            "covariance_run sqrt, z90:30min schedule, K=4320",
            lambda: estimate_run(18, 6, 4320, "sqrt", False)[0],
            lambda: ga.kalman.covariance_run(sched, P0, 4320),
        )
    )
    for Ns in (list(range(2, 501)), list(range(2, 2001, 10)), list(range(2, 12001, 2000))):
        ratios.append(
            row(
                f"condition_curve N = 2..{Ns[-1]} ({len(Ns)} values), dps 50",
                lambda: estimate_cost(Ns, 50),
                lambda: condition_curve(exp, N=Ns),
            )
        )
    for rot, periods in (("z180:1h", 1), ("z180:1h", 20), ("z180x180:1h", 10)):
        n_or = len(ga.rotation.parse_rotation(rot).matrices)
        ratios.append(
            row(
                f"gramian_observability {rot} periods={periods}",
                lambda: estimate_gramian(n_or, periods, working_digits(50))[0],
                lambda: gramian_observability(exp, rotation=rot, periods=periods),
            )
        )
    ratios += cli_rows()
    print(f"measured / estimate: min {min(ratios):.2f}, max {max(ratios):.2f} (target: within [0.5, 2])")


if __name__ == "__main__":
    from _cli import parse

    parse(__doc__, flags=[("--cli", "only the whole commands of the command line")])
    main()
