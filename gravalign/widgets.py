"""Interactive explorers for the notebooks (ipywidgets); each redraws in about a second.

All of them draw float64 results only where the precision study of the book shows float64
is safe: the square-root filter (agrees with the 50-digit reference to ~1e-8) and the
float64 SVD of the operator of eq. (7) (agrees with 50 digits for N >= 5).
"""
from __future__ import annotations

import matplotlib.pyplot as plt

from .params import Experiment

__all__ = ["sigma_explorer", "conditioning_explorer"]


def _with_static_default(draw, widget):
    """Show a plain figure of the default state first (it survives in any HTML viewer and
    without a kernel), then return the live widget."""
    from IPython.display import Markdown, display
    display(Markdown("*Default state (static figure); the controls below redraw it live in a running notebook:*"))
    draw()
    return widget


def _grade(name: str) -> dict:
    """Sensor grades: (sig_v rad/s, sig_f m/s^2); 'paper' is Sec. 2's navigation grade."""
    return {"paper (0.001 deg/h, 1e-6 m/s^2)": dict(sig_v=5e-9, sig_f=1e-6),
            "tactical (1 deg/h, 1e-3 m/s^2)": dict(sig_v=4.85e-6, sig_f=1e-3),
            "strategic (1e-4 deg/h, 1e-7 m/s^2)": dict(sig_v=4.85e-10, sig_f=1e-7)}[name]


def sigma_explorer():
    """Latitude, sigma_q, sensor grade, h and horizon sliders redrawing sigma(g_i) (Fig. 5)."""
    import ipywidgets as W

    from .figures import fig_sigmas
    from .filters import Prior, covariance_run, setup

    def draw(latitude=45.0, sigma_q=0.1, grade="paper (0.001 deg/h, 1e-6 m/s^2)", h=20.0, hours=24.0,
             variant="paper"):
        exp = Experiment.paper(latitude=latitude, sigma_q=sigma_q, h=h, variant=variant, **_grade(grade))
        dm = setup(exp)
        steps = max(1, int(hours * 3600 / h))
        run = covariance_run(dm, Prior().covariance(exp, dm.state_names), steps, form="sqrt")
        fig = fig_sigmas(run.t, run.sigma, dm.state_names, "g", exp)
        plt.show()
        return fig

    return _with_static_default(draw, W.interactive(draw, latitude=W.FloatSlider(45, min=-90, max=90, step=5),
                         sigma_q=W.FloatLogSlider(0.1, base=10, min=-3, max=1),
                         grade=list(["paper (0.001 deg/h, 1e-6 m/s^2)", "tactical (1 deg/h, 1e-3 m/s^2)",
                                     "strategic (1e-4 deg/h, 1e-7 m/s^2)"]),
                         h=W.FloatSlider(20, min=5, max=100, step=5),
                         hours=W.FloatSlider(24, min=1, max=72, step=1),
                         variant=["paper", "derived", "derived-tilt", "derived-gradient"]))


def conditioning_explorer():
    """Latitude and h sliders redrawing lg mu(N) by float64 SVD (safe for N >= 5, see the book)."""
    import ipywidgets as W
    import numpy as np

    from .conditioning import float64_condition

    def draw(latitude=45.0, h=100.0, variant="paper"):
        exp = Experiment.paper(latitude=latitude, variant=variant)
        Ns = [5, 10, 20, 50, 100, 200, 500, 1000]
        a = float64_condition(exp, Ns, h=h)
        b = float64_condition(exp, Ns, h=h, normalised=True)
        fig, ax = plt.subplots(figsize=(6.5, 3.8))
        ax.semilogx(Ns, np.array(a["svd"]), "o-", label="1: original (float64 SVD)")
        ax.semilogx(Ns, np.array(b["svd"]), "s-", label="2: column-normalised (float64 SVD)")
        ax.set_xlabel("N"); ax.set_ylabel("lg mu(N)"); ax.legend(); ax.grid(alpha=0.3)
        ax.set_title(f"phi = {latitude:g} deg, h = {h:g} s, {variant}")
        plt.show()
        return fig

    return _with_static_default(draw, W.interactive(draw, latitude=W.FloatSlider(45, min=-90, max=90, step=5),
                                                     h=W.FloatSlider(100, min=10, max=500, step=10),
                                                     variant=["paper", "derived"]))
