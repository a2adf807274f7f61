"""Sphinx extension: make the built book complete without network.

Jupyter Book 1 points MathJax and the Jupyter widgets HTML manager (with RequireJS) at
CDNs.  This extension takes them from npm tarballs fetched by the README's book command
(``npm pack`` in ``vendor/``, see ``vendor/package.json`` for the pinned versions), unpacks
the files a page needs into ``_build/html/_vendor/`` (not ``_static``: Sphinx copies
``_static`` into every build and themes link from it) and points the pages there:

* MathJax 3 ``es5/tex-svg.js``: SVG output, so no web fonts are needed;
* RequireJS ``require.js`` and ``@jupyter-widgets/html-manager`` ``dist/embed-amd.js``.

A missing tarball is a build error that says which command to run: the book never falls
back silently to a CDN.
"""
from __future__ import annotations

import json
import pathlib
import shutil
import tarfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
VENDOR = ROOT / "vendor"
PREFIX = "../_vendor"          # Sphinx joins relative js paths to _static/


def _tarball(name: str, version: str) -> pathlib.Path:
    stem = name.lstrip("@").replace("/", "-")
    path = VENDOR / f"{stem}-{version}.tgz"
    if not path.exists():
        raise RuntimeError(f"offline_assets: {path.name} is missing; run "
                           f"`(cd vendor && npm pack {name}@{version})` (the README's book command does)")
    return path


def _pins() -> dict:
    return json.loads((VENDOR / "package.json").read_text())["dependencies"]


#: html-manager 1.x (built for MathJax 2) typesets widget labels with MathJax.Hub.Queue; with
#: MathJax 3 that object does not exist and every widget page throws.  This shim, loaded
#: before the MathJax configuration, gives whatever object becomes window.MathJax a Hub whose
#: Queue(["Typeset", hub, element]) calls MathJax 3's typesetPromise.
HUB_SHIM = """(function () {
  var hub = {Queue: function () {
    var mj = window.MathJax;
    for (var i = 0; i < arguments.length; i++) {
      var job = arguments[i];
      if (Array.isArray(job) && job[0] === "Typeset" && mj && mj.typesetPromise) {
        mj.typesetPromise(job[2] ? [job[2]] : undefined).catch(function () {});
      }
    }
  }};
  var current = window.MathJax;
  Object.defineProperty(window, "MathJax", {configurable: true,
    get: function () { return current; },
    set: function (v) { current = v; if (v && typeof v === "object" && !v.Hub) { v.Hub = hub; } }});
  if (current && !current.Hub) { current.Hub = hub; }
})();"""


def _config_inited(app, config):
    config.mathjax_path = f"{PREFIX}/mathjax/es5/tex-svg.js"
    # the widget manager loads its icon fonts from <data-jupyter-widgets-cdn>/@jupyter-widgets/
    # html-manager/dist/, relative to the page: every chapter lives in book/, one level down
    config.nb_ipywidgets_js = {f"{PREFIX}/requirejs/require.js": {},
                               f"{PREFIX}/npm/@jupyter-widgets/html-manager/dist/embed-amd.js":
                                   {"data-jupyter-widgets-cdn": "../_vendor/npm/"}}


def _extract(tgz: pathlib.Path, dest: pathlib.Path, keep) -> None:
    with tarfile.open(tgz) as tf:
        for m in tf.getmembers():
            if not m.isfile() or m.name.endswith(".map"):
                continue
            rel = m.name.split("/", 1)[1]          # strip npm's "package/"
            if keep(rel):
                out = dest / rel
                out.parent.mkdir(parents=True, exist_ok=True)
                with tf.extractfile(m) as src, open(out, "wb") as fh:
                    shutil.copyfileobj(src, fh)


def _build_finished(app, exc):
    if exc is not None or app.builder.format != "html":
        return
    out = pathlib.Path(app.outdir) / "_vendor"
    pins = _pins()
    _extract(_tarball("mathjax", pins["mathjax"]), out / "mathjax", lambda r: r.startswith("es5/"))
    _extract(_tarball("requirejs", pins["requirejs"]), out / "requirejs", lambda r: r == "require.js")
    _extract(_tarball("@jupyter-widgets/html-manager", pins["@jupyter-widgets/html-manager"]),
             out / "npm" / "@jupyter-widgets" / "html-manager", lambda r: r.startswith("dist/"))
    # its bundled icon fonts are requested relative to the page (webpack public path ""):
    # every widget page is in book/, so the fonts go to book/@jupyter-widgets/html-manager/dist/
    fonts = (".woff2", ".woff", ".ttf", ".eot", ".svg")
    _extract(_tarball("@jupyter-widgets/html-manager", pins["@jupyter-widgets/html-manager"]),
             pathlib.Path(app.outdir) / "book" / "@jupyter-widgets" / "html-manager",
             lambda r: r.startswith("dist/") and r.endswith(fonts))


def setup(app):
    app.add_js_file(None, body=HUB_SHIM, priority=100)
    # fail early, before hours of execution, if the assets were not fetched
    pins = _pins()
    for name, version in pins.items():
        _tarball(name, version)
    app.connect("config-inited", _config_inited, priority=900)
    app.connect("build-finished", _build_finished)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
