"""The chapters' plumbing (as Labbe's book keeps it in ``kf_book/*_internal.py``): one module
per chapter with the studies its cells call, each returning a :class:`~gravalign.lessons.table.Table`
or a frozen dataclass, so that a chapter cell is one call and the numbers have one source.

Modules: ``table`` (the Markdown table every chapter shows), ``derivation``, ``observability``,
``conditioning``, ``kalman``, ``report``.
"""
import importlib as _importlib

_MODULES = ("table", "show", "toc", "derivation", "observability", "conditioning", "kalman", "real_ins", "report")


def __getattr__(name: str):
    if name in _MODULES:
        return _importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'gravalign.lessons' has no attribute {name!r}")


__all__ = list(_MODULES)
