"""Heavy chapter results kept on disk, so that a live notebook runs top to bottom in a minute.

The book's build computes every result (``GRAVALIGN_STATIC_BOOK=1``: never read from disk) and
stores the heavy ones; a live notebook of the same checkout then loads them instead of
recomputing: same function, same arguments, same library source (the key hashes every
``gravalign/**/*.py`` file, numpy's and Python's versions), so a loaded result is the one the
library would compute now.  Any change of the library or of the arguments is a new key, and a
missing or unreadable entry is computed (and stored).  A cell that shows a computation time
takes it from :func:`last_seconds` (the computation's own time, also when loaded).

Where: ``$GRAVALIGN_MEMO_DIR`` if set; else ``_build/.gravalign_memo`` of the checkout that
holds the package (the book's ``_config.yml`` beside it); else ``~/.cache/gravalign/memo``.
"""
from __future__ import annotations

import hashlib
import os
import pathlib
import pickle
import sys
import tempfile
import time
from functools import lru_cache

__all__ = ["memo", "last_seconds", "memo_dir", "library_hash"]

_LAST = {"seconds": float("nan"), "loaded": False}


@lru_cache(maxsize=1)
def library_hash() -> str:
    """sha256 of every source file of the package, numpy's and Python's versions (hex).

    Returns
    -------
    str
    """
    import numpy as np
    root = pathlib.Path(__file__).resolve().parents[1]
    h = hashlib.sha256(f"{sys.version}|{np.__version__}".encode())
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def memo_dir() -> pathlib.Path:
    """The directory of the stored results (see the module's docstring).

    Returns
    -------
    pathlib.Path
    """
    env = os.environ.get("GRAVALIGN_MEMO_DIR")
    if env:
        return pathlib.Path(env)
    checkout = pathlib.Path(__file__).resolve().parents[2]
    if (checkout / "_config.yml").is_file():
        return checkout / "_build" / ".gravalign_memo"
    return pathlib.Path.home() / ".cache" / "gravalign" / "memo"


def _fingerprint(obj) -> str:
    """A text that determines ``obj``: arrays by their bytes (numpy's repr rounds to 8 digits),
    containers and dataclasses item by item, anything else by ``repr``."""
    import dataclasses

    import numpy as np
    if isinstance(obj, np.ndarray):
        data = obj.tobytes() if obj.dtype != object else repr(obj.tolist()).encode()
        return f"ndarray({obj.dtype},{obj.shape},{hashlib.sha256(data).hexdigest()})"
    if isinstance(obj, (list, tuple)):
        return f"{type(obj).__name__}(" + ",".join(_fingerprint(x) for x in obj) + ")"
    if isinstance(obj, dict):
        return "dict(" + ",".join(f"{_fingerprint(k)}:{_fingerprint(v)}" for k, v in obj.items()) + ")"
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return f"{type(obj).__qualname__}(" + ",".join(
            f"{f.name}={_fingerprint(getattr(obj, f.name))}" for f in dataclasses.fields(obj)) + ")"
    if hasattr(obj, "__dict__") and not callable(obj) and type(obj).__repr__ is object.__repr__:
        return f"{type(obj).__qualname__}({_fingerprint(vars(obj))})"
    return repr(obj)


def _key(fn, args, kwargs, exclude) -> str:
    parts = [f"{fn.__module__}.{fn.__qualname__}", _fingerprint(args),
             _fingerprint({k: v for k, v in sorted(kwargs.items()) if k not in exclude}), library_hash()]
    return hashlib.sha256("\x1f".join(parts).encode()).hexdigest()[:32]


def memo(fn, *args, _exclude=("executor", "progress"), **kwargs):
    """``fn(*args, **kwargs)``, stored on disk; a live notebook loads it when the key matches.

    Parameters
    ----------
    fn : callable
        A library function (module-level: its qualified name is part of the key).
    *args, **kwargs
        Its arguments, part of the key: arrays by their bytes, containers and dataclasses item
        by item, anything else by ``repr`` (an object whose repr holds its address never
        matches: it is computed every time, never loaded wrongly).
    _exclude : tuple of str
        Keyword arguments that do not change the result (an executor, a progress callback) and
        are left out of the key.

    Returns
    -------
    object
        What ``fn`` returns.

    Raises
    ------
    ValueError
        ``fn`` not callable.
    """
    if not callable(fn):
        raise ValueError(f"fn must be callable, got {fn!r}")
    key = _key(fn, args, kwargs, set(_exclude))
    path = memo_dir() / f"{key}.pickle"
    if os.environ.get("GRAVALIGN_STATIC_BOOK") != "1" and path.is_file():
        try:
            with path.open("rb") as fh:
                seconds, value = pickle.load(fh)
            _LAST.update(seconds=float(seconds), loaded=True)
            return value
        except Exception:                      # a truncated or foreign file: compute instead
            pass
    t0 = time.perf_counter()
    value = fn(*args, **kwargs)
    seconds = time.perf_counter() - t0
    _LAST.update(seconds=seconds, loaded=False)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("wb", dir=path.parent, delete=False) as fh:
            tmp = fh.name
            pickle.dump((seconds, value), fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except Exception:                          # not picklable, read-only disk: just do not store
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
    return value


def last_seconds() -> float:
    """The computation time of the last :func:`memo` result, s (its own, also when loaded).

    Returns
    -------
    float
    """
    return _LAST["seconds"]
