"""One chapter live in a real JupyterLab (Playwright + Debian's Chromium): Run All finishes
within a minute, and moving a slider of its live explorer redraws the figure (once, on release).

Uses ``bench/live_notebook.py`` (which also times several moves).  Skipped without Chromium or
JupyterLab.  The chapter's heavy results come from the book build's store
(:mod:`gravalign.lessons.memo`) when the book was built first, as the test session does.
"""
import importlib.util
import pathlib
import shutil

import pytest

pytest.importorskip("playwright.sync_api")

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
RUN_ALL_BUDGET = 60.0           # s (issue #17)


def _bench():
    spec = importlib.util.spec_from_file_location("live_notebook", ROOT / "bench" / "live_notebook.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_conditioning_chapter_live(request):
    import os
    if not pathlib.Path(CHROMIUM).exists():
        if os.environ.get("CI"):
            pytest.fail(f"{CHROMIUM} not found")
        pytest.skip(f"{CHROMIUM} not found: `apt-get install chromium`")
    bench = _bench()
    if not bench.JUPYTER.exists() and shutil.which("jupyter") is None:
        pytest.skip("JupyterLab is not installed")
    if any(pathlib.Path(str(i.fspath)).name == "test_chapters.py" for i in request.session.items):
        request.getfixturevalue("book_build")           # the build stores the heavy results
    label, values = bench.MOVES["conditioning"]
    with bench.live_session("conditioning") as (page, seconds):
        assert seconds <= RUN_ALL_BUDGET, f"Run All took {seconds:.1f} s (budget {RUN_ALL_BUDGET:g} s)"
        tracebacks = page.evaluate("document.querySelectorAll('.jp-Notebook [data-mime-type="
                                   "\"application/vnd.jupyter.error\"]').length")
        assert tracebacks == 0, "a cell raised"
        dt = bench.move(page, label, values[0])
        title = page.evaluate("document.querySelector('.jp-OutputArea .widget-vbox img') !== null")
        assert title and dt < 30.0
