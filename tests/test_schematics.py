"""The schematics draw from the package's own rows and parameters, and refuse bad input."""
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from vibrocontact import geometry, schematics, transducer  # noqa: E402
from vibrocontact.scenes.vibromotor import LENGTH, contact_rows  # noqa: E402


def _texts(ax):
    return " ".join(t.get_text() for t in ax.texts)


def _arrows(ax, colour):
    """(start, end) of every annotate arrow of ``colour`` in the axes."""
    rgba = matplotlib.colors.to_rgba(colour)
    return [(np.asarray(a.xyann, float), np.asarray(a.xy, float)) for a in ax.texts
            if getattr(a, "arrow_patch", None) is not None
            and np.allclose(a.arrow_patch.get_edgecolor(), rgba)]


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_contact_pair_prints_the_rows_of_relative_rows():
    ax = schematics.contact_pair(normal_deg=-30.0)
    normal_row, tangent_row = geometry.relative_rows(
        4, (0, 1), (2, 3), [math.cos(math.radians(-30)), math.sin(math.radians(-30))])
    text = _texts(ax)
    assert schematics._row(normal_row) in text and schematics._row(tangent_row) in text
    assert "$d_0$" in text and "$F_N$" in text and "$F_T$" in text


def test_contact_pair_normal_force_arrows_push_the_bodies_apart():
    ax = schematics.contact_pair(normal_deg=-90.0)
    n0 = np.array([0.0, -1.0])
    red = _arrows(ax, "tab:red")
    assert len(red) == 2
    # the two F_N arrows: one above body i pointing up (-n0), one below j pointing down (+n0)
    (start_i, end_i), (start_j, end_j) = sorted(red, key=lambda se: -se[0][1])
    assert (end_i - start_i) @ n0 < 0 < (end_j - start_j) @ n0
    # friction: -tau0 F_T on i, +tau0 F_T on j (package sign +P_T^T F_T)
    tau = np.array([1.0, 0.0])
    (s_i, e_i), (s_j, e_j) = sorted(_arrows(ax, "tab:green"), key=lambda se: -se[0][1])
    assert (e_i - s_i) @ tau < 0 < (e_j - s_j) @ tau


def test_ukp_values_come_from_the_case():
    case = transducer.example_ferrite_ukp()
    text = _texts(schematics.ukp())
    assert f"{transducer.normal_force_of(case):.2f} N" in text
    assert f"{1e3 * transducer.drive_amplitude(case):.0f} mN" in text
    assert f"n = {case.turns}" in text
    assert f"{case.omega_rad_per_s / (2 * math.pi) / 1e3:.1f} kHz" in text
    # a changed field changes the figure
    text_wide_gap = _texts(schematics.ukp(gap_m=2 * case.gap_m))
    assert f"{2e6 * case.gap_m:.0f} µm" in text_wide_gap
    assert f"{transducer.normal_force_of(case):.2f} N" not in text_wide_gap


def test_ukp_rejects_unknown_and_non_positive_parameters():
    with pytest.raises(ValueError, match="gap_width"):
        schematics.ukp(gap_width=1.0)
    with pytest.raises(ValueError, match="gap_m"):
        schematics.ukp(gap_m=0.0)


@pytest.mark.parametrize("phi_deg", [-20.0, 0.0, 12.5])
def test_vibromotor_link_lies_on_the_normal_side_of_the_tip(phi_deg):
    ax = schematics.vibromotor(phi_deg)
    normal_row, _ = contact_rows(math.radians(phi_deg), 3, 0, 1, 2)
    block = [p for p in ax.patches if type(p).__name__ == "Polygon"][0]
    centre = block.get_xy()[:4].mean(0)
    assert (centre - [LENGTH, 0.0]) @ normal_row[:2] > 0
    assert f"{phi_deg:g}" in _texts(ax)


def test_vibromotor_and_geometry_reject_bad_angles():
    with pytest.raises(ValueError, match="phi_deg"):
        schematics.vibromotor(90.0)
    with pytest.raises(ValueError, match="fy_ratio"):
        schematics.vibromotor(5.0, fy_ratio=0.0)
    with pytest.raises(ValueError, match="phi_deg"):
        schematics.contact_geometry(-95.0)


def test_contact_geometry_prints_the_plane_rows():
    phi = 25.0
    normal_row, _ = geometry.plane_rows(3, (0, 1), math.radians(phi), link=2)
    assert schematics._row(normal_row) in _texts(schematics.contact_geometry(phi))


def test_drawing_into_given_axes_returns_them():
    fig, axes = plt.subplots(1, 4)
    for ax, draw in zip(axes, (schematics.contact_pair, schematics.ukp,
                               lambda ax: schematics.vibromotor(10.0, ax=ax),
                               lambda ax: schematics.contact_geometry(ax=ax))):
        assert draw(ax=ax) is ax
