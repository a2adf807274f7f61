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
    nb.metadata.setdefault("language_info", {"name": "python", "version": "3.11"})   # what a kernel adds
    assert jupytext.writes(nb, fmt="md:myst") == text


@pytest.mark.parametrize("path", [p for p in CHAPTERS if "{exercise}" in p.read_text(encoding="utf-8")],
                         ids=lambda p: p.name)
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
    assert not any(f'check("{ex_id}", ' in c["source"] and "answer)" not in c["source"]
                   for c in nb.cells for ex_id in ids if c["cell_type"] == "code")
    assert len({c["id"] for c in nb.cells}) == len(nb.cells)


def test_solution_on_request_runs_nothing():
    from gravalign.lessons import solution
    s = solution("kalman-1")
    text = getattr(s, "data", s)
    assert "check(\"kalman-1\"" in text and "Solution of `kalman-1`" in text
    with pytest.raises(ValueError, match="exercise_id must be one of"):
        solution("nope")
