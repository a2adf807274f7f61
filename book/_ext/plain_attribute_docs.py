"""Sphinx extension: a constant's or a property's docstring read as plain numpydoc text.

The library's docstrings are numpydoc (``napoleon_google_docstring: false``), where the docstring of
a constant (its ``#:`` comment) or of a property is a plain paragraph. Napoleon still reads the
first line of those as Google style's ``type: description``: ``#: allowed range of each prior
sigma (SI): generous, ...`` became the type "allowed range of each prior sigma (SI)", shown after
the name and cross-referenced word group by word group as classes. This extension leaves the
docstrings of data, attributes and properties (none of which has a numpydoc section) to autodoc
as written; napoleon still converts every other docstring.
"""

from __future__ import annotations

PLAIN = ("data", "attribute", "property")


def _wrap_napoleon(app, config):
    from sphinx.ext import napoleon

    for listener in list(app.events.listeners.get("autodoc-process-docstring", [])):
        if listener.handler is not napoleon._process_docstring:
            continue
        app.disconnect(listener.id)

        def process_docstring(app, what, name, obj, options, lines, _napoleon=listener.handler):
            if what not in PLAIN:
                _napoleon(app, what, name, obj, options, lines)

        app.connect("autodoc-process-docstring", process_docstring, priority=listener.priority)


def setup(app):
    app.setup_extension("sphinx.ext.napoleon")
    app.connect("config-inited", _wrap_napoleon, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
