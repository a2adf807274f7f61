"""Sphinx extension: the environment of the kernels that execute the chapters.

myst-nb starts one kernel per chapter; each inherits this process's environment:

* ``GRAVALIGN_STATIC_BOOK=1``: the outputs go to static pages, so explorers do not embed
  plotly.js a second time (:mod:`plotly_js` loads it once per page) and the live ipywidgets
  explorers (:mod:`gravalign.explorers`) show a one-line note instead of widgets;
* ``OPENBLAS_NUM_THREADS=1`` (unless set): the library's work is many small (18 x 18) problems,
  for which OpenBLAS's threads only contend for the two cores with the kernel's own work
  (measured by :func:`gravalign.gridmap.one_blas_thread`'s docstring: 3-10x slower with them).
"""
from __future__ import annotations

import os


def setup(app):
    os.environ["GRAVALIGN_STATIC_BOOK"] = "1"
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    return {"parallel_read_safe": True, "parallel_write_safe": True}
