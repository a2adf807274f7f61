"""Static interactive figures: every grid point precomputed, switched in the browser.

An *explorer* is one plotly figure that holds the traces of every point of a grid of
parameters (the product of its :class:`Control` values), all hidden but those of the current
point.  Moving a slider or clicking a button shows the traces of the new point and sets
``title.text``; nothing is computed in the browser, so the figure works on a static page,
offline, with no kernel.  The values are the library's, computed when the explorer is built
(at book build time), and readable on hover.

Controls.  Plotly's sliders and buttons each set the whole figure, so they cannot combine
several independent controls by themselves.  Every step and button here uses plotly's
``"skip"`` method (it only emits ``plotly_sliderchange`` / ``plotly_buttonclicked``); a small
inline script (:data:`SWITCH_JS`) keeps the index of each control, computes the grid point
(row-major over the controls, in their order) and calls ``Plotly.update`` once.  Numeric
controls are sliders, text controls a row of buttons.

plotly.js.  :meth:`Explorer.to_html` never embeds plotly.js and never points at a CDN: the
book adds plotly.min.js from the installed plotly wheel once to every page that holds an
explorer (``book/_ext/plotly_js.py``, which sets ``GRAVALIGN_STATIC_BOOK=1`` for the kernels it
runs).  In a notebook (that variable unset) the first explorer shown in a kernel carries
plotly.js inline, so the live notebook needs no network either.  Grid points are computed on
worker processes (:mod:`gravalign.gridmap`).

Adding an explorer (e.g. an aids design plot) takes a few lines: a module-level function
computing one grid point (it runs in worker processes, so it must be picklable and return
picklable data), a function turning that data into plotly traces, and :func:`make_explorer`::

    from gravalign.explorers import Control, make_explorer, f32

    def _aids_point(aid, latitude):                      # one grid point, from the library
        run = ...                                        # e.g. a covariance run
        return {"t": run.t[1:] / 3600, "s": run.sigma[1:, 9]}

    def _aids_traces(point, d):                          # plotly traces of that point
        return [dict(type="scatter", x=f32(d["t"]), y=f32(d["s"]), name="sigma(g1)")]

    def aids_explorer():
        return make_explorer("aids", [Control("aid", "aid", ("none", "gravimeter")),
                                      Control("latitude", "latitude [deg]", (0, 45, 90))],
                             _aids_point, _aids_traces, title=lambda p: f"aid {p['aid']}",
                             caption="Grid: ...", layout=dict(xaxis_type="log"))

and, for the browser test, a function of the same key in ``tests_browser/references.py`` that
recomputes that point's values by direct library calls (the test fails for a key without one).

Output is deterministic: the div id is ``gravalign-<key>``, the data are written in a fixed
order, float arrays as plotly's base64 typed arrays (``f32``: float32, 7 significant digits,
a quarter of the size of decimal text).

The controls, their layout and switch script, and the trace-data helpers are in
:mod:`gravalign.explorers` (exported by the package); this module builds the figure from the
grid and writes its HTML.
"""

from __future__ import annotations

import html
import itertools
import json
import os
from concurrent.futures import Executor

from gravalign._optional import optional_import
from gravalign.explorers._parts import SWITCH_JS, _control_layout, _plain, _shared_attributes
from gravalign.gridmap import grid_map

_INLINE_DONE = False  # a notebook kernel has received plotly.js inline


class Explorer:
    """A precomputed interactive figure (see the module docstring).

    Parameters
    ----------
    key, controls, caption
        As the attributes.
    points : list of dict
        The grid points, row-major over ``controls``.
    traces : list of list
        Plotly traces (dicts) of each point.
    titles : list of str
        ``title.text`` of each point.
    layout : dict, optional
        Extra plotly layout (see :func:`make_explorer`).
    relayout : list of dict, optional
        Layout changes of each point.

    Attributes
    ----------
    key : str
        Identifier; the div id is ``gravalign-<key>``.
    controls : tuple of Control
        The grid dimensions.
    points : list of dict
        The grid points, row-major over ``controls``.
    caption : str
        What the grid is (shown under the figure).
    starts, counts : list of int
        Traces of point p are ``figure.data[starts[p]:starts[p]+counts[p]]``.
    flat : list of dict
        Every point's traces in that order, the attributes shared by all points taken out.
    shared : list of dict
        The attributes of the r-th trace equal at every point (the figure's template), or empty.
    layout : dict
        The figure's layout before the initial point's title and relayout.
    titles : list of str
        ``title.text`` of each point.
    relayout : list of dict
        Further layout changes of each point (e.g. ``{"yaxis.range": [a, b]}``).
    """

    #: its pickled state is plain data (controls, points, trace dicts, titles, layout): a stored
    #: explorer (:mod:`gravalign.lessons.memo`) loads without calling anything; the plotly figure
    #: is built from that data when first asked for
    __memo_data__ = True

    def __init__(self, key, controls, points, traces, titles, caption, layout=None, relayout=None):
        optional_import("plotly.graph_objects", "the static explorers")  # refused now, not at first draw
        self.key, self.controls, self.points = key, tuple(controls), list(points)
        self.caption, self.titles = caption, list(titles)
        self.relayout = list(relayout) if relayout is not None else [{} for _ in self.points]
        self.initial = self.index({c.name: c.values[c.default_index] for c in self.controls})
        traces = [[dict(t) for t in tr] for tr in traces]
        self.shared = _shared_attributes(traces)
        self.starts, self.counts, self.flat = [], [], []
        for p, tr in enumerate(traces):
            self.starts.append(len(self.flat))
            self.counts.append(len(tr))
            for r, t in enumerate(tr):
                t = {k: v for k, v in t.items() if k not in (self.shared[r] if self.shared else {})}
                t["visible"] = p == self.initial
                self.flat.append(t)
        self.layout = _control_layout(self.controls, dict(layout or {}))

    def __getstate__(self) -> dict:
        """The data that defines the explorer (the built figure is left out: it is rebuilt)."""
        return {k: v for k, v in self.__dict__.items() if k != "_figure"}

    @property
    def figure(self):
        """The plotly figure: every point's traces, all hidden but the initial point's (built on
        first use from the explorer's data, then kept).
        """
        fig = self.__dict__.get("_figure")
        if fig is None:
            go = optional_import("plotly.graph_objects", "the static explorers")
            fig = go.Figure(data=self.flat)
            fig.update_layout(**self.layout)
            if self.shared:
                # attributes equal at every point move into the template, which plotly applies to
                # the i-th scatter trace as data.scatter[i % m] (every point has m traces, in order)
                fig.layout.template.data.scatter = [go.Scatter(sh) for sh in self.shared]
            fig.update_layout(title_text=self.titles[self.initial])
            fig.plotly_relayout(self.relayout[self.initial])
            self.__dict__["_figure"] = fig
        return fig

    def index(self, point: dict) -> int:
        """Grid index of a point.

        Parameters
        ----------
        point : dict
            {control name: value}, one value of every control.

        Returns
        -------
        int
            Row-major index over ``controls``.
        """
        p = 0
        for c in self.controls:
            p = p * len(c.values) + c.values.index(point[c.name])
        return p

    def traces(self, **point) -> list:
        """The traces of one grid point (plotly objects, with their template attributes).

        Parameters
        ----------
        **point
            One value of every control, by control name.

        Returns
        -------
        list of plotly.graph_objects.Scatter
            The point's traces, in drawing order.
        """
        go = optional_import("plotly.graph_objects", "the static explorers")
        p = self.index(point)
        out = []
        for r, t in enumerate(self.figure.data[self.starts[p] : self.starts[p] + self.counts[p]]):
            d = dict(self.shared[r]) if self.shared else {}
            d.update(t.to_plotly_json())
            out.append(go.Scatter(d))
        return out

    def _grid_json(self) -> str:
        strides, s = [], 1
        for c in reversed(self.controls):
            strides.insert(0, s)
            s *= len(c.values)
        g = {
            "names": [c.name for c in self.controls],
            "strides": strides,
            "state": [c.default_index for c in self.controls],
            "starts": self.starts,
            "counts": self.counts,
            "ntraces": len(self.flat),
            "titles": self.titles,
            "relayout": self.relayout,
            "initial": self.initial,
        }
        return json.dumps(g, separators=(",", ":"), sort_keys=True)

    def to_html(self, include_plotlyjs=False) -> str:
        """An HTML fragment: the figure (no plotly.js unless asked), its switch script, the caption.

        Parameters
        ----------
        include_plotlyjs : bool or str
            Passed to plotly's ``Figure.to_html`` (``False``: no plotly.js).

        Returns
        -------
        str
            A ``<div class="gravalign-explorer">`` with the figure and the caption.
        """
        div = f"gravalign-{self.key}"
        controls = [
            {
                "name": c.name,
                "label": c.label,
                "kind": c.kind,
                "values": [_plain(v) for v in c.values],
                "labels": [c.text(i) for i in range(len(c.values))],
            }
            for c in self.controls
        ]
        body = self.figure.to_html(
            full_html=False,
            include_plotlyjs=include_plotlyjs,
            div_id=div,
            post_script=SWITCH_JS % self._grid_json(),
            config={"displaylogo": False, "responsive": True, "modeBarButtonsToRemove": ["sendDataToCloud"]},
        )
        attrs = html.escape(json.dumps(controls, separators=(",", ":"), sort_keys=True), quote=True)
        return (
            f'<div class="gravalign-explorer" data-explorer="{self.key}" data-controls="{attrs}">\n'
            f'{body}\n<p class="gravalign-explorer-caption">{html.escape(self.caption)}</p>\n</div>'
        )

    def _repr_html_(self) -> str:
        global _INLINE_DONE
        if os.environ.get("GRAVALIGN_STATIC_BOOK") == "1" or _INLINE_DONE:
            return self.to_html()
        _INLINE_DONE = True
        return self.to_html(include_plotlyjs=True)

    def __repr__(self) -> str:
        dims = " x ".join(f"{c.name}({len(c.values)})" for c in self.controls)
        return f"<Explorer {self.key}: {dims} = {len(self.points)} points, {len(self.figure.data)} traces>"


def make_explorer(
    key: str,
    controls,
    compute,
    draw,
    *,
    title,
    caption: str,
    layout: dict | None = None,
    relayout=None,
    executor: Executor | None = None,
) -> Explorer:
    """Precompute every grid point and build the :class:`Explorer`.

    Parameters
    ----------
    key : str
        Identifier (the div id is ``gravalign-<key>``).
    controls : list of Control
        The grid dimensions; names distinct.
    compute : callable
        ``compute(**point) -> data``: the library's values at one point; a module-level
        function (it is mapped over worker processes).
    draw : callable
        ``draw(point, data) -> list`` of plotly traces (dicts or objects); the same number for
        every point keeps the legend stable.
    title : callable
        ``title(point) -> str``, the figure title at that point.
    caption : str
        What the grid is.
    layout : dict, optional
        Extra plotly layout (axes titles, types; ``plot_height`` in px).
    relayout : callable, optional
        ``relayout(point, data) -> dict`` of layout changes at that point, in
        ``Plotly.relayout`` form (e.g. ``{"yaxis.range": [a, b]}``).
    executor : Executor or "serial", optional
        Where to compute (default: a pool of :func:`~gravalign.gridmap.workers` processes; serial when that is 1
        or the grid has fewer than 4 points; ``"serial"``: in this process, e.g. for a lookup
        of cached data).

    Returns
    -------
    Explorer
        One point per element of the product of the controls' values.
    """
    controls = list(controls)
    names = [c.name for c in controls]
    if len(set(names)) != len(names):
        raise ValueError(f"control names must be distinct, got {names}")
    points = [dict(zip(names, vals)) for vals in itertools.product(*(c.values for c in controls))]
    data = grid_map(compute, points, executor)
    traces = [draw(p, d) for p, d in zip(points, data)]
    rel = [relayout(p, d) for p, d in zip(points, data)] if relayout is not None else None
    return Explorer(key, controls, points, traces, [title(p) for p in points], caption, dict(layout or {}), rel)
