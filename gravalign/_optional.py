"""Optional dependencies: imported where they are needed, and a missing one named with its extra."""

from __future__ import annotations

import importlib

#: module -> the extra of ``pyproject.toml`` that installs it
EXTRAS = {
    "boule": "gravity",
    "inu": "peers",
    "r3f": "peers",
    "plotly": "book",
    "ipywidgets": "book",
    "dask": "scale",
    "distributed": "scale",
    "jupytext": "book",
    "jupyterlab": "book",
    "nbformat": "book",
    "myst_nb": "book",
}


def optional_import(name: str, what: str):
    """``importlib.import_module(name)``, or an :class:`ImportError` of one line naming the extra.

    Parameters
    ----------
    name : str
        A module of :data:`EXTRAS` (dotted submodules allowed: ``plotly.graph_objects``).
    what : str
        What needs it (quoted by the message).

    Returns
    -------
    module
    """
    try:
        return importlib.import_module(name)
    except ImportError:
        top = name.split(".")[0]
        extra = EXTRAS.get(top, "dev")
        raise ImportError(
            f"{what} needs the package {top!r}, which is not installed: pip install 'gravalign[{extra}]'"
        ) from None
