"""The big-model study of the speed chapter: its bar, its clock on the compiled loop, its tables
and the sentences written from them."""
from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from vibrocontact import driver, plotting  # noqa: E402
from vibrocontact.studies import big_models as BM  # noqa: E402


def test_the_bar_is_sparse_touches_its_wall_and_refuses_no_dofs():
    M, K, contacts, u0, v0 = BM.bar_inputs(5)
    assert M.shape == K.shape == (5, 5) and M.nnz == 13
    assert np.allclose(K @ np.ones(5), 0.0)  # free bar: a rigid translation costs nothing
    assert contacts[0].gap == 0.0 and np.array_equal(contacts[0].normal, [-1, 0, 0, 0, 0])
    assert np.all(u0 == 0) and np.all(v0 == -1)
    M1, K1, *_ = BM.bar_inputs(1)
    assert M1.toarray().tolist() == [[1.0]] and K1.nnz == 0
    with pytest.raises(ValueError, match="dofs"):
        BM.bar_inputs(0)


def test_the_kernel_clock_marks_the_loop_and_is_undone_even_on_error():
    ready = driver.ready
    with BM.kernel_clock() as marks:
        assert driver.ready is not ready
        BM.measure(3, steps=5, repeat=1)
        assert marks["exit"] >= marks["enter"] > 0
    assert driver.ready is ready
    with pytest.raises(RuntimeError), BM.kernel_clock():
        raise RuntimeError("inside")
    assert driver.ready is ready


def test_a_size_row_is_complete_and_saving_less_holds_less():
    every = BM.measure(200, steps=60, repeat=1)
    less = BM.measure(200, steps=60, repeat=1, save_every=20)
    for row in (every, less):
        assert row["dofs"] == 200 and row["lcp_share"] == 0.0  # the wall holds: no LCP
        assert all(math.isfinite(row[k]) and row[k] > 0 for k in
                   ("model_s", "setup_s", "after_s", "us_step", "peak_mb", "result_mb"))
        assert row["ns_dof_step"] == pytest.approx(1e3 * row["us_step"] / 200)
    # every step: 61 rows of u, v, a; every 20th and the last: 4 rows
    assert every["result_mb"] > 10 * less["result_mb"]
    assert every["result_mb"] >= 61 * 3 * 200 * 8 / 1e6
    assert every["peak_mb"] > less["peak_mb"]
    with pytest.raises(ValueError, match="steps"):
        BM.measure(10, steps=0)


def test_the_table_is_relative_to_its_100_dof_row():
    rows = BM.size_table((10, 100), steps=20, repeat=1)
    assert [r["dofs"] for r in rows] == [10, 100] and rows[1]["vs_100"] == 1.0
    assert rows[0]["vs_100"] == pytest.approx(rows[0]["ns_dof_step"] / rows[1]["ns_dof_step"])


def _row(dofs, ns, peak, result=1.0):
    return dict(dofs=dofs, ns_dof_step=ns, peak_mb=peak, result_mb=result, model_s=0.01,
                setup_s=0.002, us_step=ns * dofs / 1e3)


def test_the_text_says_what_the_rows_say():
    every = [_row(100, 60.0, 1.0), _row(100_000, 90.0, 300.0, 240.0)]
    less = [_row(100, 60.0, 0.5), _row(100_000, 63.0, 70.0, 4.8)]
    text = BM.scaling_text(every, less, 100)
    assert "from 60 to 63 ns saving every 100th step (+5 %)" in text
    assert "from 60 to 90 ns saving every step (+50 %)" in text
    assert "2.4 MB a step" in text and "300 MB saving every step" in text
    assert "(the result itself 240 MB) against 70 MB" in text
    with pytest.raises(ValueError, match="same sizes"):
        BM.scaling_text(every, less[:1], 100)


def test_the_big_model_axes_draw_each_table():
    every = [_row(10, 100.0, 0.1), _row(1000, 60.0, 3.0)]
    less = [_row(10, 100.0, 0.05), _row(1000, 55.0, 1.0)]
    cost_ax, memory_ax = plotting.big_model_axes({"every": every, "less": less})
    assert [ln.get_label() for ln in cost_ax.get_lines()] == ["every", "less"]
    assert list(cost_ax.get_lines()[1].get_ydata()) == [100.0, 55.0]
    assert [t.get_text() for t in memory_ax.get_legend().get_texts()][-1].startswith("set-up")
    plt.close("all")


def test_a_new_interpreter_starts_warm():
    seconds = BM.first_call_seconds()
    assert 0.0 < seconds < 60.0  # a warm cache: no compilation (a cold one takes minutes)
