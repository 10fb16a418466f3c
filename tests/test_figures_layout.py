"""Every figure at its printed size (one PRL column, 8.6 cm, or two, 17.8 cm): no two texts
overlap, none sticks out of the figure, and, drawn from the archived paper-scale profiles
(archive/paper, config.yaml's walls, and archive/paper_random), no legend (every one of an axes),
inset or label hides data and every labelled axis shows values.
The synthetic profiles of the paper's ranges check the layout of all sixteen cases; the
archived ones check it on the data the figures show (a made-up profile cannot see a legend
over real points)."""

from pathlib import Path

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


ARCHIVES = Path(__file__).resolve().parents[1] / "archive"
ARCHIVE = ARCHIVES / "paper"  # config.yaml's walls and settings, filling up to the sixteen cases


def _archived(number, folder=ARCHIVE, others_from=None):
    """Figure ``number`` from the profiles of the archive ``folder``, as the workflow builds it
    from an archive: figure 1 with the archive's packing, figures 4 and 5 from every case of its
    own seed (figure 5 with their own fit), its runs from other seeds as the realisations of
    figures 2 and 5. With ``others_from``, figures 2 and 5 also draw that archive's runs of the
    same cases as realisations (the same cases between other walls: real profiles, where a
    second seed's would lie). A figure whose cases the archive does not hold yet is skipped,
    saying which."""
    from wallfriction.analysis import scaling_fit

    runs = {p.stem: xr.load_dataset(p) for p in sorted((folder / "profiles").glob("*.nc"))}
    prof = {c: d for c, d in runs.items() if "_seed" not in c}
    others = [d for c, d in runs.items() if "_seed" in c]
    if others_from is not None:
        others += [xr.load_dataset(p) for p in sorted((others_from / "profiles").glob("*.nc"))]
    need = {1: V10, 2: V10, 3: ("V1_M0.2_mu0.1", "V1_M0.2_mu0.3")}.get(number, ())
    if any(c not in prof for c in need):
        pytest.skip(f"{folder.name} does not hold figure {number}'s cases yet: "
                    f"{[c for c in need if c not in prof]}")
    if number == 1:
        with xr.open_dataset(folder / "prepared" / "N10000_seed1.nc") as p:
            packing = {k: p[k].values for k in p.data_vars}
        return figs.fig1([prof[c] for c in V10], packing, None)
    if number == 2:
        return figs.fig2([prof[c] for c in V10], None, realisations=others)
    if number == 3:
        return figs.fig3([prof[c] for c in need], None)
    combined = combine(prof)
    if number == 4:
        return figs.fig4(combined, None)
    return figs.fig5(combined, scaling_fit.fit_profiles(combined), None, realisations=others)


V10 = tuple(f"V10_M0.2_mu{mu}" for mu in ("0.05", "0.1", "0.2", "0.3"))


@pytest.mark.parametrize("number,folder,others_from", [
    *[(k, "paper", None) for k in (1, 2, 3, 4, 5)], (2, "paper", "paper_random"),
    (5, "paper", "paper_random"), *[(k, "paper_random", None) for k in (1, 2, 3, 4, 5)]])
def test_a_figure_of_the_archived_runs_hides_no_data(number, folder, others_from, monkeypatch):
    import matplotlib.pyplot as plt

    shown = []
    monkeypatch.setattr(style, "save", lambda fig, out, notes="": shown.append(fig))
    _archived(number, ARCHIVES / folder, others_from and ARCHIVES / others_from)
    fig = shown[0]
    try:
        assert style.text_overlaps(fig) == []
        assert style.outside_figure(fig) == []
        assert style.data_under_text(fig) == []
        assert style.unlabelled_axes(fig) == []
    finally:
        plt.close(fig)


def test_the_data_check_sees_a_legend_over_points_and_a_curve_through_a_label():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3, 2))
    x = np.linspace(0, 1, 50)
    ax.plot(x, x, "o-", label="a curve with its markers")
    ax.legend(loc="center")
    ax.text(0.1, 0.1, "on the curve")
    ax.set_xlabel("x")
    found = dict(style.data_under_text(fig))
    assert any(k.startswith("legend") for k in found) and found.get("on the curve", 0) > 0
    plt.close(fig)
    # of two legends, the first (kept as a plain artist, as figures 4 and 5 keep their colours'
    # legend) over the points and the last clear of them: the first is found
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot(x, 0.5 + 0 * x, "o", color="k")
    first = ax.legend(handles=ax.get_lines(), labels=["over the points"], loc="center")
    ax.add_artist(first)
    ax.legend(handles=ax.get_lines(), labels=["clear of them"], loc="upper left")
    found = dict(style.data_under_text(fig))
    assert "legend: over the points" in found and "legend: clear of them" not in found
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([2.0, 5.0], [1.0, 2.0])
    ax.set_xscale("log")  # less than a decade: minor ticks only, none labelled by default
    ax.set_xlim(2.0, 5.0)
    ax.xaxis.set_minor_formatter(__import__("matplotlib").ticker.NullFormatter())
    ax.set_xlabel("x")
    assert any(s.startswith("x (x axis") for s in style.unlabelled_axes(fig))
    plt.close(fig)


def test_the_regimes_fit_and_figure_jobs_import_neither_the_engine_nor_numba(tmp_path):
    """The light jobs (regimes, fit, figures 4 and 5: local rules) run on the combined profiles
    of archive/paper in a fresh process, which must not load numba or the engine (seconds of
    import, and a compile where the cache is cold)."""
    import json
    import subprocess
    import sys

    prof = {p.stem: xr.load_dataset(p) for p in sorted((ARCHIVE / "profiles").glob("*.nc"))}
    combined = tmp_path / "profiles.nc"
    combine(prof).to_netcdf(combined)
    code = (
        "import sys, json\n"
        "from wallfriction.cli import main\n"
        f"p, out = {str(combined)!r}, {str(tmp_path)!r}\n"
        "assert main(['regimes', p, '-o', out + '/regimes.csv']) == 0\n"
        "assert main(['fit', p, '-o', out + '/fit.json']) == 0\n"
        "for k in (4, 5):\n"
        "    args = ['--profiles', p, '--fit', out + '/fit.json', '-o', out + f'/fig{k}.pdf']\n"
        "    assert main(['figure', str(k), *args]) == 0\n"
        "heavy = ('numba', 'wallfriction.engine')\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] == 'numba' or m.startswith(heavy[1]))\n"
        "print(json.dumps(heavy))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert json.loads(res.stdout.strip().splitlines()[-1]) == []
    fit = json.loads((tmp_path / "fit.json").read_text())
    assert fit["n_cases"] == len(prof) and "A" in fit and "A_ci95" in fit
    assert (tmp_path / "regimes.csv").read_text().count("\n") == len(prof) + 2  # comment, header, rows


def test_a_placed_legend_avoids_the_points_and_the_legend_before_it():
    """Points filling the left half: the legend goes right, where it hides none (the first
    place, upper left, would hide many); a second one avoids the first, which matplotlib's
    "best" does not see."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=(3, 2.4))
    gx, gy = np.meshgrid(np.linspace(0.0, 0.45, 20), np.linspace(0.0, 1.0, 20))
    ax.plot(gx.ravel(), gy.ravel(), "o", ms=2, color="k")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    handles = [Line2D([], [], marker="o", ls="", color="k", label=f"entry {k}") for k in range(3)]
    first = style.place_legend(ax, handles=handles, frameon=False)
    ax.add_artist(first)
    second = style.place_legend(ax, handles=handles[:1], frameon=False)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    assert first._loc != 2  # matplotlib's code of "upper left", the first place tried
    assert not first.get_window_extent(r).overlaps(second.get_window_extent(r))
    assert style.data_under_text(fig) == []
    plt.close(fig)
