"""The book builds as the README's book command builds it, and every chapter executes in it.

The build runs once per test session, in the background while the library tests run (see the
root ``conftest.py``); each chapter is executed exactly once, by the build, not again by the
tests.  The browser tests in ``tests_browser/`` then read the same ``_build/html``.  Warnings
fail the build (``-W``), and a cell error is a warning.
"""

import pathlib

import pytest

from gravalign.lessons.toc import is_notebook
from gravalign.lessons.toc import toc_files as _toc_files

ROOT = pathlib.Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"


def toc_files():
    return _toc_files(ROOT)


def test_toc_lists_existing_chapters():
    missing = [f for f in toc_files() if not (ROOT / f"{f}.md").exists()]
    assert missing == []
    # the chapters that the issues and the README promise are all in the book
    for f in (
        "book/model",
        "book/derivation",
        "book/observability",
        "book/conditioning",
        "book/kalman",
        "book/report",
        "book/api",
    ):
        assert f in toc_files()


def test_book_builds_without_warnings(book_build):
    # -W turns every Sphinx warning (a failing cell included) into a non-zero exit
    tail = (book_build.stdout + book_build.stderr)[-4000:]
    assert book_build.returncode == 0, tail
    assert "build succeeded" in book_build.stdout or "Finished generating HTML" in book_build.stdout, tail


@pytest.mark.parametrize("chapter", toc_files())
def test_every_chapter_is_rendered_and_executed(book_build, chapter):
    page = HTML / f"{chapter}.html"
    assert page.exists(), f"{page} not built"
    html = page.read_text()
    # a cell that raised shows its traceback; a doctest that shows a refusal marks its own
    # traceback line as doctest output (<span class="gt">), which is the documented behaviour
    failed = html.count("Traceback (most recent call last)") - html.count(
        '<span class="gt">Traceback (most recent call last)'
    )
    assert failed == 0, f"{chapter}: {failed} traceback(s) outside doctests"
    if is_notebook(ROOT / f"{chapter}.md"):
        # an executed notebook page carries cell outputs
        assert 'class="cell_output' in html, f"{chapter}: no executed output on the page"


def chapter_import_problems(text: str) -> list:
    """What breaks the chapters' import rule (CONTRIBUTING.md, "Where things go") in a MyST chapter's text.

    The rule: the first code cell starts with the chapter's one import line, ``import gravalign
    as ga``; every name of the library is reached through ``ga`` (``ga.lessons.<chapter>`` for
    the chapter's plumbing), so no other cell imports from ``gravalign`` or the display plumbing
    of IPython (``ga.lessons.show`` holds it); a tool of the reader's own (numpy, sympy,
    warnings) is imported in the cell that first uses it, never in the first cell.
    """
    import ast

    import jupytext

    nb = jupytext.reads(text, fmt="md:myst")
    cells = [c for c in nb.cells if c.cell_type == "code"]
    if not cells:
        return []
    problems = []
    for k, cell in enumerate(cells):
        code = "\n".join(line for line in cell.source.splitlines() if not line.lstrip().startswith(("%", "!")))
        tree = ast.parse(code)
        imports = [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]
        for node in imports:
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            line = ast.get_source_segment(code, node)
            one_line = k == 0 and node is tree.body[0] and line == "import gravalign as ga"
            if one_line:
                continue
            if k == 0:
                problems.append(f"first cell: {line!r} besides the one import line")
            elif any(m == "gravalign" or m.startswith(("gravalign.", "IPython")) for m in mods):
                problems.append(f"cell {k + 1}: {line!r} (reach it through ga)")
        if k == 0 and not (tree.body and ast.get_source_segment(code, tree.body[0]) == "import gravalign as ga"):
            problems.append("first cell: does not start with 'import gravalign as ga'")
    return problems


@pytest.mark.parametrize("chapter", [f for f in toc_files() if is_notebook(ROOT / f"{f}.md")])
def test_a_chapter_imports_the_library_once(chapter):
    assert chapter_import_problems((ROOT / f"{chapter}.md").read_text()) == []


def test_the_import_rule_sees_what_breaks_it():
    head = (
        "---\njupytext:\n  text_representation:\n    format_name: myst\n"
        "kernelspec:\n  display_name: Python 3\n  language: python\n  name: python3\n---\n"
    )

    def chapter(*cells):
        return head + "".join(f"\n```{{code-cell}} ipython3\n{c}\n```\n" for c in cells)

    good = chapter("%matplotlib inline\nimport gravalign as ga\nlesson = ga.lessons.kalman", "import numpy as np")
    assert chapter_import_problems(good) == []
    assert chapter_import_problems(chapter("import numpy as np\nimport gravalign as ga")) != []
    assert chapter_import_problems(chapter("import gravalign as ga\nimport numpy as np")) != []
    assert chapter_import_problems(chapter("import gravalign as ga", "from gravalign.lessons import check")) != []
    nested = "for i in (1,):\n    from gravalign import units"
    assert chapter_import_problems(chapter("import gravalign as ga", nested)) != []
    assert chapter_import_problems(chapter("import gravalign as ga", "from IPython.display import Markdown")) != []
    assert chapter_import_problems(chapter("from gravalign import lessons")) != []
