"""Live explorers for a running notebook (ipywidgets): each redraws from the library in < 1 s.

They need a kernel: in the static HTML book (``GRAVALIGN_STATIC_BOOK=1``, set by the book's
build) an explorer shows a one-line note instead of its widgets (and the chapters may also tag
the cell ``remove-output``); the precomputed :mod:`gravalign.explorers` take their place.  There
it creates no widget and draws nothing: a widget opens a comm to the front end, and nbclient's
handling of widget messages in an executed notebook can leave the build waiting for a reply
that never comes (seen once in this project's build, an idle kernel after the cell that made the
conditioning explorer; jupyter/nbclient#312 reports the same).

Each explorer is a :class:`LiveExplorer`: a set of ipywidgets controls and a ``draw(**values)``
function returning a matplotlib figure.  A change of any control calls ``draw`` and shows the
new figure; :meth:`LiveExplorer.set` does the same from code and returns the figure, which is
how the callbacks are tested and timed (``bench/widgets_redraw.py``).  Creating one sets the
kernel's OpenBLAS to one thread (:func:`gravalign.gridmap.one_blas_thread`): for these small
matrices that is ~10x faster on 2 cores than OpenBLAS's default threads.

They draw float64 results only where the precision study of the book shows float64 is safe:
the square-root filter (agrees with the 50-digit reference to ~1e-8) and the float64 SVD of
the operator of eq. (7) (agrees with 50 digits for N >= 5).
"""

from __future__ import annotations

import io
import os

import numpy as np

import gravalign as ga
from gravalign._optional import optional_import
from gravalign._params import SENSOR_GRADES, Experiment
from gravalign.budget import check_budget, steps_for_hours
from gravalign.conditioning import float64_condition
from gravalign.figures import style
from gravalign.gridmap import one_blas_thread
from gravalign.kalman import estimate_run
from gravalign.validation import check_choice, check_positive, check_range

#: what a static page shows in place of the live widgets
STATIC_NOTE = (
    "*A live explorer is here in a running notebook (download this chapter as .ipynb): "
    "its sliders redraw from the library; this static page shows the precomputed explorers.*"
)

#: resolution of a live explorer's figure, dots per inch (a screen's, not print's)
PNG_DPI = 100

#: samples per curve of the live sigma figure (log-spaced in time; the first and last step kept)
LIVE_POINTS = 600

#: cycle counts of the live Fig. 1 curves
CONDITIONING_N = (5, 10, 20, 50, 100, 200, 500)


def grade_options() -> list:
    """Dropdown options (label, grade name) from the one list of grades, :data:`gravalign.SENSOR_GRADES`.

    Returns
    -------
    list of (str, str)
        Label with sig_v (rad/s) and sig_f (m/s²), grade name.
    """
    return [(f"{k} (σv {g['sig_v']:.3g} rad/s, σf {g['sig_f']:.3g} m/s²)", k) for k, g in SENSOR_GRADES.items()]


class LiveExplorer:
    """ipywidgets controls around a ``draw(**values) -> matplotlib.figure.Figure``.

    Parameters
    ----------
    draw : callable
        ``draw(**values) -> matplotlib.figure.Figure``.
    controls : dict or callable
        Control name -> ipywidgets value widget, or a function of no arguments returning that
        dict (called only in a live kernel: the static book creates no widget).

    Attributes
    ----------
    controls : dict
        Control name -> ipywidgets value widget.
    figure : matplotlib.figure.Figure or None
        The figure shown (None before the first draw).  A redraw whose new figure has the same
        artists as the shown one (axes, scales, line styles, legend) copies the new data, limits
        and texts into it and renders that: the axes' tick objects and their text layouts are
        reused, which halves the drawing time (``bench/widgets_redraw.py``).
    reuse : bool
        Update the shown figure in place where possible (True); False draws every new figure
        (the reference the in-place update is tested against).
    widget : ipywidgets.VBox or None
        The ipywidgets box shown in the notebook (None in the static book).
    """

    def __init__(self, draw, controls):
        self.draw, self.figure, self.reuse = draw, None, True
        self._places = None  # the axes' places of the first figure (see redraw)
        if _static_book():  # no widget, no comm, no drawing: the note only
            self.controls, self.output, self.widget = {}, None, None
            return
        W = optional_import("ipywidgets", "the live explorers")

        one_blas_thread()
        self.controls = dict(controls() if callable(controls) else controls)
        self.output = W.Output()
        for w in self.controls.values():
            if hasattr(w, "continuous_update"):  # sliders: one redraw on release, never one per step
                w.continuous_update = False  # of a drag (the figure would trail the controls)
            w.observe(self._changed, names="value")
        self.widget = W.VBox(
            [W.HBox(list(self.controls.values())[i : i + 3]) for i in range(0, len(self.controls), 3)] + [self.output]
        )
        self.redraw()

    def values(self) -> dict:
        """The current control values.

        Returns
        -------
        dict
            Control name -> value.
        """
        return {k: w.value for k, w in self.controls.items()}

    def redraw(self):
        """Draw the figure for the current values, show it in the output area, return it.

        Returns
        -------
        matplotlib.figure.Figure
            The new figure.
        """
        import matplotlib.pyplot as plt
        from IPython.display import Image, display

        fig = self.draw(**self.values())
        plt.close(fig)  # shown once, below, not again by the inline backend
        # The first figure is laid out by its own (constrained) layout; later ones reuse its
        # axes' places: the layout measures every tick label of the log axes and costs about as
        # much as the drawing itself (measured: 0.75 of 1.8 s under load).  With no layout
        # engine at all (None, not "none": a placeholder engine still costs savefig a second
        # draw), one PNG at screen resolution: the inline backend's bbox_inches="tight" would
        # draw the figure twice too.
        if self.reuse and self.figure is not None and _same_artists(self.figure, fig):
            _copy_into(self.figure, fig)
            fig = self.figure
        elif self._places is not None and len(self._places) == len(fig.axes):
            fig.set_layout_engine(None)
            for ax, place in zip(fig.axes, self._places):
                ax.set_position(place)
        png = io.BytesIO()
        fig.savefig(png, format="png", dpi=PNG_DPI)
        if self._places is None:
            self._places = [ax.get_position() for ax in fig.axes]
            fig.set_layout_engine(None)  # laid out once: kept in place when updated
        with self.output:
            self.output.clear_output(wait=True)
            display(Image(data=png.getvalue(), format="png"))
        self.figure = fig
        return fig

    def _changed(self, change):
        self.redraw()

    def set(self, **values):
        """Set controls (as a reader would) and return the figure they produce.

        Parameters
        ----------
        **values
            Control name -> new value.

        Returns
        -------
        matplotlib.figure.Figure or None
            The figure drawn last.

        Raises
        ------
        ValueError
            An unknown control, or a value outside its control's range or options (checked
            for every control before any is set); or a static book (no controls there).
        """
        if self.widget is None:
            raise ValueError(
                "a live explorer of the static book (GRAVALIGN_STATIC_BOOK=1) has no controls; "
                "run the chapter in a notebook"
            )
        checked = {k: self._check(k, v) for k, v in values.items()}  # all first: nothing set on a refusal
        for k, v in checked.items():
            self.controls[k].value = v  # the observer redraws when the value changes
        return self.figure

    def _check(self, name, value):
        """``value`` for control ``name``, or ValueError: a slider would clamp it silently."""
        if name not in self.controls:
            raise ValueError(f"no control {name!r}; controls are {', '.join(sorted(self.controls))}")
        w = self.controls[name]
        if hasattr(w, "options"):  # a dropdown: one of its option values
            allowed = [o[1] if isinstance(o, tuple) else o for o in w.options]
            return check_choice(name, value, allowed)
        if hasattr(w, "base"):  # a log slider: min, max are exponents
            lo, hi = w.base**w.min, w.base**w.max
        else:
            lo, hi = w.min, w.max
        return check_range(name, value, lo, hi)

    def _ipython_display_(self):
        from IPython.display import Markdown, display

        if _static_book() or self.widget is None:
            display(Markdown(STATIC_NOTE))
        else:
            display(self.widget)


def _static_book() -> bool:
    """True in the kernels of the book's build (``GRAVALIGN_STATIC_BOOK=1``)."""
    return os.environ.get("GRAVALIGN_STATIC_BOOK") == "1"


def _signature(fig) -> tuple:
    """What must agree for one figure to be drawn as another: per axes its scales, side titles,
    its lines' styles and labels, its legend's labels, its secondary axes (they follow the
    parent's limits) and the count of every other kind of artist.
    """
    sig = []
    for ax in fig.axes:
        leg = ax.get_legend()
        sig.append(
            (
                ax.get_xscale(),
                ax.get_yscale(),
                ax.get_title("left"),
                ax.get_title("right"),
                tuple(
                    (ln.get_color(), ln.get_linestyle(), ln.get_linewidth(), ln.get_marker(), ln.get_label())
                    for ln in ax.get_lines()
                ),
                None if leg is None else tuple(t.get_text() for t in leg.get_texts()),
                tuple((type(c).__name__, c.get_ylabel(), c.get_xlabel()) for c in ax.child_axes),
                len(ax.collections),
                len(ax.patches),
                len(ax.texts),
                len(ax.images),
                len(ax.tables),
            )
        )
    return len(fig.axes), len(fig.texts), tuple(sig)


def _same_artists(shown, new) -> bool:
    """True if ``new`` can be shown by updating ``shown`` (:func:`_copy_into`): the same axes,
    scales, lines, legend, and no artist of another kind (collections, patches, texts, images,
    tables: their data are not copied).
    """
    sig = _signature(new)
    return sig == _signature(shown) and all(n[-5:] == (0, 0, 0, 0, 0) for n in sig[2]) and sig[1] == 0


def _copy_into(shown, new) -> None:
    """Give ``shown`` the lines' data, the axis limits and the texts (title, axis labels: text,
    font and colour) of ``new`` (the two satisfy :func:`_same_artists`, which also requires the
    same left and right titles).
    """
    for a, b in zip(shown.axes, new.axes):
        for la, lb in zip(a.get_lines(), b.get_lines()):
            la.set_data(lb.get_xdata(), lb.get_ydata())
        a.set_xlim(b.get_xlim())  # the new figure's own autoscaled limits
        a.set_ylim(b.get_ylim())
        for ta, tb in ((a.title, b.title), (a.xaxis.label, b.xaxis.label), (a.yaxis.label, b.yaxis.label)):
            ta.set_text(tb.get_text())
            ta.set_fontproperties(tb.get_fontproperties())
            ta.set_color(tb.get_color())


def sigma_figure(latitude=45.0, sigma_q=0.1, grade="paper", h=20.0, hours=24.0, variant="paper"):
    """Fig. 5 for one setting: sigma(g_i) of the square-root covariance run, log-log.

    Parameters
    ----------
    latitude : float
        deg.
    sigma_q : float
        GNSS noise, m.
    grade : str
        A key of SENSOR_GRADES.
    h : float
        Step, s.
    hours : float
        Horizon, h.
    variant : str
        Model variant.

    Returns
    -------
    matplotlib.figure.Figure
        sigma(g_i), m/s², against time.
    """
    import gravalign as ga

    grade = check_choice("grade", grade, tuple(SENSOR_GRADES))
    exp = Experiment.paper(latitude=latitude, sigma_q=sigma_q, h=h, variant=variant, **SENSOR_GRADES[grade])
    hours = check_positive("hours", hours)
    steps = steps_for_hours(hours, h)
    check_budget(
        f"hours = {hours:g} at h = {exp.h:g} s ({steps} steps)",
        *estimate_run(len(ga.state_names(exp.dims)), 2 * exp.dims, steps, "sqrt", False),
        "ask for a shorter horizon or a longer step",
    )
    t, sigma, names, failed = _sigma_run(exp, steps)
    # on log axes the steps crowd to the right: LIVE_POINTS log-spaced ones (and the last) draw
    # the same picture at screen resolution for a fraction of the cost
    keep = np.unique(np.rint(np.logspace(0, np.log10(steps), LIVE_POINTS)).astype(int)) if steps > 1 else [1]
    keep = np.r_[0, keep]
    fig = ga.figures.fig_sigmas(t[keep], sigma[keep], names, "g", exp)
    # the paper figure's three-line caption does not fit an explorer's width: one short line (the
    # figure's layout engine keeps the mGal axis label inside)
    fig.axes[0].set_title(
        f"σ(g_i): φ = {latitude:g}°, h = {h:g} s, σq = {sigma_q:g} m\n{grade} sensors, {variant}", fontsize=9
    )
    if failed is not None and failed <= steps:
        # a noise-free GNSS (sigma_q = 0) makes S singular to float64 within a few cycles
        # (measured: cycle 2 with the paper's sensors): the curves end there, and the figure
        # says so instead of raising
        fig.axes[0].set_title(
            fig.axes[0].get_title() + f"\nfloat64 filter stopped at cycle {failed}: "
            "S singular (noise-free residuals); an mpNN form goes further",
            fontsize=8,
        )
    return fig


#: covariance runs of the live sigma explorer: (Experiment, steps) -> (t, sigma, state names)
_RUNS: dict = {}
_RUNS_MAX = 16


def _sigma_run(exp, steps):
    """(t, sigma, names, failed_at) of the square-root run over ``steps``; a run of the same experiment over
    more steps is sliced (a shorter horizon T is its first part: the filter is causal), and the
    last runs are kept, so moving T back or returning to a setting redraws at once.
    """
    longer = [k for k in _RUNS if k[0] == exp and k[1] >= steps]
    if longer:
        t, sigma, names, failed = _RUNS[min(longer, key=lambda k: k[1])]
        return t[: steps + 1], sigma[: steps + 1], names, failed
    dm = ga.discrete_model(exp)
    run = ga.kalman.covariance_run(
        dm, ga.Prior().covariance(exp, dm.state_names), steps, form="sqrt", on_failure="stop"
    )
    if len(_RUNS) >= _RUNS_MAX:
        _RUNS.pop(next(iter(_RUNS)))
    _RUNS[(exp, steps)] = (run.t, run.sigma, tuple(dm.state_names), run.failed_at)
    return _RUNS[(exp, steps)]


def live_sigma_explorer() -> LiveExplorer:
    """Latitude, sigma_q, sensor grade, h, horizon and variant redrawing sigma(g_i) (Fig. 5).

    Returns
    -------
    LiveExplorer
        Around :func:`sigma_figure`.
    """

    def controls():
        W = optional_import("ipywidgets", "the live explorers")
        return {
            "latitude": W.FloatSlider(45, min=-90, max=90, step=5, description="φ [deg]"),
            "sigma_q": W.FloatLogSlider(0.1, base=10, min=-3, max=1, description="σq [m]"),
            "grade": W.Dropdown(
                options=grade_options(),
                value="paper",
                description="sensors",
                style={"description_width": "initial"},
                layout=W.Layout(width="max-content"),
            ),
            "h": W.FloatSlider(20, min=10, max=100, step=5, description="h [s]"),
            "hours": W.FloatSlider(24, min=1, max=48, step=1, description="T [h]"),
            "variant": W.Dropdown(
                options=list(ga.VARIANTS),
                value="paper",
                description="variant",
                style={"description_width": "initial"},
                layout=W.Layout(width="max-content"),
            ),
        }

    return LiveExplorer(sigma_figure, controls)


def _field(res, name):
    """A field of float64_condition's result, whether a dict or a dataclass."""
    return res[name] if isinstance(res, dict) else getattr(res, name)


def conditioning_figure(latitude=45.0, h=100.0, variant="paper"):
    """Fig. 1 for one setting: lg mu(N) by float64 SVD, original and column-normalised.

    Parameters
    ----------
    latitude : float
        deg.
    h : float
        Step, s.
    variant : str
        Model variant.

    Returns
    -------
    matplotlib.figure.Figure
        lg mu against N.
    """
    import matplotlib.pyplot as plt

    exp = Experiment.paper(latitude=latitude, variant=variant)
    a = float64_condition(exp, CONDITIONING_N, h=h)
    b = float64_condition(exp, CONDITIONING_N, h=h, normalised=True)
    ya, yb = np.array(_field(a, "svd"), float), np.array(_field(b, "svd"), float)
    Ns = np.array(CONDITIONING_N)
    with style():
        fig, ax = plt.subplots(figsize=(6.5, 3.8))
        for y, mk, lab in ((ya, "o-", "1: original (float64 SVD)"), (yb, "s-", "2: column-normalised (float64 SVD)")):
            ok = np.isfinite(y)
            if ok.any():
                ax.semilogx(Ns[ok], y[ok], mk, label=lab)
        gone = [int(n) for n, x, z in zip(Ns, ya, yb) if not (np.isfinite(x) and np.isfinite(z))]
        if gone:
            # never a blank plot: say where float64 cannot resolve the curve, and why
            msg = (
                f"no float64 value at N = {', '.join(map(str, gone[:6]))}{' ...' if len(gone) > 6 else ''}:\n"
                f"the operator is singular to double precision there (lg mu > ~16);\n"
                f"the certified 50-digit curve (condition_curve) resolves it"
            )
            ax.text(
                0.5,
                0.5,
                msg,
                transform=ax.transAxes,
                ha="center",
                va="center",
                fontsize=8,
                bbox=dict(boxstyle="round", fc="white", ec="0.6"),
            )
        if not (np.isfinite(ya).any() or np.isfinite(yb).any()):
            ax.set_xlim(Ns.min(), Ns.max())
            ax.set_xscale("log")
            ax.set_ylim(0, 20)
        ax.set_xlabel("N")
        ax.set_ylabel("lg mu(N)")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8, loc="lower left")
        ax.set_title(f"phi = {latitude:g} deg, h = {h:g} s, {variant}")
    return fig


def live_conditioning_explorer() -> LiveExplorer:
    """Latitude, h and variant redrawing lg mu(N) by float64 SVD (safe for N >= 5, see the book).

    Returns
    -------
    LiveExplorer
        Around :func:`conditioning_figure`.
    """

    def controls():
        W = optional_import("ipywidgets", "the live explorers")
        return {
            "latitude": W.FloatSlider(45, min=-90, max=90, step=5, description="φ [deg]"),
            "h": W.FloatSlider(100, min=10, max=500, step=10, description="h [s]"),
            "variant": W.Dropdown(options=["paper", "derived"], value="paper", description="variant"),
        }

    return LiveExplorer(conditioning_figure, controls)
