"""Every figure of the book written to files (PNG and PDF), as ``python -m gravalign figures`` does.

The experiments run first, the files are written last, and the PDFs carry no creation date,
so two runs with the same inputs give byte-identical files.
"""

from __future__ import annotations

import numpy as np

from gravalign._params import Experiment
from gravalign.budget import check_budget, horizon_note, steps_for_hours
from gravalign.conditioning import condition_curve, estimate_cost, float64_condition
from gravalign.experiments import run_experiment, schuler_study
from gravalign.figures._paper import FIGURE_NUMBERS, fig1, fig_errors, fig_sigmas
from gravalign.figures._study import convergence_plot, schuler_comparison, singular_value_vs_latitude
from gravalign.kalman import estimate_run
from gravalign.observability import smallest_singular_values
from gravalign.output import atomic_write, check_output_dir
from gravalign.simulation import VARIANT_OF_GRAVITY, convergence_study
from gravalign.validation import check_count, check_flag, check_positive

#: file stems written by :func:`write_figures` (the extras last)
FIGURE_NAMES = (
    "fig1_conditioning",
    "fig2_errors_g",
    "fig3_errors_dq",
    "fig4_errors_beta",
    "fig5_sigma_g",
    "fig6_sigma_dq",
    "fig7_sigma_beta",
    "extra_observability_vs_latitude",
    "extra_linearisation_check",
    "extra_schuler_loop",
)

#: metadata that keeps the files reproducible (no dates)
_METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "ModDate": None, "Producer": None}}


def write_figures(
    out,
    hours: float = 24.0,
    N: int = 2000,
    variant: str = "paper",
    progress=print,
    extras: bool = True,
    exp: Experiment | None = None,
) -> list:
    """Compute and write Figs. 1-7 and (``extras``) the book's extra figures.

    Parameters
    ----------
    out : path
        Output directory (created if needed).
    hours : float
        Kalman horizon, h.
    N : int
        Largest cycle count of Fig. 1 (>= 2).
    variant : str
        Model variant of every figure (ignored when ``exp`` is given).
    progress : callable
        Receives progress lines.
    extras : bool
        Also the observability, linearisation and Schuler figures.
    exp : Experiment, optional
        The experiment (latitude, radius, earth rate, dims, ...); default the paper's with ``variant``.

    Returns
    -------
    list of str
        The files written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    outdir = check_output_dir(out, "out", file_names=[f"{n}.{e}" for n in FIGURE_NAMES for e in ("png", "pdf")])
    hours = check_positive("hours", hours)
    N = check_count("N", N, minimum=2, maximum=100_000)
    if exp is not None and not isinstance(exp, Experiment):
        raise ValueError(f"exp must be an Experiment or None, got {type(exp).__name__}")
    if not callable(progress):
        raise ValueError(f"progress must be callable, got {progress!r}")
    extras = check_flag("extras", extras)
    exp = exp or Experiment.paper(variant=variant)
    steps = steps_for_hours(hours, exp.h)
    n = 18 if exp.dims == 3 else 14
    t_k, b_k = estimate_run(n, 6, steps, "sqrt", True)
    # the run keeps P and the gains, its one realisation and filter store ~4 (K+1, n) arrays more
    est = check_budget(
        f"hours = {hours:g} and N = {N}",
        estimate_cost(list(range(2, N + 1)), 50) + 2 * t_k + 60.0,
        b_k + 32.0 * (steps + 1) * n,
        "ask for fewer hours or a smaller N",
    )[0]
    progress(f"estimated {est:.3g} s on this machine")
    if horizon_note(hours, exp.h, steps):
        progress(f"note: {horizon_note(hours, exp.h, steps)}")
    figs = []
    progress(f"Fig. 1: lg mu(N), N = 2..{N}, 50 digits ...")
    res = condition_curve(
        exp, N=range(2, N + 1), h=100.0, dps=50, progress=lambda i, n: progress(f"  {i}/{n}") if i % 500 == 0 else None
    )
    f64 = float64_condition(exp, [k for k in (3, 5, 10, 30, 100, 300, 1000, 2000) if k <= N], h=100.0)
    figs.append(("fig1_conditioning", fig1(res, f64)))
    progress(f"Figs. 2-7: Kalman filter, {hours:g} h ...")
    r = run_experiment(exp, hours=hours)
    for grp, (a, b) in FIGURE_NUMBERS.items():
        figs.append((f"fig{a}_errors_{grp}", fig_errors(r.t, r.err, r.sigma, r.state_names, grp, exp)))
        figs.append((f"fig{b}_sigma_{grp}", fig_sigmas(r.t, r.sigma, r.state_names, grp, exp)))
    if extras:
        progress("extra figures: observability near the pole, linearisation check, Schuler loop ...")
        lats = np.array([0, 30, 60, 75, 85, 88, 89, 89.9, 89.99, 90])
        figs.append(
            (
                "extra_observability_vs_latitude",
                singular_value_vs_latitude(lats, smallest_singular_values(exp, lats, k=3), exp.variant, exp.dims),
            )
        )
        studies = [convergence_study(exp, v, g) for g, v in VARIANT_OF_GRAVITY.items()]
        studies.append(convergence_study(exp, "paper", "true-position"))
        figs.append(("extra_linearisation_check", convergence_plot(studies)))
        figs.append(("extra_schuler_loop", schuler_comparison(schuler_study(exp))))
    outdir.mkdir(parents=True, exist_ok=True)
    files = []
    for name, fig in figs:
        for ext in ("png", "pdf"):
            p = outdir / f"{name}.{ext}"
            # whole or absent: an interrupted savefig leaves the previous file, never half of one
            atomic_write(p, lambda fh, fig=fig, ext=ext: fig.savefig(fh, format=ext, metadata=_METADATA[ext]))
            files.append(str(p))
        plt.close(fig)
        progress(f"wrote {name}.png/.pdf")
    return files
