"""Every built page, opened in headless Chromium from a local server, is whole.

Fails on console errors, uncaught exceptions, failed or off-site requests,
math left as TeX (MathJax did not typeset), images that did not load, and
to_jshtml animations without frames. One full-page screenshot per page goes to
_build/screenshots/.
"""

import functools
import http.server
import re
import threading
from pathlib import Path
from urllib.parse import urljoin, urlsplit

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from .conftest import SCREENSHOTS, SITE, _QuietHandler, built_pages

FIXTURES = Path(__file__).parent / "fixtures"

PAGES = built_pages()

REDIRECT = re.compile(r'<meta http-equiv="refresh" content="\d+;\s*url=([^"]+)"', re.I)

# TeX delimiters that must not survive typesetting in the visible text.
RAW_MATH = ("$$", "\\[", "\\]", "\\(", "\\)", "\\begin{", "\\frac")

VISIBLE_TEXT_WITHOUT_CODE = """() => {
    const main = document.querySelector('main') || document.body;
    const clone = main.cloneNode(true);
    clone.querySelectorAll('pre, code, script, style, textarea, mjx-container, .highlight')
         .forEach(e => e.remove());
    return clone.textContent;
}"""

UNTYPESET_MATH = """() => Array.from(document.querySelectorAll('.math'))
    .filter(e => !e.querySelector('mjx-container'))
    .map(e => e.textContent.slice(0, 80))"""

BROKEN_IMAGES = """() => Array.from(document.images)
    .filter(img => !(img.complete && img.naturalWidth > 0))
    .map(img => img.id || img.getAttribute('src') || '(no src)')"""

ANIMATIONS = """() => Array.from(document.querySelectorAll('img[id^="_anim_img"]')).map(img => {
    const anim = window['anim' + img.id.slice('_anim_img'.length)];
    return {id: img.id, frames: anim ? anim.frames.length : -1,
            width: img.naturalWidth};
})"""


def page_problems(page, url: str, redirect_to: str | None = None,
                  animation_wait_ms: int = 10_000) -> list[str]:
    """Open ``url`` in ``page`` and list everything wrong with it (empty: fine)."""
    problems: list[str] = []
    origin = urlsplit(url).netloc

    def on_route(route):
        if urlsplit(route.request.url).netloc == origin or route.request.url.startswith("data:"):
            route.continue_()
        else:
            problems.append(f"off-site request: {route.request.url}")
            route.abort()

    page.route("**/*", on_route)
    page.on("console", lambda m: m.type == "error" and problems.append(f"console: {m.text}"))
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url} {r.failure}"))
    page.on("response", lambda r: r.status >= 400 and problems.append(f"HTTP {r.status}: {r.url}"))
    if redirect_to:  # e.g. index.html -> book/intro.html: check that the target loads
        with page.expect_navigation(url=urljoin(url, redirect_to)):
            page.goto(url, wait_until="commit")
        page.wait_for_load_state("load")
    else:
        page.goto(url, wait_until="load")
    if page.locator(".math").count():
        if page.evaluate("() => typeof window.MathJax === 'undefined'"):
            problems.append("page has math but MathJax is not loaded")
        else:
            page.wait_for_function(
                "() => window.MathJax.startup && window.MathJax.startup.promise", timeout=20_000)
            page.evaluate("() => window.MathJax.startup.promise")
    try:  # to_jshtml animations show their first frame after a setTimeout(0)
        page.wait_for_function(
            """() => Array.from(document.querySelectorAll('img[id^="_anim_img"]'))
                     .every(img => img.complete && img.getAttribute('src'))""",
            timeout=animation_wait_ms)
    except PlaywrightTimeout:
        pass  # reported below as an empty animation
    page.wait_for_load_state("networkidle")

    text = page.evaluate(VISIBLE_TEXT_WITHOUT_CODE)
    for delimiter in RAW_MATH:
        if delimiter in text:
            at = text.index(delimiter)
            problems.append(f"raw TeX {delimiter!r} in text: ...{text[max(0, at - 40):at + 40]!r}")
    # a TeX command left in the prose (e.g. math broken across lines) is not typeset either
    for match in re.finditer(r"\\[A-Za-z]{2,}", text):
        at = match.start()
        problems.append(f"raw TeX {match.group()!r} in text: ...{text[max(0, at - 40):at + 40]!r}")
        break
    problems += [f"math not typeset: {m!r}" for m in page.evaluate(UNTYPESET_MATH)]
    problems += [f"image did not load: {i}" for i in page.evaluate(BROKEN_IMAGES)]
    for anim in page.evaluate(ANIMATIONS):
        if anim["frames"] <= 0 or anim["width"] <= 0:
            problems.append(f"empty animation {anim}")
    return problems


@pytest.mark.browser
@pytest.mark.parametrize("page_path", PAGES, ids=[str(p) for p in PAGES])
def test_page_renders_offline(site_url, browser_context, page_path):
    redirect = REDIRECT.search((SITE / page_path).read_text(encoding="utf-8"))
    page = browser_context.new_page()
    try:
        problems = page_problems(page, f"{site_url}/{page_path.as_posix()}",
                                 redirect.group(1) if redirect else None)
        SCREENSHOTS.mkdir(parents=True, exist_ok=True)
        shot = SCREENSHOTS / (page_path.as_posix().replace("/", "__").removesuffix(".html") + ".png")
        page.screenshot(path=str(shot), full_page=True)
    finally:
        page.close()
    assert problems == []


@pytest.mark.browser
def test_the_checks_catch_a_broken_page(browser_context):
    """A page with each fault, served locally: every check must report it."""
    handler = functools.partial(_QuietHandler, directory=str(FIXTURES))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    page = browser_context.new_page()
    try:
        problems = page_problems(
            page, f"http://127.0.0.1:{server.server_address[1]}/broken_page.html",
            animation_wait_ms=1_000)
    finally:
        page.close()
        server.shutdown()
        server.server_close()
    report = "\n".join(problems)
    for expected in ["console: deliberate error", "off-site request: http://cdn.invalid/",
                     "raw TeX '$$'", "image did not load: missing.png", "HTTP 404",
                     "empty animation {'id': '_anim_imgempty', 'frames': 0"]:
        assert expected in report, f"{expected!r} not in:\n{report}"
