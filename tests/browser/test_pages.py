"""Every built page, opened in headless Chromium from a local server, is whole and reads.

Whole (test_page_renders_offline): no console errors, uncaught exceptions, failed
or off-site requests, math left as TeX (MathJax did not typeset), images that did
not load, or to_jshtml animations without frames.

Reads (test_page_reads_as_a_textbook), as a reader sees it: no ``assert`` (and no
dead ``NBVAL_CHECK_OUTPUT`` marker) in the code cells the page shows (checks belong in cells removed from the HTML; a cell
whose input is only folded away still counts, it is one click away), no
``Traceback`` or ``...Warning`` in a printed output (text, stream or error), no code or output line wider
than the content column (a ``pre`` that scrolls sideways) or longer than 80
characters, and no blank image (an <img> whose pixels, drawn into a canvas and
composited on white, have a grey-level standard deviation below BLANK_STD).

Each page is opened once for both; one full-page screenshot per page goes to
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

#: Longest code or output line a page may show (characters).
MAX_LINE = 80
#: An image whose grey levels (0-255) have a smaller standard deviation is blank.
BLANK_STD = 2.0

ASSERT_LINE = re.compile(r"^\s*assert\b|\bassert_\w*\(|\bnp\.testing\.")
BAD_OUTPUT = re.compile(r"Traceback|\b\w*Warning\b")

# myst-nb: a code cell is div.cell with div.cell_input (the source) and div.cell_output.
READING = """(maxLine) => {
    const main = document.querySelector('main') || document.body;
    const inputs = Array.from(main.querySelectorAll('.cell_input pre'))
        .map(e => e.textContent);
    // printed text (streams, errors, reprs) is in pre blocks; rendered Markdown and HTML
    // outputs (tables) may name a warning class without printing one
    const outputs = Array.from(main.querySelectorAll('.cell_output pre'))
        .map(e => e.textContent);
    const pres = Array.from(main.querySelectorAll('pre'));
    const overflowing = pres
        .filter(e => e.clientWidth > 0 && e.scrollWidth > e.clientWidth + 1)
        .map(e => ({width: e.scrollWidth, column: e.clientWidth,
                    line: e.textContent.split('\\n')
                           .reduce((a, b) => b.length > a.length ? b : a, '')}));
    const long = [];
    pres.forEach(e => e.textContent.split('\\n').forEach(l => {
        if (l.length > maxLine) long.push(l);
    }));
    return {inputs, outputs, overflowing, long};
}"""

# Grey-level standard deviation of every loaded image, drawn at most 600 px wide.
IMAGE_STD = """() => Array.from(document.images)
    .filter(img => img.complete && img.naturalWidth > 0)
    .map(img => {
        const scale = Math.min(1, 600 / img.naturalWidth);
        const w = Math.max(1, Math.round(img.naturalWidth * scale));
        const h = Math.max(1, Math.round(img.naturalHeight * scale));
        const canvas = document.createElement('canvas');
        canvas.width = w; canvas.height = h;
        const ctx = canvas.getContext('2d');
        ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, w, h);
        let data;
        try { ctx.drawImage(img, 0, 0, w, h); data = ctx.getImageData(0, 0, w, h).data; }
        catch (err) { return {src: img.getAttribute('src') || img.id, std: -1,
                              error: String(err)}; }
        let sum = 0, sum2 = 0;
        const n = w * h;
        for (let i = 0; i < data.length; i += 4) {
            const g = 0.299 * data[i] + 0.587 * data[i + 1] + 0.114 * data[i + 2];
            sum += g; sum2 += g * g;
        }
        const mean = sum / n;
        return {src: (img.getAttribute('src') || img.id || '').slice(0, 80),
                std: Math.sqrt(Math.max(0, sum2 / n - mean * mean))};
    })"""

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


# display equations of the text (not computed ones in a cell's output, which scroll) that
# are wider than their box: the theme cuts them off at the column's edge
WIDE_MATH = """() => Array.from(document.querySelectorAll('mjx-container[display="true"]'))
    .filter(e => !e.closest('.cell_output') && e.scrollWidth > e.clientWidth + 1)
    .map(e => ({where: (e.closest('[id]') || {}).id || '(no id)',
                width: e.scrollWidth, column: e.clientWidth}))"""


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


def reading_problems(page) -> list[str]:
    """What a reader of the (loaded) ``page`` should not see (empty: fine)."""
    problems: list[str] = []
    found = page.evaluate(READING, MAX_LINE)
    for source in found["inputs"]:
        for line in source.splitlines():
            if ASSERT_LINE.search(line):
                problems.append(f"assert shown to readers: {line.strip()[:100]!r}")
            if "NBVAL_" in line:  # outputs are not stored, so such a marker checks nothing
                problems.append(f"nbval marker shown to readers: {line.strip()[:100]!r}")
    for text in found["outputs"]:
        for match in BAD_OUTPUT.finditer(text):
            at = match.start()
            problems.append(f"{match.group()} in an output: "
                            f"...{text[max(0, at - 60):at + 60].strip()!r}")
    for pre in found["overflowing"]:
        problems.append(f"line wider than the column ({pre['width']} > {pre['column']} px): "
                        f"{pre['line'][:100]!r}")
    for line in found["long"]:
        problems.append(f"line longer than {MAX_LINE} characters ({len(line)}): {line[:100]!r}")
    for math in page.evaluate(WIDE_MATH):
        problems.append(f"display equation wider than the column ({math['width']} > "
                        f"{math['column']} px) in #{math['where']}")
    for image in page.evaluate(IMAGE_STD):
        if image["std"] < 0:
            problems.append(f"image could not be read: {image['src']} {image.get('error')}")
        elif image["std"] < BLANK_STD:
            problems.append(f"blank image (grey std {image['std']:.2f}): {image['src']}")
    return problems


_REPORTS: dict = {}


def page_report(site_url, browser_context, page_path) -> dict:
    """Open ``page_path`` once: ``{"renders": [...], "reads": [...]}``, and a screenshot."""
    if page_path not in _REPORTS:
        redirect = REDIRECT.search((SITE / page_path).read_text(encoding="utf-8"))
        page = browser_context.new_page()
        try:
            renders = page_problems(page, f"{site_url}/{page_path.as_posix()}",
                                    redirect.group(1) if redirect else None)
            reads = reading_problems(page)
            SCREENSHOTS.mkdir(parents=True, exist_ok=True)
            shot = SCREENSHOTS / (page_path.as_posix().replace("/", "__")
                                  .removesuffix(".html") + ".png")
            page.screenshot(path=str(shot), full_page=True)
        finally:
            page.close()
        _REPORTS[page_path] = {"renders": renders, "reads": reads}
    return _REPORTS[page_path]


@pytest.mark.browser
@pytest.mark.parametrize("page_path", PAGES, ids=[str(p) for p in PAGES])
def test_page_renders_offline(site_url, browser_context, page_path):
    problems = page_report(site_url, browser_context, page_path)["renders"]
    assert problems == [], "\n".join(problems)


@pytest.mark.browser
@pytest.mark.parametrize("page_path", PAGES, ids=[str(p) for p in PAGES])
def test_page_reads_as_a_textbook(site_url, browser_context, page_path):
    problems = page_report(site_url, browser_context, page_path)["reads"]
    assert problems == [], f"{len(problems)} problems:\n" + "\n".join(problems[:40])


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


UNREADABLE_PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>unreadable</title>
<style>main {{ width: 800px; }} pre {{ overflow-x: auto; }}</style></head>
<body><main>
<div class="cell docutils container">
 <div class="cell_input docutils container"><div class="highlight"><pre># NBVAL_CHECK_OUTPUT
x = 1
assert x == 1, "shown to readers"</pre></div></div>
 <div class="cell_output docutils container">
  <div class="output stderr"><div class="highlight"><pre>/x.py:3: UserWarning: raw warning</pre></div></div>
  <div class="output text_plain"><div class="highlight"><pre>Traceback (most recent call last):</pre></div></div>
  <div class="output text_plain"><div class="highlight"><pre>{long}</pre></div></div>
 </div>
</div>
<div class="cell docutils container">
 <div class="cell_input docutils container"><div class="highlight"><pre>fine = True  # no assert here: "assertion" in a comment is prose</pre></div></div>
 <div class="cell_output docutils container"><img src="drawn.png" alt="drawn"><img src="blank.png" alt="blank"></div>
</div>
</main></body></html>
"""


@pytest.mark.browser
def test_the_reading_checks_catch_an_unreadable_page(browser_context, tmp_path):
    """A page with each reading fault (and a fine cell beside them): every fault is reported,
    the fine parts are not."""
    import numpy as np
    from matplotlib import image

    image.imsave(tmp_path / "blank.png", np.ones((60, 80, 3)))
    rng = np.random.default_rng(1)
    drawn = np.ones((60, 80, 3))
    drawn[20:40, 10:70] = rng.random((20, 60, 3))
    image.imsave(tmp_path / "drawn.png", drawn)
    (tmp_path / "page.html").write_text(UNREADABLE_PAGE.format(long="y" * 120))
    handler = functools.partial(_QuietHandler, directory=str(tmp_path))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    page = browser_context.new_page()
    try:
        page.goto(f"http://127.0.0.1:{server.server_address[1]}/page.html", wait_until="load")
        problems = reading_problems(page)
    finally:
        page.close()
        server.shutdown()
        server.server_close()
    report = "\n".join(problems)
    for expected in ["assert shown to readers: 'assert x == 1", "UserWarning in an output",
                     "nbval marker shown to readers: '# NBVAL_CHECK_OUTPUT'",
                     "Traceback in an output", "line wider than the column",
                     "line longer than 80 characters (120)", "blank image (grey std 0.00): "
                     "blank.png"]:
        assert expected in report, f"{expected!r} not in:\n{report}"
    assert "drawn.png" not in report and "fine = True" not in report
    assert len(problems) == 7, report
