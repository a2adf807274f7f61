"""A clean clone (issue #25): every chapter is stored in the exact form jupytext writes it, so
opening it in JupyterLab and saving (or autosaving) leaves ``git status`` clean; the practice
notebooks hold no solution and Run All prints no verdict."""

import pathlib

import jupytext
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHAPTERS = [p for p in sorted((ROOT / "book").glob("*.md")) if "kernelspec:" in p.read_text(encoding="utf-8")[:600]]


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_chapter_round_trips_through_jupytext_byte_for_byte(path):
    text = path.read_text(encoding="utf-8")
    nb = jupytext.read(path)
    nb.metadata.setdefault("language_info", {"name": "python", "version": "3.11"})  # what a kernel adds
    assert jupytext.writes(nb, fmt="md:myst") == text


@pytest.mark.parametrize(
    "path", [p for p in CHAPTERS if "{exercise}" in p.read_text(encoding="utf-8")], ids=lambda p: p.name
)
def test_practice_notebook_has_questions_not_answers(path):
    from gravalign.lessons.exercises import EXERCISES
    from gravalign.lessons.practice import practice_notebook

    nb = practice_notebook(jupytext.read(path), path.stem)
    src = "\n".join(c["source"] for c in nb.cells)
    assert "{solution-start}" not in src and "{solution-end}" not in src
    ids = [k for k, e in EXERCISES.items() if e.chapter == path.stem]
    for ex_id in ids:
        assert f'check("{ex_id}", answer)' in src, ex_id
    # the solutions' own code is gone: the line that checks the solution's answer is not there
    assert not any(
        f'check("{ex_id}", ' in c["source"] and "answer)" not in c["source"]
        for c in nb.cells
        for ex_id in ids
        if c["cell_type"] == "code"
    )
    assert len({c["id"] for c in nb.cells}) == len(nb.cells)


def test_solution_on_request_runs_nothing():
    from gravalign.lessons import solution

    s = solution("kalman-1")
    text = getattr(s, "data", s)
    assert 'check("kalman-1"' in text and "Solution of `kalman-1`" in text
    with pytest.raises(ValueError, match="exercise_id must be one of"):
        solution("nope")


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_practice_notebook_markdown_needs_no_book_build(path):
    """What only the book's build resolves is written out in the practice notebook's Markdown
    (JupyterLab's MyST renderer knows neither myst-nb's glue nor other pages' equation numbers and
    citations): no glue role or directive, no {eq}/{cite}/{doc}/{ref} role is left; every {eq}`eqN`
    of the source becomes "(N)", every citation key its author and year from references.bib."""
    import re

    from gravalign.lessons.practice import practice_notebook

    source = path.read_text(encoding="utf-8")
    nb = practice_notebook(jupytext.read(path), path.stem)
    md = "\n".join(c["source"] for c in nb.cells if c["cell_type"] == "markdown")
    left = re.findall(r"\{(?:eq|cite|cite:p|cite:t|doc|ref|numref|glue:text|glue:md|glue:figure)\}", md)
    assert left == [], f"{path.name}: {sorted(set(left))} left in the practice notebook"
    bib = (ROOT / "book" / "references.bib").read_text(encoding="utf-8")
    for key in set(k.strip() for ks in re.findall(r"\{cite(?::[pt])?\}`([^`]+)`", source) for k in ks.split(",")):
        entry = re.search(r"@\w+\{" + re.escape(key) + r",(.*?)\n\}", bib, re.S).group(1)
        year = re.search(r"year\s*=\s*\{(\d{4})\}", entry)
        surname = re.search(r"(?:author|editor)\s*=\s*\{([^,{}]+),", entry)
        for part in (surname.group(1).strip() if surname else None, year.group(1) if year else None):
            assert part is None or part in md, f"{path.name}: citation {key}: {part!r} not in the practice notebook"
    for n in set(re.findall(r"\{eq\}`eq(\d+)`", source)):
        assert f"({n})" in md, f"{path.name}: eq. ({n}) not written out"


def test_solution_keeps_its_last_words():
    """The prose that closes a solution shares its Markdown cell with the {solution-end} fence
    (kalman-2's answer to "which sensor limits the anomaly now, and why?"): solution() shows it,
    with the book-only roles written out."""
    from gravalign.lessons import solution

    text = getattr(solution("kalman-2"), "data", "")
    assert "With the paper's accelerometers every component sits at" in text
    assert "of eq. (3)" in text and "{eq}" not in text


def test_ruff_is_clean_from_the_project_root_as_a_user_runs_it(tmp_path):
    """A bare `ruff check` and `ruff format --check` in the root pass, even after the README's
    practice command wrote its notebooks there (generated files are excluded, .gitignore'd)."""
    import shutil
    import subprocess
    import sys

    ruff = shutil.which("ruff") or str(pathlib.Path(sys.executable).parent / "ruff")
    for args in (["check"], ["format", "--check"]):
        r = subprocess.run([ruff, *args], cwd=ROOT, capture_output=True, text=True)
        assert r.returncode == 0, (args, r.stdout[-2000:], r.stderr[-500:])
    gi = (ROOT / ".gitignore").read_text(encoding="utf-8")
    for written in ("/practice/", "/study.nc", "/my-report/"):
        assert written in gi
