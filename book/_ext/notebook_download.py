"""Sphinx extension: every chapter downloadable as a Jupyter notebook (``.ipynb``) to work in.

The chapters are MyST-markdown notebooks (jupytext).  For each page built from such a file,
jupytext converts the source into ``_sources/<page>.ipynb`` of the HTML build (no outputs: a
notebook to run), and the page's context gets ``ipynb_source``, which sphinx-book-theme's
download button lists as ".ipynb" next to the ".md" source.  The notebook is the chapter's
*practice* notebook (:func:`gravalign.lessons.practice.practice_notebook`): the solutions left
out, an answer cell and a check cell after each exercise, so Run All shows questions, not
answers (the page itself keeps its collapsed solutions; the instructor build has none at all).
Offline and deterministic: written from the source alone, its cells numbered ``cell-0``, ...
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
    from gravalign.lessons.practice import practice_notebook
    nb = practice_notebook(jupytext.read(src), pathlib.Path(src).stem)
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
