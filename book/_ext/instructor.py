"""Sphinx extension: the instructor build — the book without the exercises' solutions.

``GRAVALIGN_INSTRUCTOR=1 jupyter-book build .`` writes ``_build/html`` with every exercise and
no solution: the solution admonitions (sphinx-exercise's ``solution`` and the gated
``solution-start`` ... ``solution-end`` with the code cells between them) are removed from the
pages, and the chapters' ``.ipynb`` downloads (:mod:`notebook_download`) lose the solution
cells.  Without the variable (or with ``GRAVALIGN_INSTRUCTOR=0``) the book is the reader's
one, solutions collapsed.

Jupyter Book 1's ``_config.yml`` is static YAML, so the switch is an environment variable
read here into the Sphinx config value ``gravalign_instructor`` (rebuild kind ``"html"``):
switching it rewrites every page from the cached doctrees (nothing is executed again), and
the build still *executes* every solution (the doctrees hold them; they are dropped at
writing), so the instructor build proves the solutions too.

(sphinx-exercise's own ``hide_solutions: True`` drops the ``solution-start`` node but leaves
the code cells of a gated solution on the page; hence this extension.)
"""
from __future__ import annotations

import os

ENV = "GRAVALIGN_INSTRUCTOR"


def instructor_mode() -> bool:
    """True when ``GRAVALIGN_INSTRUCTOR`` is set to ``1`` (or ``true``/``yes``)."""
    value = os.environ.get(ENV, "").strip().lower()
    if value in ("", "0", "false", "no"):
        return False
    if value in ("1", "true", "yes"):
        return True
    raise ValueError(f"{ENV} must be 1 (instructor build, no solutions) or 0 / unset, got {value!r}")


def strip_solution_cells(nb) -> int:
    """Remove the cells of gated solutions from a notebook (in place).

    A solution starts at the Markdown cell that opens ``{solution-start}`` and ends with the
    one that holds ``{solution-end}`` (the chapters keep these fences in cells of their own,
    split by ``+++``); every cell from the first to the second is removed.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A notebook read by jupytext.

    Returns
    -------
    int
        Number of cells removed.
    """
    keep, inside, removed = [], False, 0
    for cell in nb.cells:
        src = cell.get("source", "")
        if cell.get("cell_type") == "markdown" and "{solution-start}" in src:
            inside = True
        if inside:
            removed += 1
            if cell.get("cell_type") == "markdown" and "{solution-end}" in src:
                inside = False
            continue
        if cell.get("cell_type") == "markdown" and "{solution}" in src:
            removed += 1
            continue
        keep.append(cell)
    nb.cells = keep
    return removed


def _set_mode(app, config):
    config.gravalign_instructor = instructor_mode()


def _strip(app, doctree, docname):
    if not app.config.gravalign_instructor:
        return
    from sphinx_exercise.nodes import solution_node
    for node in list(doctree.findall(solution_node)):
        node.parent.remove(node)


def setup(app):
    app.add_config_value("gravalign_instructor", False, "html")
    app.connect("config-inited", _set_mode)
    app.connect("doctree-resolved", _strip)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
