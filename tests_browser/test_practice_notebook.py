"""A student's session with a practice notebook in a real JupyterLab (issue #25).

The practice notebook of the Kalman chapter (``python -m gravalign practice --chapter kalman``:
solutions removed, an answer cell and a check cell after each exercise) is opened in JupyterLab
(headless Debian Chromium via Playwright, ``bench/live_notebook.py``) and run as a student does:

* Run All finishes without a traceback and prints no verdict: every check cell says
  "no answer yet", none says right or not right;
* no solution (its code, its prose) is on the page -- until ``ga.lessons.solution("kalman-1")`` is run in a
  new cell, which then shows it (so the absence above is not a blind check);
* the right answer, computed in this process by the exercise's own solver
  (``gravalign.lessons.exercises.expected``), typed into the answer cell and run with its check
  cell, is called right;
* each recorded mistake of the exercise (its value from ``mistake_value``) typed in the same way
  gets a "not right" verdict that names it (the mistake's hint).

The chapter's heavy results come from the book build's store when the book was built first.
Skipped without Chromium or JupyterLab outside CI; in CI (``CI`` set) their absence fails.  Times
are printed, never asserted.
"""

import re
import subprocess
import sys

import pytest
from book_server import ROOT
from lab_helpers import bench, normalise, require_lab, wait_for_book_build, wait_markdown_rendered

from gravalign.lessons.exercises import EXERCISES, expected, ids, mistake_value

CHAPTER = "kalman"
IDS = ids(CHAPTER)
MISTAKES = [(i, m.name) for i in IDS for m in EXERCISES[i].mistakes]
#: a verdict of check(): "<id>: right (...)" or "<id>: not right: ..."
VERDICT = re.compile(r"\b[a-z_]+-\d+: (?:right\b|not right\b)")


@pytest.fixture(scope="module")
def student(request, tmp_path_factory):
    """(bench module, page): the chapter's practice notebook open in JupyterLab, after Run All."""
    require_lab()
    wait_for_book_build(request)
    out = tmp_path_factory.mktemp("practice") / "notebooks"
    subprocess.run(
        [sys.executable, "-m", "gravalign", "practice", "--out", str(out), "--chapter", CHAPTER],
        check=True,
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    b = bench()
    with b.open_in_lab(f"{CHAPTER}.ipynb", root=out) as (page, _url, _token):
        seconds = b.run_all(page)
        print(f"\n{CHAPTER} practice notebook: Run All {seconds:.1f} s")
        wait_markdown_rendered(page)
        yield b, page


def _set_and_check(b, page, ex_id, value) -> str:
    """Type ``answer = value`` into the answer cell of ``ex_id``, run it and its check cell; the
    check cell's output text."""
    answer = b.code_cell(page, f"# your answer to {ex_id}")
    b.set_source(page, answer, f"answer = {value!r}   # your answer to {ex_id}")
    b.run_cell(page, answer)
    return b.run_cell(page, b.code_cell(page, f'check("{ex_id}", answer)'))


def test_run_all_prints_no_verdict(student):
    b, page = student
    tracebacks = page.evaluate(
        "document.querySelectorAll('.jp-Notebook [data-mime-type=\"application/vnd.jupyter.error\"]').length"
    )
    assert tracebacks == 0, "a cell raised on Run All"
    for ex_id in IDS:
        out = normalise(b.cell_output(b.code_cell(page, f'check("{ex_id}", answer)')))
        assert f"{ex_id}: no answer yet" in out, f"check cell of {ex_id} after Run All: {out!r}"
    outputs = normalise(" ".join(page.locator(".jp-Notebook .jp-OutputArea").all_inner_texts()))
    assert VERDICT.search(outputs) is None, f"a verdict on Run All: {VERDICT.search(outputs).group(0)!r}"


def _solutions() -> dict:
    """The book's solutions of the chapter, read from its source (not from the library): per
    solution label (``ex-kalman-1``), the lines a reader would see only there -- its code (not the
    imports and the check calls, which the practice notebook has too) and the starts of its prose
    sentences (without math or roles, which render differently)."""
    text = (ROOT / "book" / f"{CHAPTER}.md").read_text(encoding="utf-8")
    out = {}
    for label, body in re.findall(r":::\{solution-start\} (\S+)\n(.*?):::\{solution-end\}", text, flags=re.S):
        code_blocks = re.findall(r"```\{code-cell\}[^\n]*\n(.*?)\n```", body, flags=re.S)
        code = [
            ln.strip()
            for blk in code_blocks
            for ln in blk.splitlines()
            if len(ln.strip()) >= 25 and not re.match(r"(from|import)\s", ln.strip()) and "check(" not in ln
        ]
        prose = re.sub(r"```\{code-cell\}.*?\n```", " ", body, flags=re.S)
        prose = " ".join(ln for ln in prose.splitlines() if not re.match(r"\s*(:::|:class:|\+\+\+)", ln))
        sentences = [
            normalise(t)[:40]
            for t in re.split(r"(?<=[.:;])\s+", normalise(prose))
            if len(t) >= 40 and not re.search(r"[$`{}]", t[:40])
        ]
        out[label] = {"code": code, "prose": sentences}
    return out


SOLUTIONS = _solutions()
_ASKED = {}  #: exercise id -> the output of its solution() cell, asked once


def test_no_solution_until_asked(student):
    b, page = student
    assert set(SOLUTIONS) == {"ex-kalman-1", "ex-kalman-2"}, SOLUTIONS.keys()
    markers = [m for sol in SOLUTIONS.values() for m in sol["code"] + sol["prose"]]
    assert len(markers) > 5, "too few lines of the solutions found to look for"
    shown = normalise(page.locator(".jp-Notebook").inner_text())
    visible = [m for m in markers if normalise(m) in shown]
    assert visible == [], f"solution text on the page before solution() was called: {visible[:3]}"
    assert "Solution of" not in shown and "{solution" not in shown


def _ask_solution(b, page, ex_id) -> str:
    """Run ``ga.lessons.solution(ex_id)`` in a new cell below the exercise's check cell; its output text."""
    b.run_cell(page, b.code_cell(page, f'check("{ex_id}", answer)'))  # leaves the cell selected
    page.keyboard.press("Escape")
    page.keyboard.press("b")  # command mode: a new cell below
    page.keyboard.press("Enter")
    page.keyboard.insert_text(f'ga.lessons.solution("{ex_id}")')
    return normalise(b.run_cell(page, b.code_cell(page, f'ga.lessons.solution("{ex_id}")')))


@pytest.mark.parametrize(
    "ex_id, label, part",
    [("kalman-1", "ex-kalman-1", "code"), ("kalman-2", "ex-kalman-2", "code"), ("kalman-2", "ex-kalman-2", "prose")],
)
def test_solution_call_shows_the_books_solution(student, ex_id, label, part):
    b, page = student
    out = _ask_solution(b, page, ex_id) if ex_id not in _ASKED else _ASKED[ex_id]
    _ASKED[ex_id] = out
    assert f"Solution of {ex_id}" in out, out[:300]
    wanted = SOLUTIONS[label][part]
    assert wanted, f"no {part} in the book's solution {label}"
    missing = [m for m in wanted if normalise(m) not in out]
    assert missing == [], f"solution({ex_id!r}) does not show the book's {part}: {missing[:2]}"


@pytest.mark.parametrize("ex_id", IDS)
def test_right_answer_is_right(student, ex_id):
    b, page = student
    value = expected(ex_id)  # the exercise's own solver, in this process
    out = normalise(_set_and_check(b, page, ex_id, float(value)))
    print(f"{ex_id} = {value!r}: {out}")
    assert f"{ex_id}: right" in out, out


@pytest.mark.parametrize("ex_id, name", MISTAKES, ids=[f"{i}:{n}" for i, n in MISTAKES])
def test_mistake_is_named(student, ex_id, name):
    b, page = student
    mistake = next(m for m in EXERCISES[ex_id].mistakes if m.name == name)
    value = mistake_value(ex_id, name)
    out = normalise(_set_and_check(b, page, ex_id, value))
    print(f"{ex_id}, {name} = {value!r}: {out}")
    assert f"{ex_id}: not right" in out, out
    assert normalise(mistake.hint) in out, f"the verdict does not name {name!r}: {out}"
