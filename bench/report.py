"""Benchmark of the design report (issue #32; run on demand: `python bench/report.py [--seeds N]`);
prints times and ratios measured in this run, asserts nothing.

Targets (issue #32, on two cores): a report without the Monte Carlo <= 60 s; a report with it
(100 seeds, 24 h) <= 5 min.  Measured here for the strategic-grade example at 45 deg, three
schedules (one of them reachable: its Monte Carlo runs, the other two are out of reach):

* the solves alone (``seeds=0``), serial;
* one 24-h seed of the nonlinear Monte Carlo against the closed-loop filter's share and against
  its declared estimate (``monte_carlo_cost``), to keep the estimate honest;
* the whole report with the Monte Carlo on the process pool, against the serial sum of its parts.
"""

import argparse
import pathlib
import time

from gravalign.case import _RUNS
from gravalign.realins import monte_carlo_cost, monte_carlo_point
from gravalign.report import datasheet_case, design_report, load_datasheet

SHEET = pathlib.Path(__file__).resolve().parents[1] / "gravalign" / "report" / "datasheets" / "strategic.toml"


def main(seeds: int) -> None:
    ds = load_datasheet(SHEET)
    _RUNS.clear()
    t = time.perf_counter()
    r0 = design_report(ds, 45.0, seeds=0)
    t_solve = time.perf_counter() - t
    print(f"report without Monte Carlo: {t_solve:.1f} s (target 60 s); {r0.headline}")
    reach = [k for k, d in r0.designs.items() if d["solution"]["reachable"]]
    case = datasheet_case(ds, 45.0).replace(rotation=reach[0] if reach else "z180x180:30min")
    monte_carlo_point(case, 1)  # the kept run (gains) once
    t = time.perf_counter()
    monte_carlo_point(case, 5)
    t_seed = time.perf_counter() - t
    est = monte_carlo_cost(case)
    print(f"one 24-h seed: {t_seed:.2f} s; estimate {est:.2f} s (measured/estimated {t_seed / est:.2f})")
    _RUNS.clear()  # the kept runs of the first report would make the second one look faster
    t = time.perf_counter()
    r = design_report(ds, 45.0, seeds=seeds, executor="processes")
    t_all = time.perf_counter() - t
    serial = t_solve + len(reach) * seeds * t_seed
    print(
        f"report with {seeds} seeds ({len(reach)} reachable designs) on the pool: {t_all:.1f} s (target 300 s); "
        f"the serial sum of its parts {serial:.1f} s, ratio {serial / t_all:.2f}; {r.headline}"
    )


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=100)
    main(p.parse_args().seeds)
