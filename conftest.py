"""Test-session plumbing: the book is built once, in the background, while the library tests run.

When a session collects ``tests/test_chapters.py``, the README's book build (from an empty
``_build``, ``-W``) starts in a subprocess as soon as collection ends; the library tests run on
the other core meanwhile, and the book tests (and the browser tests of ``tests_browser/``,
which read the same ``_build/html``) are moved to the end of the session, where they wait for
the build.  Each chapter is executed once per session: by the build.
"""

import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parent
_STATE = {}

# The library's work is many small (18 x 18) problems: OpenBLAS's own threads only contend for
# the two cores (3-10x slower, see gravalign.gridmap.one_blas_thread).  Set before numpy loads;
# the book build below inherits it (and book/_ext/kernel_env.py sets it for its kernels).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _is_book_test(item) -> bool:
    path = pathlib.Path(str(item.fspath))
    return path.name == "test_chapters.py" or path.parent.name == "tests_browser"


@pytest.hookimpl(trylast=True)  # after -k, -m and --deselect have removed what will not run
def pytest_collection_modifyitems(session, config, items):
    book = [i for i in items if _is_book_test(i)]
    items[:] = [i for i in items if not _is_book_test(i)] + book
    if config.option.collectonly:  # --collect-only: list, build nothing (and delete no _build)
        return
    if any(pathlib.Path(str(i.fspath)).name == "test_chapters.py" for i in book):
        _start_build(config)


def _say(config, text: str) -> None:
    """One line on the terminal (pytest captures prints): what the session is doing."""
    tr = config.pluginmanager.get_plugin("terminalreporter") if config is not None else None
    if tr is not None:
        tr.write_line(f"[gravalign] {text}")


def _fresh_build() -> bool:
    """A build of the README's book command that ended with no warning, of the sources as they are."""
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        from build_stamp import STAMP, sources_digest
    finally:
        sys.path.pop(0)
    stamp = ROOT / "_build" / STAMP
    return (
        stamp.is_file()
        and (ROOT / "_build" / "html" / "index.html").is_file()
        and (stamp.read_text(encoding="utf-8").strip() == sources_digest(ROOT))
    )


def _start_build(config=None) -> None:
    """The README's book build, from an empty _build, in a subprocess logging to a temporary file;
    a fresh build of the same sources (its stamp, ``book/_ext/build_stamp.py``) is reused instead."""
    _STATE["t0"] = time.monotonic()
    if os.environ.get("GRAVALIGN_REBUILD") != "1" and _fresh_build():
        _STATE["result"] = subprocess.CompletedProcess(
            ["jupyter-book", "build"], 0, "build succeeded (reused: _build is the stamped build of these sources)", ""
        )
        _say(
            config,
            "the book: reusing _build, a warning-free build of these very sources (GRAVALIGN_REBUILD=1 rebuilds)",
        )
        return
    _say(config, "the book: building it in the background (about 3 min on 2 cores) while the library tests run")
    shutil.rmtree(ROOT / "_build", ignore_errors=True)
    log = tempfile.TemporaryFile(mode="w+")
    jb = pathlib.Path(sys.executable).with_name("jupyter-book")
    _STATE["log"] = log
    _STATE["proc"] = subprocess.Popen(
        [str(jb), "build", str(ROOT), "-W", "--keep-going"], cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, text=True
    )


@pytest.fixture(scope="session")
def book_build(request) -> subprocess.CompletedProcess:
    """Wait for the session's book build and return it (stdout holds its whole log)."""
    if "proc" not in _STATE and "result" not in _STATE:  # not started at collection: build now
        _start_build(request.config)
    if "result" not in _STATE:
        proc, log = _STATE["proc"], _STATE["log"]
        if proc.poll() is None:
            _say(
                request.config,
                f"the book tests wait for the build (started {time.monotonic() - _STATE['t0']:.0f} s ago); "
                "then the browser tests",
            )
        proc.wait()
        _say(
            request.config, f"the book: built in {time.monotonic() - _STATE['t0']:.0f} s, exit status {proc.returncode}"
        )
        log.seek(0)
        _STATE["result"] = subprocess.CompletedProcess(proc.args, proc.returncode, log.read(), "")
    return _STATE["result"]


def pytest_unconfigure(config):
    proc = _STATE.get("proc")
    if proc is not None and proc.poll() is None:  # interrupted session: do not leave it running
        proc.kill()
