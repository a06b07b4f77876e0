"""The book's notebooks stay lean: every code cell is under 12 lines, so that loops over runs,
models and plotting live in the package (``vibrocontact.studies``, ``vibrocontact.display``),
where they are tested as code."""
import json
from pathlib import Path

import pytest

BOOK = Path(__file__).resolve().parents[1] / "book"
NOTEBOOKS = sorted(BOOK.glob("*.ipynb"))
#: A code cell must have fewer lines than this.
MAX_LINES = 12


def _code_cells(path):
    for index, cell in enumerate(json.loads(path.read_text())["cells"]):
        if cell["cell_type"] == "code":
            source = cell["source"]
            text = source if isinstance(source, str) else "".join(source)
            yield index, text


def _lines(text):
    return len(text.rstrip("\n").split("\n")) if text.strip() else 0


def test_the_rule_counts_lines_as_a_reader_sees_them():
    assert _lines("a\nb\n") == 2 and _lines("a") == 1 and _lines("") == 0
    assert _lines("\n".join("x" * 12)) == MAX_LINES


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 8


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_code_cell_is_under_twelve_lines(path):
    long = [(i, _lines(t)) for i, t in _code_cells(path) if _lines(t) >= MAX_LINES]
    assert not long, f"{path.name}: cells (index, lines) with >= {MAX_LINES} lines: {long}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_cell_has_an_id(path):
    """nbformat 4.5 cells carry ids (nbformat warns at build time where one is missing, and
    will refuse such notebooks)."""
    cells = json.loads(path.read_text())["cells"]
    assert all("id" in cell for cell in cells), [i for i, c in enumerate(cells) if "id" not in c]
