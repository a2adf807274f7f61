"""Sphinx extension: a package's re-exported constants documented from their ``#:`` comments.

A subpackage's ``__init__`` imports its public names from its private parts (``_name.py``). A class
or a function carries its docstring along, a constant does not: autodoc reads the ``#:`` comments of
the documented module's own source only, so ``gravalign.kalman.FORMS`` (defined, and commented, in
``gravalign/kalman/_forms.py``) was left off the API page and ``:data:`gravalign.kalman.FORMS```
resolved nowhere. This extension gives autodoc, for each name of a documented package's
``__all__`` that has no comment in the package itself, the ``#:`` comment of the private part
that defines it (the same object under the same name). A constant without a comment at its home
stays undocumented, as before.
"""

from __future__ import annotations

import inspect
import sys

from sphinx.ext.autodoc import ModuleDocumenter
from sphinx.pycode import ModuleAnalyzer
from sphinx.errors import PycodeError


def _private_parts(module) -> list:
    """The package's private modules already imported (``pkg._name``, one level down)."""
    prefix = module.__name__ + "._"
    return [m for n, m in sorted(sys.modules.items()) if n.startswith(prefix) and "." not in n[len(prefix) :]]


def add_home_comments(module, attr_docs: dict, names) -> None:
    """Add to ``attr_docs`` (``module``'s analyzer's) the home comment of each re-exported constant."""
    own = vars(module)
    for name in names:
        if ("", name) in attr_docs or name not in own:
            continue
        obj = own[name]
        if inspect.isclass(obj) or inspect.isroutine(obj) or inspect.ismodule(obj):
            continue  # these carry their own docstrings
        for part in _private_parts(module):
            if vars(part).get(name, None) is not obj:
                continue
            try:
                docs = ModuleAnalyzer.for_module(part.__name__).find_attr_docs()
            except PycodeError:
                continue
            if ("", name) in docs:
                attr_docs["", name] = docs["", name]
                break


class PackageDocumenter(ModuleDocumenter):
    """``automodule`` that also documents the constants a package re-exports in its ``__all__``."""

    def filter_members(self, members, want_all):
        if self.analyzer is not None and self.__all__ and hasattr(self.object, "__path__"):
            # the analyzer is cached per module: the members' autodata reads the same comments
            add_home_comments(self.object, self.analyzer.find_attr_docs(), self.__all__)
        return super().filter_members(members, want_all)


def setup(app):
    app.setup_extension("sphinx.ext.autodoc")
    app.add_autodocumenter(PackageDocumenter, override=True)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
