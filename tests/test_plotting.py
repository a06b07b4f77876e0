"""vibrocontact.plotting: one style per method family, readable fonts, axes returned."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from vibrocontact import plotting  # noqa: E402
from vibrocontact import work_precision as wp  # noqa: E402


def _curve(label, family, cpu, err):
    cpu, err = np.asarray(cpu, float), np.asarray(err, float)
    return wp.Curve("q", label, family, {}, "dt", np.geomspace(0.1, 0.001, cpu.size),
                    np.zeros(cpu.size), err, cpu)


def test_every_family_has_its_own_colour_and_marker():
    styles = [(s["color"], s["marker"]) for s in plotting.FAMILY_STYLE.values()]
    assert len(set(c for c, _ in styles)) == len(styles)
    assert plotting.FAMILY_STYLE["siconos"]["color"] == "black"
    for label, family, _ in wp.family_variants("bar_duration"):
        assert family in plotting.FAMILY_STYLE


def test_variants_keep_the_family_colour_and_change_the_line():
    a, b = plotting.family_style("solve_ivp", 0), plotting.family_style("solve_ivp", 1)
    assert a["color"] == b["color"] and a["marker"] == b["marker"]
    assert a["linestyle"] != b["linestyle"]
    assert plotting.family_style("unknown")["color"] == "0.5"
    with pytest.raises(ValueError, match="variant"):
        plotting.family_style("arctan", -1)


def test_the_same_family_is_drawn_alike_in_two_panels():
    fig, (ax1, ax2) = plt.subplots(1, 2)
    curves1 = [_curve("constraint", "constraint", [1e-4, 1e-3], [1e-2, 1e-3]),
               _curve("siconos", "siconos", [1e-3, 1e-2], [1e-2, 1e-3])]
    curves2 = [_curve("siconos", "siconos", [1e-3, 1e-2], [1e-2, 1e-3]),
               _curve("moreau-jean", "moreau-jean", [1e-4, 1e-3], [1e-2, 1e-3]),
               _curve("constraint", "constraint", [1e-4, 1e-3], [1e-2, 1e-3])]
    plotting.work_precision_axes(curves1, ax=ax1, targets=(1e-2,))
    plotting.work_precision_axes(curves2, ax=ax2)
    colour = {ax: {ln.get_label(): ln.get_color() for ln in ax.get_lines()} for ax in (ax1, ax2)}
    assert colour[ax1]["siconos"] == colour[ax2]["siconos"] == "black"
    assert colour[ax1]["constraint"] == colour[ax2]["constraint"]
    for text in ax1.get_legend().get_texts():
        assert text.get_fontsize() >= plotting.MIN_FONT
    assert ax1.xaxis.label.get_fontsize() >= plotting.MIN_FONT
    plt.close(fig)


def test_fonts_never_below_the_minimum():
    ax = plotting.work_precision_axes([_curve("c", "constraint", [1e-4], [1e-2])], fontsize=5)
    assert ax.yaxis.label.get_fontsize() >= plotting.MIN_FONT
    leg = plotting.family_legend(ax.figure, ["constraint", "siconos"], fontsize=4)
    assert all(t.get_fontsize() >= plotting.MIN_FONT for t in leg.get_texts())
    assert [t.get_text() for t in leg.get_texts()] == ["constraint (paper)", "Siconos"]
    plt.close("all")


def test_stability_map_checks_its_shape_and_marks_both_kinds():
    works = np.array([[True, False, False], [True, True, False]])
    ax = plotting.stability_map_axes([1e-3, 1e-2, 1e-1], [1.0, 10.0], works,
                                     line=lambda x: 1 / x, line_label="theory")
    offsets = [c.get_offsets() for c in ax.collections]
    assert len(offsets[0]) == 3 and len(offsets[1]) == 3  # works / fails
    with pytest.raises(ValueError, match="shape"):
        plotting.stability_map_axes([1e-3], [1.0, 10.0], works)
    plt.close("all")


def test_per_step_axes_skips_missing_points():
    ax = plotting.per_step_axes([21, 101, 1001], {"constraint": [1.0, 4.0, 40.0],
                                                  "siconos": [30.0, np.nan, np.nan]})
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    assert len(lines["Siconos"].get_xdata()) == 1
    assert lines["constraint (paper)"].get_color() == plotting.FAMILY_STYLE["constraint"]["color"]
    plt.close("all")
