"""The built book loads no script or stylesheet from the network."""

from html.parser import HTMLParser

import pytest

from .conftest import SITE, built_pages


class _ExternalAssets(HTMLParser):
    """Collects script/link/img/iframe URLs that point off the site."""

    def __init__(self):
        super().__init__()
        self.external: list[str] = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        url = None
        if tag in ("script", "img", "iframe", "source", "video", "audio"):
            url = attrs.get("src")
        elif tag == "link" and attrs.get("rel") not in ("canonical", "alternate"):
            url = attrs.get("href")
        if url and url.strip().lower().startswith(("http:", "https:", "//")):
            self.external.append(f"<{tag} {url}>")


def external_assets(html: str) -> list[str]:
    parser = _ExternalAssets()
    parser.feed(html)
    return parser.external


def test_the_parser_finds_external_assets():
    page = ('<script src="https://cdn.example.org/a.js"></script>'
            '<link rel="stylesheet" href="//cdn.example.org/b.css">'
            '<script src="_static/local.js"></script><a href="https://example.org">ok</a>')
    assert external_assets(page) == ["<script https://cdn.example.org/a.js>",
                                     "<link //cdn.example.org/b.css>"]


PAGES = built_pages()


@pytest.mark.parametrize("page", PAGES, ids=[str(p) for p in PAGES])
def test_no_external_scripts_or_stylesheets(site, page):
    html = (site / page).read_text(encoding="utf-8")
    assert external_assets(html) == []
    # widget state would make myst-nb add require.js and the widget manager
    assert "application/vnd.jupyter.widget-state+json" not in html
    assert "application/vnd.jupyter.widget-view+json" not in html


def test_the_site_has_pages(site):
    assert (site / "index.html").is_file()
    assert len(PAGES) >= 2, f"only {PAGES} in {SITE}"


def test_mathjax_is_served_locally(site):
    assert (site / "_static" / "mathjax" / "tex-chtml.js").is_file()
