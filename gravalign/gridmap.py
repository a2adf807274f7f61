"""Map a function over the points of a parameter grid, on worker processes.

Used by :mod:`gravalign.explorers` (and its book explorers) to precompute a grid at build time:
:func:`grid_map` calls ``fn(**point)`` for every point, in order, on a pool of :func:`workers`
forked processes that each use one BLAS thread (:func:`one_blas_thread`), or serially.
"""

from __future__ import annotations

import os
from concurrent.futures import Executor, ProcessPoolExecutor
from multiprocessing import get_all_start_methods, get_context

__all__ = ["check_importable", "grid_map", "shared_pool", "workers", "one_blas_thread", "start_method"]


def workers() -> int:
    """Processes used to precompute a grid: ``GRAVALIGN_WORKERS`` or min(2, CPU count).

    Returns
    -------
    int
        At least 1.
    """
    env = os.environ.get("GRAVALIGN_WORKERS")
    return max(1, int(env)) if env else max(1, min(2, os.cpu_count() or 1))


_POOL: ProcessPoolExecutor | None = None

#: OpenBLAS entry points that set its thread count (numpy's and scipy's builds name them apart)
_BLAS_SETTERS = (
    "openblas_set_num_threads",
    "openblas_set_num_threads64_",
    "scipy_openblas_set_num_threads",
    "scipy_openblas_set_num_threads64_",
)


def one_blas_thread() -> int:
    """One BLAS thread in this process (the workers' initialiser; the live widgets call it too).

    The library's work is many small (18 x 18) problems; OpenBLAS's own threads on top of the
    worker processes oversubscribe the cores and spin (measured: 8 Kalman points took 62 s
    instead of 2.3 s on 2 cores; a live Fig. 1 redraw 1.4 s instead of 0.13 s).  Sets every
    loaded OpenBLAS (numpy's and scipy's) to one thread; returns how many entry points it
    called (0 where ``/proc/self/maps`` does not exist, e.g. not on Linux).

    Returns
    -------
    int
        Number of OpenBLAS entry points called.
    """
    import ctypes

    __import__("scipy.linalg")  # load scipy's OpenBLAS now, so that it is set too
    try:
        with open("/proc/self/maps") as fh:
            paths = sorted({ln.split()[-1] for ln in fh if "openblas" in ln.lower() and "/" in ln})
    except OSError:
        return 0
    done = 0
    for path in paths:
        lib = ctypes.CDLL(path)
        for sym in _BLAS_SETTERS:
            fn = getattr(lib, sym, None)
            if fn is not None:
                fn(1)
                done += 1
    return done


def _worker_init() -> None:
    """Worker initialiser: one BLAS thread; SIGINT ignored (a forked worker inherits its parent's
    handler, e.g. ipykernel's, which logs "KeyboardInterrupt caught in kernel" when the kernel's
    process group is interrupted at shutdown; the parent handles interrupts).
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    one_blas_thread()


def shared_pool() -> ProcessPoolExecutor:
    """One process pool per Python process, reused by every explorer, sweep and chapter.  Forked workers (POSIX):
    a script calling an explorer needs no ``if __name__ == "__main__"`` guard, and the workers
    start without re-importing the library; the work is numpy/flint, which fork safely.  Inside a
    Jupyter kernel the workers are spawned instead: a fork copies the kernel's ZMQ sockets and
    threads, and a forked child can leave the kernel's client waiting for a reply forever (seen
    once in a book build: the kernel idle, the client waiting, no child left).

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor
        :func:`workers` processes with one BLAS thread each; not to be shut down by its users.
    """
    global _POOL
    if _POOL is not None and getattr(_POOL, "_broken", False):
        # a worker died (a function it could not import, a crash): the pool is unusable from now
        # on, so every later user would fail -- replace it
        _POOL.shutdown(wait=False, cancel_futures=True)
        _POOL = None
    if _POOL is None:
        ctx = get_context(start_method())
        _POOL = ProcessPoolExecutor(max_workers=workers(), mp_context=ctx, initializer=_worker_init)
    return _POOL


def start_method() -> str:
    """The start method: "spawn" inside a Jupyter kernel (see :func:`shared_pool`), else "fork"
    where the platform has it.

    Returns
    -------
    str
        A :mod:`!multiprocessing` start method.
    """
    import sys

    if "ipykernel" in sys.modules or "fork" not in get_all_start_methods():
        return "spawn"
    return "fork"


def _call(job):
    fn, kw = job
    return fn(**kw)


def grid_map(fn, points, executor: Executor | str | None = None) -> list:
    """``[fn(**p) for p in points]``, computed on ``executor``.

    Parameters
    ----------
    fn : callable
        A module-level function (it is sent to worker processes).
    points : list of dict
        Keyword arguments of each call.
    executor : Executor, "serial" or None
        None: the shared pool of :func:`workers` processes when that is more than 1 and there
        are at least 4 points, else serial; ``"serial"``: in this process.

    Returns
    -------
    list
        The results, in the order of ``points``.
    """
    if not callable(fn):
        raise ValueError(f"fn must be a callable (a module-level function), got {type(fn).__name__}")
    if isinstance(points, (str, bytes, dict, set, frozenset)) or not hasattr(points, "__iter__"):
        raise ValueError(
            f"points must be a list of dicts (keyword arguments of each call), "
            f"got {type(points).__name__} {points!r:.60}"
        )
    points = list(points)
    for i, p in enumerate(points):
        if not isinstance(p, dict):
            raise ValueError(f"points[{i}] must be a dict of keyword arguments, got {type(p).__name__} {p!r:.40}")
    if not (executor is None or executor == "serial" or isinstance(executor, Executor)):
        raise ValueError(
            f"executor must be an Executor, 'serial' or None, got {type(executor).__name__} {executor!r:.40}"
        )
    jobs = [(fn, p) for p in points]
    if executor == "serial":
        executor = None
    elif executor is None and workers() > 1 and len(jobs) >= 4:
        executor = shared_pool()
    if executor is not None:
        check_importable(fn, executor)
    return list(executor.map(_call, jobs)) if executor is not None else [_call(j) for j in jobs]


def check_importable(fn, executor=None) -> None:
    """Refuse, in one line and before anything is mapped, a function that worker processes cannot
    receive: one that does not pickle (a lambda, a closure), or -- for workers that start a fresh
    interpreter (spawn, a Dask cluster) -- one defined in ``__main__`` (a notebook or a script),
    which they cannot import.

    Parameters
    ----------
    fn : callable
    executor : Executor, optional
        Where it will run (a forked pool can run a ``__main__`` function).
    """
    import pickle

    try:
        pickle.dumps(fn)
    except Exception as exc:
        raise ValueError(
            f"fn cannot be sent to worker processes ({type(exc).__name__}: {str(exc)[:80]}); "
            f"define it at the top level of an importable module"
        ) from None
    ctx = getattr(executor, "_mp_context", None)
    forked = ctx is not None and ctx.get_start_method() == "fork"
    if getattr(fn, "__module__", None) == "__main__" and not forked:
        raise ValueError(
            f"fn {getattr(fn, '__qualname__', fn)!r} is defined in __main__ (a notebook or a script): "
            f"workers that start afresh cannot import it; move it into a module, or pass "
            f"executor='serial'"
        )
