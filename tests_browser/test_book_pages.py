"""The built book as a reader's browser sees it (headless Debian Chromium via Playwright).

Run after the book build (``.ci/run`` does): every page of ``_build/html`` is served on
127.0.0.1, loaded with all requests to other hosts *blocked*, and checked for:
typeset math (every MyST math node holds a MathJax container, no raw TeX left), images
that loaded, rendered widgets where a page embeds widget state, no console errors, no
failed requests, no attempt to reach the network.
"""
import functools
import http.server
import pathlib
import threading

import pytest

playwright = pytest.importorskip("playwright.sync_api")

ROOT = pathlib.Path(__file__).resolve().parents[1]
BUILD = ROOT / "_build" / "html"
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]

PAGES = sorted(p.relative_to(BUILD).as_posix() for p in BUILD.glob("book/*.html")) + ["index.html"]


@pytest.fixture(scope="module")
def server():
    if not (BUILD / "index.html").exists():
        pytest.fail("no built book: run the README's book command first")
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(BUILD))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()


@pytest.fixture(scope="module")
def browser():
    with playwright.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


def test_pages_found():
    assert len(PAGES) >= 8


@pytest.mark.parametrize("page_path", PAGES)
def test_page_complete_offline(server, browser, page_path):
    ctx = browser.new_context()
    ctx.set_default_timeout(60000)
    page = ctx.new_page()
    problems = []

    def route(r):
        if r.request.url.startswith(server):
            r.continue_()
        else:
            problems.append(f"network request blocked: {r.request.url}")
            r.abort()

    page.route("**/*", route)
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}")
            if r.url.startswith(server) else None)
    page.goto(f"{server}/{page_path}", wait_until="load")
    if page_path == "index.html":          # Jupyter Book writes a redirect to the root chapter
        page.wait_for_url("**/book/intro.html", timeout=15000)
        page.wait_for_load_state("load")
    has_math = page.evaluate("document.querySelectorAll('.math').length")
    if has_math:
        page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise")
        page.evaluate("MathJax.startup.promise")
        untypeset = page.evaluate(
            "[...document.querySelectorAll('.math')].filter(e => !e.querySelector('mjx-container')).length")
        assert untypeset == 0, f"{untypeset} of {has_math} math nodes not typeset"
        raw = page.evaluate("""(() => { const c = document.querySelector('main') || document.body;
            const t = [...c.querySelectorAll('p, li, td, th, h1, h2, h3')].map(e => e.innerText).join('\\n');
            return ['\\\\(', '\\\\[', '$$', '\\\\begin{'].filter(s => t.includes(s)); })()""")
        assert raw == [], f"raw TeX left on the page: {raw}"
    if page.evaluate("document.querySelectorAll('script[type=\"application/vnd.jupyter.widget-view+json\"]').length"):
        page.wait_for_selector(".widget-slider, .jupyter-widgets")
    # every image finished (loaded or failed), then none may be broken
    page.wait_for_function("[...document.images].every(i => i.complete)", timeout=60000)
    broken = page.evaluate("[...document.images].filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src)")
    assert broken == [], f"images that did not load: {broken}"
    ctx.close()
    assert problems == [], "\n".join(problems)
