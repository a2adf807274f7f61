"""Showing results in a chapter: figures and values glued for MyST (``{glue:figure}``,
``{glue:text}``) and shown once in a live notebook, and Markdown text shown as a cell's output.
"""

from __future__ import annotations

__all__ = ["figure", "value", "values", "markdown"]


def figure(name: str, fig):
    """Glue a matplotlib figure under ``name`` for a ``{glue:figure}`` directive with a caption
    (the cell carries the tag ``remove-output``, so the page shows it only there), show it once
    in a live notebook, and close it.

    Parameters
    ----------
    name : str
        Glue key.
    fig : matplotlib.figure.Figure
        The figure.

    Returns
    -------
    None
    """
    import matplotlib.pyplot as plt
    from myst_nb import glue

    glue(name, fig, display=True)
    plt.close(fig)
    return None


def value(name: str, v):
    """Glue a number under ``name`` for ``{glue:text}`name:.3g``` here or in another chapter
    (``{glue:text}`chapter.md::name:.3g```), or a text (as Markdown, for ``{glue:md}``);
    returns the value.

    Parameters
    ----------
    name : str
        Glue key.
    v : float or str
        A number (SI unless the name says otherwise) or Markdown text.

    Returns
    -------
    float or str
        ``v``.
    """
    from myst_nb import glue

    if isinstance(v, str):
        from IPython.display import Markdown

        glue(name, Markdown(v), display=False)
    else:
        glue(name, float(v), display=False)
    return v


def markdown(text: str):
    """A Markdown text as a cell's output (MyST renders it as the page's own Markdown).

    Parameters
    ----------
    text : str
        Markdown, e.g. a table.

    Returns
    -------
    IPython.display.Markdown
    """
    from IPython.display import Markdown

    return Markdown(text)


def values(named: dict) -> None:
    """Glue each value of ``{name: value}`` under its name, in order (:func:`value` of each).

    Parameters
    ----------
    named : dict
        Glue key -> number or Markdown text.

    Returns
    -------
    None
    """
    for name, v in named.items():
        value(name, v)
