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

**An entry is data, never code.**  A built book or a memo folder travels (a CI artifact, a
course's shared drive), so an entry is read by :class:`DataUnpickler`, which builds only the
types of a whitelist -- the library's dataclasses and the classes that declare their state plain
data (an explorer: its traces, not its plotly figure), numpy arrays, scalars and dtypes, and the
builtin containers -- and refuses every other global: no function is ever called on load, so
a crafted entry cannot run a command.  Each entry carries its full key, checked on load: an
entry copied from another call is not this call's value.  Any unreadable, foreign, mismatched
or refused entry, and any folder that cannot be searched or written, is recomputed (said on
stderr with ``GRAVALIGN_DEBUG=1``), never trusted; entries are written whole (a temporary
sibling renamed into place).
"""

from __future__ import annotations

import hashlib
import os
import pathlib
import pickle
import sys
import time
from functools import lru_cache

__all__ = ["DataUnpickler", "memo", "last_seconds", "memo_dir", "library_hash"]

#: globals an entry may name besides the library's dataclasses (module, name)
_SAFE_GLOBALS = {
    ("numpy", "ndarray"),
    ("numpy", "dtype"),
    ("numpy.core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"),
    ("numpy._core.multiarray", "scalar"),
    ("numpy._core.numeric", "_frombuffer"),
    ("numpy.core.numeric", "_frombuffer"),
    ("builtins", "complex"),
    ("builtins", "set"),
    ("builtins", "frozenset"),
    ("builtins", "slice"),
    ("builtins", "range"),
    ("collections", "OrderedDict"),
}
_MAGIC = "gravalign-memo-1"


class DataUnpickler(pickle.Unpickler):
    """An unpickler that builds data only: the dataclasses of ``gravalign`` and its classes that
    declare their state plain data (``__memo_data__``), numpy arrays, and the globals of
    :data:`_SAFE_GLOBALS`; any other global (a function, ``os.system``, a class of
    another package) raises :class:`pickle.UnpicklingError` before anything is called.
    """

    def find_class(self, module, name):
        """The global ``module.name`` if it is data (see the class), else UnpicklingError."""
        import dataclasses

        if (module, name) in _SAFE_GLOBALS:
            return super().find_class(module, name)
        if module == "numpy.dtypes" and name.endswith("DType") and name.isalnum():  # dtype classes
            return super().find_class(module, name)
        if module == "gravalign" or module.startswith("gravalign."):
            obj = super().find_class(module, name)
            if isinstance(obj, type) and (dataclasses.is_dataclass(obj) or _declared_data(obj)):
                return obj
        raise pickle.UnpicklingError(f"memo entries hold data only; {module}.{name} is not allowed")


def _declared_data(cls) -> bool:
    """True for a library class that declares its pickled state plain data (``__memo_data__``,
    e.g. :class:`gravalign.explorers.Explorer`) and restores it without a method of its own (no
    ``__setstate__`` or ``__reduce__``, nor one inherited: loading sets the instance's attributes, nothing runs).
    """
    own = [k for k in cls.__mro__ if k is not object]  # an inherited method would run as well
    return cls.__dict__.get("__memo_data__") is True and not any(
        m in k.__dict__ for k in own for m in ("__setstate__", "__reduce__", "__reduce_ex__")
    )


def _debug(msg: str) -> None:
    if os.environ.get("GRAVALIGN_DEBUG"):
        print(f"gravalign.memo: {msg}", file=sys.stderr)


def _load(path: pathlib.Path, key: str):
    """(seconds, value) of the entry at ``path`` if it is a whole entry of ``key``; else None."""
    try:
        with path.open("rb") as fh:
            entry = DataUnpickler(fh).load()
    except FileNotFoundError:
        return None
    except (Exception, SystemExit) as exc:  # truncated, foreign, refused, unreadable
        _debug(f"{path.name}: not loaded ({type(exc).__name__}: {str(exc)[:120]}); computing")
        return None
    if not (
        isinstance(entry, tuple)
        and len(entry) == 4
        and entry[0] == _MAGIC
        and entry[1] == key
        and isinstance(entry[2], float)
    ):
        _debug(f"{path.name}: not an entry of this call; computing")
        return None
    return entry[2], entry[3]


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
    containers and dataclasses item by item, anything else by ``repr``.
    """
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
        return (
            f"{type(obj).__qualname__}("
            + ",".join(f"{f.name}={_fingerprint(getattr(obj, f.name))}" for f in dataclasses.fields(obj))
            + ")"
        )
    if hasattr(obj, "__dict__") and not callable(obj) and type(obj).__repr__ is object.__repr__:
        return f"{type(obj).__qualname__}({_fingerprint(vars(obj))})"
    return repr(obj)


def _key(fn, args, kwargs, exclude) -> str:
    parts = [
        f"{fn.__module__}.{fn.__qualname__}",
        _fingerprint(args),
        _fingerprint({k: v for k, v in sorted(kwargs.items()) if k not in exclude}),
        library_hash(),
    ]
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
    if os.environ.get("GRAVALIGN_STATIC_BOOK") != "1":
        got = _load(path, key)
        if got is not None:
            _LAST.update(seconds=got[0], loaded=True)
            return got[1]
    t0 = time.perf_counter()
    value = fn(*args, **kwargs)
    seconds = time.perf_counter() - t0
    _LAST.update(seconds=seconds, loaded=False)
    try:
        from gravalign.output import atomic_write

        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(
            path, lambda fh: pickle.dump((_MAGIC, key, float(seconds), value), fh, protocol=pickle.HIGHEST_PROTOCOL)
        )
    except Exception as exc:  # not picklable, read-only disk: just do not store
        _debug(f"{path.name}: not stored ({type(exc).__name__}: {str(exc)[:120]})")
    return value


def last_seconds() -> float:
    """The computation time of the last :func:`memo` result, s (its own, also when loaded).

    Returns
    -------
    float
    """
    return _LAST["seconds"]
