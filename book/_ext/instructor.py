"""Sphinx extension: the instructor build — the book without the exercises' solutions.

``GRAVALIGN_INSTRUCTOR=1 jupyter-book build .`` writes ``_build/html`` with every exercise and
no solution: the solution admonitions (sphinx-exercise's ``solution`` and the gated
``solution-start`` ... ``solution-end`` with the code cells between them) are removed from the
pages, and the chapters' ``.ipynb`` downloads (:mod:`notebook_download`) lose the solution
cells.  Without the variable (or with ``GRAVALIGN_INSTRUCTOR=0``) the book is the reader's
one, solutions collapsed.

Jupyter Book 1's ``_config.yml`` is static YAML, so the switch is an environment variable
read here into the Sphinx config value ``gravalign_instructor`` (rebuild kind ``"html"``):
switching it rewrites every page from the cached doctrees (nothing is executed again), and
the build still *executes* every solution (the doctrees hold them; they are dropped at
writing), so the instructor build proves the solutions too.

(sphinx-exercise's own ``hide_solutions: True`` drops the ``solution-start`` node but leaves
the code cells of a gated solution on the page; hence this extension.)

Both books side by side: after the reader's build, ``python book/_ext/instructor.py DIR``
writes the instructor book to ``DIR/_build/html`` and leaves ``_build/html`` as it is
(:func:`build_beside`: the build's caches copied to ``DIR``, then the switch; nothing is
executed again, about 15 s).  The browser test of the instructor book uses the same function.
"""
from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

ENV = "GRAVALIGN_INSTRUCTOR"


def instructor_mode() -> bool:
    """True when ``GRAVALIGN_INSTRUCTOR`` is set to ``1`` (or ``true``/``yes``)."""
    value = os.environ.get(ENV, "").strip().lower()
    if value in ("", "0", "false", "no"):
        return False
    if value in ("1", "true", "yes"):
        return True
    raise ValueError(f"{ENV} must be 1 (instructor build, no solutions) or 0 / unset, got {value!r}")


def strip_solution_cells(nb) -> int:
    """:func:`gravalign.lessons.practice.strip_solutions` (the one home of the rule): the solution
    cells removed from ``nb`` in place; returns how many."""
    from gravalign.lessons.practice import strip_solutions
    return strip_solutions(nb)


#: what a rebuild needs from a finished build to write pages without executing anything: the
#: doctrees, jupyter-cache's executed notebooks, and the executed notebooks that cross-page
#: ``{glue}`` references read
CACHES = (".doctrees", ".jupyter_cache", "jupyter_execute")
MARKER = ".gravalign-instructor"      #: the file that says an instructor _build was written by build_beside


def build_beside(root, out, warnings_are_errors: bool = True) -> pathlib.Path:
    """Write the instructor book beside the reader's: ``out/_build/html``.

    Parameters
    ----------
    root : path-like
        The book's folder (``_config.yml``), holding a finished reader's build in ``_build``.
    out : path-like
        Output folder (created).  An earlier instructor build there (its ``_build`` holds the
        :data:`MARKER` this function writes) is replaced, whole, after the new one succeeded; a
        ``_build`` that it did not write is refused, never deleted.
    warnings_are_errors : bool
        Pass ``-W`` (as the README's build does).

    Returns
    -------
    pathlib.Path
        ``out/_build/html``.

    Raises
    ------
    ValueError
        ``root`` holds no finished build; ``out`` is empty, ``root``, ``root/_build``, inside its
        caches or ``_build/html``, under a file, not writable, or holds a ``_build`` of another
        program.
    RuntimeError
        The build failed (its log in the message).
    """
    if not isinstance(out, (str, os.PathLike)) or not str(out).strip():
        raise ValueError(f"out must be a folder path (not empty), got {out!r:.60}")
    root, out = pathlib.Path(root).resolve(), pathlib.Path(out).resolve()
    built = root / "_build"
    missing = [c for c in CACHES + ("html",) if not (built / c).is_dir()]
    if missing:
        raise ValueError(f"root must hold a finished book build: {built} lacks {', '.join(missing)} "
                         "(run the README's book command first)")
    if out == root or out == built or any((built / c) in (out, *out.parents) for c in CACHES + ("html",)):
        raise ValueError(f"out must be neither the book's folder, its _build, nor inside its caches or "
                         f"_build/html, got {out}")
    for p in (out, *out.parents):
        if p.exists() and not p.is_dir():
            raise ValueError(f"out must be a folder (created if missing), but {p} is a file")
    target = out / "_build"
    marker = target / MARKER
    if target.exists() and not marker.is_file() and (not target.is_dir() or any(target.iterdir())):
        raise ValueError(f"out holds a _build this program did not create ({target}): it is left as it is; "
                         f"give an empty or new folder")
    try:
        # build in a temporary sibling, then swap it in: the old instructor book stays whole until then
        out.mkdir(parents=True, exist_ok=True)
        stage = pathlib.Path(tempfile.mkdtemp(prefix=".instructor-", dir=out))
        (stage / MARKER).write_text("written by book/_ext/instructor.py; replaced by its next run\n")
        for c in CACHES:
            shutil.copytree(built / c, stage / c, symlinks=True)
    except OSError as exc:
        raise ValueError(f"out cannot be written ({exc.strerror or exc}): {out}") from None
    out_stage = stage.parent / (stage.name + "-out")
    jb = pathlib.Path(sys.executable).with_name("jupyter-book")
    # --path-output X writes X/_build: the stage's caches are moved under a folder of their own
    out_stage.mkdir()
    stage.rename(out_stage / "_build")
    cmd = [str(jb if jb.exists() else "jupyter-book"), "build", str(root), "--path-output", str(out_stage)]
    if warnings_are_errors:
        cmd.append("-W")
    proc = subprocess.run(cmd, cwd=root, env={**os.environ, ENV: "1"}, capture_output=True, text=True)
    if proc.returncode != 0:
        shutil.rmtree(out_stage, ignore_errors=True)          # ours: the stage this run made
        raise RuntimeError(f"the instructor build failed ({' '.join(cmd)}):\n{proc.stdout[-4000:]}{proc.stderr[-4000:]}")
    if target.exists():
        # replaced only if it is still ours (the marker) or an empty folder: checked again here, as
        # it may have changed during the build; the old one is moved into a fresh folder of our own
        if not marker.is_file() and (not target.is_dir() or any(target.iterdir())):
            shutil.rmtree(out_stage, ignore_errors=True)      # ours: the stage this run made
            raise ValueError(f"out's _build changed during the build and is not ours ({target}): it is left")
        old = pathlib.Path(tempfile.mkdtemp(prefix=".instructor-old-", dir=out))
        target.rename(old / "_build")
        (out_stage / "_build").rename(target)
        shutil.rmtree(old, ignore_errors=True)                 # ours: the folder just made, holding our old build
    else:
        (out_stage / "_build").rename(target)
    out_stage.rmdir()
    return target / "html"


def _set_mode(app, config):
    config.gravalign_instructor = instructor_mode()


def _strip(app, doctree, docname):
    if not app.config.gravalign_instructor:
        return
    from sphinx_exercise.nodes import solution_node
    for node in list(doctree.findall(solution_node)):
        node.parent.remove(node)


def setup(app):
    app.add_config_value("gravalign_instructor", False, "html")
    app.connect("config-inited", _set_mode)
    app.connect("doctree-resolved", _strip)
    return {"parallel_read_safe": True, "parallel_write_safe": True}


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python book/_ext/instructor.py OUT   (writes OUT/_build/html; a reader's build first)")
    try:
        print(build_beside(pathlib.Path(__file__).resolve().parents[2], sys.argv[1]))
    except (ValueError, RuntimeError) as exc:
        sys.exit(f"error: {exc}")
    except KeyboardInterrupt:
        sys.exit("interrupted: no instructor book written")
