"""Sphinx extension: plotly.js for the book's explorers, from the installed plotly wheel.

The explorers (:mod:`gravalign.explorers`) are HTML fragments without plotly.js.  This
extension copies ``plotly/package_data/plotly.min.js`` (the wheel's own copy, no CDN) into the
build's ``_static`` and loads it once, synchronously, in the head of every page that holds an
explorer (4.8 MB: the other pages do without it), before the explorers' inline scripts run.

(``kernel_env`` tells the chapters' kernels that their outputs go to a static page.)

plotly's own notebook renderer is not used: it asks a CDN for MathJax.
"""
from __future__ import annotations

import pathlib

from sphinx.util.fileutil import copy_asset_file

FILENAME = "plotly.min.js"


def plotly_js_path() -> pathlib.Path:
    """plotly.min.js inside the installed plotly package."""
    import plotly
    path = pathlib.Path(plotly.__file__).parent / "package_data" / FILENAME
    if not path.is_file():
        raise RuntimeError(f"plotly_js: {path} not found; is plotly installed from its wheel?")
    return path


def _copy(app, exc):
    if exc is None and app.builder.format == "html":
        copy_asset_file(str(plotly_js_path()), str(pathlib.Path(app.outdir) / "_static" / FILENAME))


def _page(app, pagename, templatename, context, doctree):
    if 'class="gravalign-explorer"' in (context.get("body") or ""):
        app.add_js_file(FILENAME, priority=300)        # called here: this page only


def setup(app):
    plotly_js_path()                                   # fail before executing anything
    app.connect("html-page-context", _page)
    app.connect("build-finished", _copy)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
