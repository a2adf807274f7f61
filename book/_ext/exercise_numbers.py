"""Sphinx extension: number the exercises, and nothing else.

sphinx-exercise numbers its exercises through Sphinx's ``numfig``, which it switches on for the
whole book; this book's figures keep the paper's numbers in their captions (``numfig: false``
in ``_config.yml``).  After Sphinx has assigned the numbers, every figure type but
``exercise`` loses its number again, so figures, tables and code blocks look as before and
the exercises read "Exercise 1", "Exercise 2", ...  (Equations keep the math domain's own
numbers: ``math_numfig: false`` in ``_config.yml``.)
"""
from __future__ import annotations

KEEP = ("exercise", "displaymath")   # displaymath: Sphinx's math domain looks it up (math_numfig is off)


def _only_exercises(app, env):
    for docname, numbers in env.toc_fignumbers.items():
        env.toc_fignumbers[docname] = {k: v for k, v in numbers.items() if k in KEEP}
    return []


def setup(app):
    # after Sphinx's toctree collector assigns the numbers in the same event (priority 500)
    app.connect("env-get-updated", _only_exercises, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
