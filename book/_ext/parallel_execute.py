"""Sphinx extension: execute the chapters that jupyter-cache does not hold yet, on every core at once.

myst-nb (``execute_notebooks: cache``) executes a chapter when Sphinx reads it, one chapter after
the other, and most chapters keep one core busy: on a cold build the other core waits.  This
extension runs first (``env-before-read-docs``): it reads each chapter to be read exactly as
myst-nb's parser will (:func:`myst_nb.core.read.create_nb_reader`), asks the cache whether it is
there, and executes the missing ones, longest first, in up to ``parallel_execute_workers``
kernels at once (default: the machine's cores, at most 2; 1 turns it off).  Each executed chapter
goes into the cache as myst-nb's own ``NotebookClientCache`` would put it (the same project record
and bundle), so myst-nb then finds every chapter cached and only renders it: the pages, the outputs
and the cache are what a serial build makes.

Nothing here decides an output.  A chapter whose execution fails is left out of the cache, so that
myst-nb executes it again in its own pass and reports the error as it always does (``-W`` fails).
The kernels inherit this process's environment (:mod:`kernel_env`).  Longest first:
``parallel_execute_first`` lists docnames in the order to start them (the measured heavy chapters,
``bench/book_timing.py``); the rest follow in the toc's order.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path, PurePosixPath

from sphinx.util import logging

LOGGER = logging.getLogger(__name__)


def _pending(app, env, docnames):
    """(docname, path, notebook, read_fmt) of the chapters to be read that the cache lacks."""
    from jupyter_cache import get_cache
    from myst_nb.core.read import create_nb_reader

    nb_config = env.mystnb_config
    cache = get_cache(nb_config.execution_cache_path or ".jupyter_cache")
    out = []
    for docname in docnames:
        path = Path(env.doc2path(docname))
        if path.suffix not in (".md", ".ipynb") or not path.is_file():
            continue
        posix = PurePosixPath(path.as_posix())
        if any(posix.match(pattern) for pattern in nb_config.execution_excludepatterns):
            continue  # not executed at all (myst-nb's own rule)
        content = path.read_text(encoding="utf-8")
        reader = create_nb_reader(str(path), env.myst_config, nb_config, content)
        if reader is None:
            continue
        notebook = reader.read(content)
        if nb_config.metadata_key in notebook.metadata:  # a chapter with its own execution settings:
            continue  # myst-nb alone knows how to honour them
        try:
            cache.match_cache_notebook(notebook)
            continue  # cached: nothing to execute
        except KeyError:
            out.append((docname, path, notebook, reader.read_fmt))
    first = list(app.config.parallel_execute_first)
    out.sort(key=lambda item: first.index(item[0]) if item[0] in first else len(first))
    return cache, out


def _execute(path, notebook, nb_config, doc=""):
    from jupyter_cache.executors.utils import single_nb_execution

    LOGGER.info(f"{doc}: started")
    return single_nb_execution(
        notebook,
        cwd=str(path.parent),
        allow_errors=nb_config.execution_allow_errors,
        timeout=nb_config.execution_timeout,
        meta_override=True,
    )


def execute_pending(app, env, docnames):
    """Execute the uncached chapters among ``docnames`` in parallel and cache them."""
    nb_config = getattr(env, "mystnb_config", None)
    workers = app.config.parallel_execute_workers
    if workers is None:
        workers = min(2, os.cpu_count() or 1)
    if nb_config is None or nb_config.execution_mode != "cache" or nb_config.execution_in_temp or workers < 2:
        return
    from jupyter_cache.base import CacheBundleIn
    from jupyter_cache.cache.db import NbProjectRecord

    cache, pending = _pending(app, env, sorted(docnames))
    if len(pending) < 2:
        return  # one chapter: myst-nb's own pass is the same
    expected = dict(app.config.parallel_execute_expected or {})
    total = sum(expected.get(p[0], 10.0) for p in pending)
    LOGGER.info(
        f"executing {len(pending)} chapters, {workers} at a time: {', '.join(p[0] for p in pending)} "
        f"(about {total / workers / 60:.1f} min on a 2-core machine like the developers')"
    )
    t0 = time.perf_counter()
    done_expected = done_measured = 0.0
    left = total
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {
            pool.submit(_execute, path, nb, nb_config, doc): (doc, path, nb, fmt) for doc, path, nb, fmt in pending
        }
        for n, fut in enumerate(as_completed(futures), start=1):
            doc, path, nb, fmt = futures[fut]
            result = fut.result()
            exp = expected.get(doc, 10.0)
            left -= exp
            done_expected += exp
            done_measured += result.time or 0.0
            speed = done_measured / done_expected if done_expected else 1.0  # this machine against the table
            LOGGER.info(
                f"{doc}: done in {result.time or 0.0:.1f} s ({n}/{len(pending)} chapters, "
                f"{time.perf_counter() - t0:.0f} s so far, about {max(left, 0.0) * speed / workers:.0f} s to go)"
            )
            if result.err is not None:
                LOGGER.info(f"{doc}: failed in the parallel pass; myst-nb executes it again and reports")
                continue
            record = cache.add_nb_to_project(str(path), read_data=fmt) if fmt else cache.add_nb_to_project(str(path))
            NbProjectRecord.remove_tracebacks([record.pk], cache.db)
            cache.cache_notebook_bundle(
                CacheBundleIn(nb, record.uri, data={"execution_seconds": result.time}),
                check_validity=False,
                overwrite=True,
            )
    LOGGER.info(f"parallel execution: {time.perf_counter() - t0:.1f} s for {len(pending)} chapters")


def setup(app):
    app.add_config_value("parallel_execute_workers", None, "env")
    app.add_config_value("parallel_execute_first", [], "env")
    app.add_config_value("parallel_execute_expected", {}, "env")
    app.connect("env-before-read-docs", execute_pending)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
