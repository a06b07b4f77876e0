"""tools/execute_book.py: the cell timings it prints, and the queue's order on a fresh clone."""
import importlib.util
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("execute_book", ROOT / "tools" / "execute_book.py")
execute_book = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(execute_book)


def _cell(cell_id, start, end, kind="code"):
    cell = (nbformat.v4.new_code_cell("x = 1") if kind == "code"
            else nbformat.v4.new_markdown_cell("text"))
    cell.id = cell_id
    if start:
        cell.metadata["execution"] = {"iopub.execute_input": start, "shell.execute_reply": end}
    return cell


def test_cell_seconds_reads_the_recorded_timing_and_removes_it():
    nb = nbformat.v4.new_notebook(cells=[
        _cell("slow", "2026-01-01T10:00:00.000000Z", "2026-01-01T10:00:12.500000Z"),
        _cell("fast", "2026-01-01T10:00:12.600000Z", "2026-01-01T10:00:12.800000Z"),
        _cell("untimed", None, None),
        _cell("prose", None, None, kind="markdown")])
    seconds = execute_book.cell_seconds(nb)
    assert seconds.keys() == {"slow", "fast"}
    assert abs(seconds["slow"] - 12.5) < 1e-9 and abs(seconds["fast"] - 0.2) < 1e-9
    assert all("execution" not in c.metadata for c in nb.cells)  # cached as without timing
    assert execute_book.slowest_text(seconds) == "slow 12.5 s"
    assert execute_book.slowest_text({"a": 3.0, "b": 5.0, "c": 4.0, "d": 2.0}, count=2) == \
        "b 5.0 s, c 4.0 s"
    assert execute_book.slowest_text({"a": 0.5}) == ""


def test_the_typical_durations_name_notebooks_of_the_book():
    names = {p.name for p in execute_book.toc_notebooks()}
    assert set(execute_book.TYPICAL_SECONDS) <= names
    assert set(execute_book.READ_BACK) <= names


def test_children_cpu_seconds_counts_a_child_once_it_has_ended():
    import subprocess
    import sys

    before = execute_book.children_cpu_seconds()
    subprocess.run([sys.executable, "-c", "sum(range(3 * 10**7))"], check=True)
    spent = execute_book.children_cpu_seconds() - before
    assert 0.1 < spent < 60.0
