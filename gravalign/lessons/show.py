"""Showing results in a chapter: figures and values glued for MyST (``{glue:figure}``,
``{glue:text}``) and shown once in a live notebook, and Markdown text shown as a cell's output.
"""

from __future__ import annotations

__all__ = ["figure", "value", "values", "markdown"]


def _check_name(name) -> str:
    """``name`` if it can be a glue key (a non-empty str); else a ValueError."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"name must be a non-empty str (the glue key), got {name!r:.60}")
    return name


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
    from matplotlib.figure import Figure
    from myst_nb import glue

    _check_name(name)
    if not isinstance(fig, Figure):
        raise ValueError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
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

    _check_name(name)
    if not isinstance(v, str):
        try:
            number = float(v)  # numpy and mpmath numbers too
        except (TypeError, ValueError):
            number = None
        if number is None or isinstance(v, bool):
            raise ValueError(f"v must be a real number or a Markdown text, got {type(v).__name__} {v!r:.60}")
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

    if not isinstance(text, str):
        raise ValueError(f"text must be a str of Markdown, got {type(text).__name__}")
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
    if not isinstance(named, dict):
        raise ValueError(f"named must be a dict of glue key -> value, got {type(named).__name__}")
    for name in named:  # every key checked before anything is glued
        _check_name(name)
    for name, v in named.items():
        value(name, v)
