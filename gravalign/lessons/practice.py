"""The notebook a student works in: each chapter with its exercises to do, not answers to read.

:func:`practice_notebook` turns a chapter (a MyST notebook, read by jupytext) into its practice
notebook: every solution (from ``{solution-start}`` to ``{solution-end}``) is removed, and after
each exercise come, for every answer it asks for, an empty answer cell and a check cell
(``check("kalman-1", answer)``: "no answer yet" until the student fills ``answer``), and a line
saying how to see the book's solution when wanted (:func:`solution`, which prints it and runs
nothing).  Run All then prints no answer and no verdict.  The book's ``.ipynb`` downloads are these
notebooks; ``python -m gravalign practice --out DIR`` writes them all (:func:`write_practice`).
"""

from __future__ import annotations

import pathlib
import re

__all__ = [
    "SOLUTION_END",
    "SOLUTION_START",
    "exercise_ids_in",
    "notebook_markdown",
    "practice_notebook",
    "strip_solutions",
    "write_practice",
]  # solution: gravalign.lessons.solution is its one public path

SOLUTION_START = "{solution-start}"  #: the Markdown fence that opens a gated solution
SOLUTION_END = "{solution-end}"  #: and the one that closes it
_CHECK = re.compile(r'check\("([a-z_]+-[0-9]+)"')
_ROLE = re.compile(r"\{(eq|cite|cite:p|cite:t|doc|ref|numref|glue:text|glue:md|glue)\}`([^`]*)`")
_GLUE_FIGURE = re.compile(r"^(```+|:::+)\{glue:figure\}[^\n]*\n(.*?)^\1[ \t]*$", re.S | re.M)
_BIB_ENTRY = re.compile(r"@\w+\{([^,\s]+),(.*?)\n\}", re.S)


def strip_solutions(nb) -> int:
    """Remove the cells of gated solutions from a notebook (in place).

    A solution starts at the Markdown cell that opens ``{solution-start}`` and ends with the one
    that holds ``{solution-end}`` (the chapters keep these fences in cells of their own, split by
    ``+++``); every cell from the first to the second is removed, and so is a ``{solution}``
    directive cell.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A notebook read by jupytext.

    Returns
    -------
    int
        Number of cells removed.
    """
    keep, inside, removed = [], False, 0
    for cell in nb.cells:
        src = cell.get("source", "")
        if cell.get("cell_type") == "markdown" and SOLUTION_START in src:
            inside = True
        if inside:
            removed += 1
            if cell.get("cell_type") == "markdown" and SOLUTION_END in src:
                inside = False
            continue
        if cell.get("cell_type") == "markdown" and "{solution}" in src:
            removed += 1
            continue
        keep.append(cell)
    nb.cells = keep
    return removed


def exercise_ids_in(text: str) -> list:
    """The exercise ids an exercise's text asks the student to check, in order (``check("id"``)."""
    out = []
    for m in _CHECK.finditer(text):
        if m.group(1) not in out:
            out.append(m.group(1))
    return out


def practice_notebook(nb, chapter: str = ""):
    """The practice version of a chapter notebook (in place; returned).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A chapter read by jupytext.
    chapter : str
        Its name (for the solution hint).

    Returns
    -------
    nbformat.NotebookNode
        Solutions removed; after each exercise an answer cell and a check cell per answer.
    """
    import nbformat

    from gravalign.lessons.exercises import EXERCISES

    strip_solutions(nb)
    root = pathlib.Path(__file__).resolve().parents[2]
    citations, titles = _bib_labels(root), _chapter_titles(root)
    cells = []
    for cell in nb.cells:
        if cell.get("cell_type") == "markdown":
            cell["source"] = notebook_markdown(cell.get("source", ""), citations, titles)
        cells.append(cell)
        src = cell.get("source", "")
        if cell.get("cell_type") != "markdown" or "{exercise}" not in src:
            continue
        for ex_id in exercise_ids_in(src):
            ex = EXERCISES.get(ex_id)
            unit = f", in {ex.unit}" if ex is not None and ex.unit else ""
            cells.append(
                nbformat.v4.new_markdown_cell(
                    f"**Your answer to `{ex_id}`**{unit}: replace `None` below, then run the check. "
                    "(The book's solution, when you want it: "
                    f'`ga.lessons.solution("{ex_id}")` prints it and runs nothing.)'
                )
            )
            cells.append(nbformat.v4.new_code_cell(f"answer = None   # your answer to {ex_id}{unit}"))
            cells.append(
                nbformat.v4.new_code_cell(f'ga.lessons.check("{ex_id}", answer)')  # ga: the chapter's one import
            )
    nb.cells = cells
    for i, cell in enumerate(nb.cells):  # deterministic ids (nbformat draws random ones)
        cell["id"] = f"cell-{i}"
    return nb


def _bib_labels(root: pathlib.Path) -> dict:
    """Citation key -> "Author Year" from ``book/references.bib`` (first author's surname, "et
    al." past two; the editor where there is no author; the key where the file is absent).
    """
    path = root / "book" / "references.bib"
    out = {}
    if not path.is_file():
        return out
    for key, body in _BIB_ENTRY.findall(path.read_text(encoding="utf-8")):
        fields = dict((k.lower(), v) for k, v in re.findall(r"(\w+)\s*=\s*\{((?:[^{}]|\{[^{}]*\})*)\}", body))
        who = fields.get("author") or fields.get("editor") or fields.get("title", key)
        names = [n.split(",")[0].strip() for n in who.split(" and ")]
        person = names[0] if len(names) == 1 else (" & ".join(names) if len(names) == 2 else f"{names[0]} et al.")
        out[key] = f"{person} {fields['year']}" if "year" in fields else person
    return out


def _chapter_titles(root: pathlib.Path) -> dict:
    """Chapter name -> its first heading (``book/<name>.md``)."""
    out = {}
    for p in sorted((root / "book").glob("*.md")):
        m = re.search(r"^# (.+)$", p.read_text(encoding="utf-8"), re.M)
        out[p.stem] = m.group(1).strip() if m else p.stem
    return out


def notebook_markdown(src: str, citations=None, titles=None) -> str:
    """A chapter's Markdown as a notebook shows it without the book's build: what only the book
    resolves is written out (JupyterLab's MyST renderer, jupyterlab-myst, knows neither myst-nb's
    glue nor the equation numbers and citations of other pages).

    ``{eq}`eq3``` becomes "(3)" (the paper's equation numbers, :doc:`notation`);
    ``{cite}`key``` "(Author Year)" from the book's bibliography; ``{doc}`name``` a link to the
    chapter's notebook under its title; ``{ref}`text <label>``` its text; a glued number
    ``{glue:text}`name:.3g``` the value's name in code style (the book prints the number; the
    notebook computes it in the cell that glues it); a ``{glue:figure}`` directive its caption (the
    figure itself is the output of the cell that draws it).

    Parameters
    ----------
    src : str
        Markdown of one cell.
    citations, titles : dict, optional
        Key -> "Author Year", chapter -> title (default: read from the book's sources).

    Returns
    -------
    str

    Examples
    --------
    >>> notebook_markdown("eq. {eq}`eq3` and {glue:text}`sigma_g3:.3g` mGal", {}, {})
    'eq. (3) and `sigma_g3` mGal'
    """
    root = pathlib.Path(__file__).resolve().parents[2]
    citations = _bib_labels(root) if citations is None else citations
    titles = _chapter_titles(root) if titles is None else titles

    def figure(m):
        body = [ln for ln in m.group(2).splitlines() if not re.match(r"\s*:\w[\w-]*:", ln)]
        caption = " ".join(ln.strip() for ln in body if ln.strip())
        return f"*Figure (the output above):* {caption}" if caption else "*Figure: the output above.*"

    def role(m):
        kind, target = m.group(1), m.group(2).strip()
        text, label = (
            (target.rsplit("<", 1)[0].strip(), target.rsplit("<", 1)[1].rstrip(">").strip())
            if target.endswith(">") and "<" in target
            else ("", target)
        )
        if kind == "eq":
            n = re.fullmatch(r"eq(\d+)", label)
            return f"({n.group(1)})" if n else f"({text or label})"
        if kind.startswith("cite"):
            return "(" + "; ".join(citations.get(k.strip(), k.strip()) for k in label.split(",")) + ")"
        if kind == "doc":
            name = label.split("/")[-1]
            return f"[{text or titles.get(name, name)}]({name}.ipynb)"
        if kind in ("ref", "numref"):
            return text or "the figure"
        name = label.split("::")[-1].split(":")[0]
        return f"`{name}`"

    return _ROLE.sub(role, _GLUE_FIGURE.sub(figure, src))


def _chapter_path(chapter: str) -> pathlib.Path | None:
    root = pathlib.Path(__file__).resolve().parents[2]
    p = root / "book" / f"{chapter}.md"
    return p if p.is_file() else None


def solution(exercise_id: str):
    """The book's solution of an exercise, as Markdown (its prose and code, from the chapter's
    source); nothing of it is run.

    Parameters
    ----------
    exercise_id : str
        E.g. ``"kalman-3"``.

    Returns
    -------
    IPython.display.Markdown or str
        A notebook shows it; elsewhere, the text.
    """
    from gravalign.lessons.exercises import EXERCISES

    if not isinstance(exercise_id, str) or exercise_id not in EXERCISES:
        raise ValueError(f"exercise_id must be one of {', '.join(EXERCISES)}, got {exercise_id!r:.40}")
    ex = EXERCISES[exercise_id]
    path = _chapter_path(ex.chapter)
    if path is None:
        return (
            f"{exercise_id}: the solution is in the built book's chapter {ex.chapter!r} (its collapsed "
            f"'Solution' below the exercise); this installation has no book sources"
        )
    from gravalign._optional import optional_import

    jupytext = optional_import("jupytext", "reading a chapter's solution")
    nb = jupytext.read(path)
    inside, parts = False, []
    for cell in nb.cells:
        src = cell.get("source", "")
        if cell.get("cell_type") == "markdown" and SOLUTION_START in src:
            inside = True
            body = []
            continue
        if inside:
            if cell.get("cell_type") == "markdown" and SOLUTION_END in src:
                inside = False
                before = src.split(SOLUTION_END)[0].rsplit("\n", 1)[0] if "\n" in src.split(SOLUTION_END)[0] else ""
                if before.strip():  # the solution's last words share the closing fence's cell
                    body.append(notebook_markdown(before.strip()))
                text = "\n\n".join(body)
                if f'check("{exercise_id}"' in text:
                    parts.append(text)
                continue
            body.append(f"```python\n{src}\n```" if cell.get("cell_type") == "code" else notebook_markdown(src))
    text = f"**Solution of `{exercise_id}`** (from the book; run it yourself if you like):\n\n" + (
        "\n\n".join(parts) or "(not found in the chapter)"
    )
    try:
        from IPython.display import Markdown

        return Markdown(text)
    except ImportError:
        return text


def write_practice(out, chapters=None) -> list:
    """Write the practice notebook of every chapter (or of ``chapters``) into ``out``.

    ``out`` is claimed (:func:`gravalign.output.claim_dir`): created, or taken if empty or written
    by this function before; each notebook is written whole.

    Parameters
    ----------
    out : path
        Folder.
    chapters : sequence of str, optional
        Chapter names (default: every chapter with exercises).

    Returns
    -------
    list of str
        The files written.
    """
    from gravalign._optional import optional_import

    jupytext = optional_import("jupytext", "writing the practice notebooks")
    from gravalign.lessons.exercises import EXERCISES
    from gravalign.output import atomic_write_text, check_output_dir, claim_dir

    known = sorted({e.chapter for e in EXERCISES.values()})
    chapters = known if chapters is None else list(chapters)
    bad = [c for c in chapters if c not in known]
    if bad:
        raise ValueError(f"chapters must be among {', '.join(known)}, got {bad}")
    missing = [c for c in chapters if _chapter_path(c) is None]
    if missing:
        raise ValueError(
            f"the book's sources (book/*.md) are not beside this installation: {missing}; run it "
            f"from a clone of the repository"
        )
    check_output_dir(out, "out", file_names=[f"{c}.ipynb" for c in chapters])
    folder = claim_dir(out, "out")
    files = []
    for c in chapters:
        nb = practice_notebook(jupytext.read(_chapter_path(c)), c)
        files.append(str(atomic_write_text(folder / f"{c}.ipynb", jupytext.writes(nb, fmt="ipynb"))))
    return files
