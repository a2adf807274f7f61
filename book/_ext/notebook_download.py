"""Sphinx extension: every chapter downloadable as a Jupyter notebook (``.ipynb``).

The chapters are MyST-markdown notebooks (jupytext).  For each page built from such a file,
jupytext converts the source into ``_sources/<page>.ipynb`` of the HTML build (no outputs: a
notebook to run), and the page's context gets ``ipynb_source``, which sphinx-book-theme's
download button lists as ".ipynb" next to the ".md" source.  Offline and deterministic: the
notebook is written from the source alone, its cells numbered ``cell-0``, ``cell-1``, ... (not
nbformat's random ids).
"""
from __future__ import annotations

import pathlib


def _is_text_notebook(path: pathlib.Path) -> bool:
    if path.suffix != ".md" or not path.is_file():
        return False
    head = path.read_text(encoding="utf-8")[:2000]
    return head.startswith("---") and "kernelspec:" in head


def _page_context(app, pagename, templatename, context, doctree):
    if app.builder.format != "html" or doctree is None:
        return
    src = pathlib.Path(app.env.doc2path(pagename))
    if not _is_text_notebook(src):
        return
    import jupytext
    nb = jupytext.read(src)
    if getattr(app.config, "gravalign_instructor", False):     # the instructor build: no solutions
        from instructor import strip_solution_cells
        strip_solution_cells(nb)
    for i, cell in enumerate(nb.cells):       # nbformat draws random cell ids: number them instead
        cell["id"] = f"cell-{i}"
    out = pathlib.Path(app.outdir) / "_sources" / f"{pagename}.ipynb"
    out.parent.mkdir(parents=True, exist_ok=True)
    text = jupytext.writes(nb, fmt="ipynb")
    if not out.exists() or out.read_text(encoding="utf-8") != text:
        out.write_text(text, encoding="utf-8")
    context["ipynb_source"] = f"{pagename}.ipynb"


def setup(app):
    # before sphinx-book-theme builds its header buttons (priority 501)
    app.connect("html-page-context", _page_context, priority=400)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
