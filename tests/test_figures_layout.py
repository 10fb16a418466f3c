"""Every figure at its printed size (one PRL column, 8.6 cm, or two, 17.8 cm): no two texts
overlap and none sticks out of the figure. Fed synthetic profiles of the paper's ranges: this
checks the layout, not the physics (the end-to-end test draws them from real runs)."""

import numpy as np
import pytest
import xarray as xr

from wallfriction.figures import figs, style
from wallfriction.reduce.combine import combine

Z = np.arange(1.0, 44.0, 2.0)
ANGLES = np.linspace(-np.pi, np.pi, 37)
ANGLE_C = 0.5 * (ANGLES[:-1] + ANGLES[1:])


def _case(V, M, mu_pw, plug=False):
    rng = np.random.default_rng(int(100 * mu_pw + 10 * V + M))
    vx = V * (0.8 if plug else np.exp(-Z / 8.0)) + 0.01 * V * rng.standard_normal(len(Z))
    Tx = (0.02 * V * np.exp(-Z / 10.0) + 1e-4) ** 2 * 50
    mu_w = mu_pw * (vx / np.sqrt(Tx)) ** 1.7 / (1.2 + (vx / np.sqrt(Tx)) ** 1.7)
    data = {"vx": vx, "Tx": Tx, "Tz": 0.8 * Tx, "mu_w": mu_w, "mu_xz": 0.35 + 0 * Z,
            "gamma_dot_side": np.gradient(vx, Z), "inertial_number": np.abs(np.gradient(vx, Z)) / 5.0,
            "n_side_contacts": 30.0 + 0 * Z}
    ds = xr.Dataset({k: ("z", v) for k, v in data.items()}, coords={"z": Z})
    for k in data:
        ds[f"{k}_err"] = ("z", 0.03 * np.abs(data[k]))
    pdf = 1.0 / (2 * np.pi) * (1 + 0.8 * np.cos(ANGLE_C[None, :] - np.array([[0.0], [0.3], [0.6], [1.0]])))
    ds = ds.assign_coords(pdf_height=[3.0, 9.0, 18.0, 36.0], angle=ANGLE_C)
    ds["force_angle_pdf"] = (("pdf_height", "angle"), pdf)
    ds.attrs.update(V=V, M=M, mu_pw=mu_pw)
    return ds


CASES = {f"V{V}_M{M}_mu{mu}": _case(V, M, mu, plug=mu == 0.05)
         for V, M in ((0.1, 0.2), (1.0, 0.2), (10.0, 0.2), (1.0, 2.0)) for mu in (0.05, 0.1, 0.2, 0.3)}
FIT = {"A": 1.05, "B": 1.62, "A_ci95": [0.8, 1.4], "B_ci95": [1.3, 1.9],
       "selection": {"min_contacts": 5.0, "wall_margin": 3.0}}


def _packing():
    rng = np.random.default_rng(0)
    return {"positions": rng.uniform([0, 0, 1], [20, 10, 44], (2000, 3)),
            "bottom_positions": rng.uniform([0, 0, 0], [20, 10, 0.5], (300, 3)),
            "top_positions": rng.uniform([0, 0, 44], [20, 10, 45], (300, 3))}


def _build(number):
    group = [CASES[f"V10.0_M0.2_mu{mu}"] for mu in (0.05, 0.1, 0.2, 0.3)]
    if number == 1:
        return figs.fig1(group, _packing(), None), style.DOUBLE
    if number == 2:
        return figs.fig2(group, None), style.DOUBLE
    if number == 3:
        return figs.fig3([CASES["V1.0_M0.2_mu0.1"], CASES["V1.0_M0.2_mu0.3"]], None), style.DOUBLE
    combined = combine(CASES)
    if number == 4:
        return figs.fig4(combined, None), style.SINGLE
    return figs.fig5(combined, FIT, None), style.SINGLE


@pytest.mark.parametrize("number", [1, 2, 3, 4, 5])
def test_figure_fits_its_printed_width_without_overlapping_text(number):
    import matplotlib.pyplot as plt

    fig, width = _build(number)
    try:
        assert fig.get_figwidth() == pytest.approx(width, rel=1e-6)
        assert style.text_overlaps(fig) == []
        assert style.outside_figure(fig) == []
    finally:
        plt.close(fig)


def test_the_overlap_check_sees_an_overlap():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 2))
    ax.text(0.5, 0.5, "some words")
    ax.text(0.52, 0.5, "more words")
    try:
        assert style.text_overlaps(fig) == [("some words", "more words")]
    finally:
        plt.close(fig)


def test_a_fit_at_its_bound_says_so():
    label = figs.fit_label({"A": 1000.0, "B": 1.6, "A_ci95": [3.0, 1000.0], "B_ci95": [1.2, 2.0]})
    assert "1000" not in label and "bound" in label
    assert "[3.00, bound]" in label and "$B=1.60$ [1.20, 2.00]" in label
