"""The stamp of a clean build: after an HTML build that ended with no warning, ``_build/.gravalign-build-ok``
holds the digest of every source the book depends on (the chapters, the library, the configuration,
the pinned requirements).  The test session (``conftest.py``) reuses such a build when the digest
still matches, instead of deleting the book the README's book command has just built and building
it again; anything changed, or a build with a warning, leaves no stamp and the tests build anew.
"""

from __future__ import annotations

import hashlib
import os
import pathlib

STAMP = ".gravalign-build-ok"
#: what the built book depends on, relative to the project root
SOURCES = ("book", "gravalign", "_config.yml", "_toc.yml", "requirements.txt", "pyproject.toml")


def sources_digest(root) -> str:
    """sha256 over the relative paths and bytes of every file of :data:`SOURCES` (caches skipped)."""
    root = pathlib.Path(root)
    h = hashlib.sha256()
    for name in SOURCES:
        p = root / name
        files = [p] if p.is_file() else sorted(q for q in p.rglob("*") if q.is_file()) if p.is_dir() else []
        for f in files:
            rel = f.relative_to(root).as_posix()
            if "__pycache__" in rel or rel.endswith((".pyc", ".pyo")) or "/.ipynb_checkpoints/" in rel:
                continue
            h.update(rel.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def _finished(app, exc) -> None:
    out = pathlib.Path(app.outdir).parent
    stamp = out / STAMP
    if stamp.exists():
        stamp.unlink()
    clean = exc is None and app.builder.name == "html" and getattr(app, "_warncount", 1) == 0
    if clean and not os.environ.get("GRAVALIGN_INSTRUCTOR"):  # the reader's book only
        root = pathlib.Path(app.srcdir)
        stamp.write_text(sources_digest(root) + "\n", encoding="utf-8")


def setup(app):
    app.connect("build-finished", _finished, priority=900)  # after the other extensions' work
    return {"parallel_read_safe": True, "parallel_write_safe": True}
