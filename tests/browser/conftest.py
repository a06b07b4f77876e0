"""Fixtures for the browser tests: the built site, a local web server, Chromium.

The tests drive Debian's /usr/bin/chromium ($VIBROCONTACT_CHROMIUM overrides, see
vibrocontact._paths) through python playwright (its own browser download needs the
internet). They skip with a message when Chromium, playwright or the built site is
missing, unless VIBROCONTACT_REQUIRE_BROWSER is set (as tools/test.sh always does):
then they fail instead.
"""

from __future__ import annotations

import functools
import http.server
import os
import threading
from pathlib import Path

import pytest

from vibrocontact._paths import chromium

ROOT = Path(__file__).resolve().parents[2]
SITE = ROOT / "_build" / "html"
SCREENSHOTS = ROOT / "_build" / "screenshots"
CHROMIUM = Path(chromium())
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


def pytest_configure(config):
    config.addinivalue_line("markers", "browser: needs headless Chromium")


def unavailable(reason: str):
    """Skip, or fail when tools/test.sh demands that the browser tests run."""
    if os.environ.get("VIBROCONTACT_REQUIRE_BROWSER"):
        pytest.fail(reason)
    pytest.skip(reason)


def built_pages() -> list[Path]:
    """Every HTML page of the built book, relative to the site root."""
    if not SITE.is_dir():
        return []
    return sorted(p.relative_to(SITE) for p in SITE.rglob("*.html")
                  if "_static" not in p.parts and "_sources" not in p.parts)


@pytest.fixture(scope="session")
def site() -> Path:
    if not (SITE / "index.html").is_file():
        unavailable(f"no built book at {SITE}: run tools/build-book.sh first")
    return SITE


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002  (keep pytest output clean)
        pass


@pytest.fixture(scope="session")
def site_url(site):
    """Base URL of the built site, served from 127.0.0.1 for this session."""
    handler = functools.partial(_QuietHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


@pytest.fixture(scope="session")
def playwright_driver():
    if not CHROMIUM.is_file():
        unavailable(f"{CHROMIUM} not found (Debian: apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        unavailable("python playwright is not installed (pip install -e '.[test]')")
    with sync_playwright() as driver:
        yield driver


@pytest.fixture(scope="session")
def browser_context(playwright_driver, tmp_path_factory):
    """A headless Chromium with a new, empty profile; requests leave 127.0.0.1 only."""
    profile = tmp_path_factory.mktemp("chromium-profile")
    context = playwright_driver.chromium.launch_persistent_context(
        str(profile),
        executable_path=str(CHROMIUM),
        headless=True,
        args=CHROMIUM_ARGS,
        viewport={"width": 1280, "height": 900},
    )
    context.set_default_timeout(30_000)
    yield context
    context.close()
