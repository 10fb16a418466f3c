"""The bumpy walls' constructions (scenes/walls.py), their grip, and the order they leave above
them (analysis/structure.py), against geometry that is known in closed form."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from wallfriction import workflow as wf
from wallfriction.analysis.structure import local_qlm, order_by_height, q_l
from wallfriction.scenes import walls
from wallfriction.scenes.shear_cell import prepare_packing, rewalled_packing

ROOT = Path(__file__).resolve().parents[1]
SQUARE = {"kind": "square", "pitch": 1.0, "diameter": 1.0}


def test_a_construction_is_spelled_out_in_full_and_bad_ones_are_refused():
    legacy = {"kind": "random", "min_distance": 0.6, "diameter": 1.0}
    assert walls.construction(None) == walls.LEGACY == legacy
    assert walls.construction({"kind": "square"}) == SQUARE
    assert walls.from_attr(walls.as_attr({"kind": "square", "pitch": 1.25})) == {**SQUARE, "pitch": 1.25}
    assert walls.from_attr(None) == walls.LEGACY  # a record from before the option
    for bad, word in (({"kind": "hexagonal"}, "kind"), ({"kind": "random", "pitch": 1.0}, "pitch"),
                      ({"kind": "square", "pitch": 0.0}, "pitch")):
        with pytest.raises(ValueError, match=word):
            walls.construction(bad)
    with pytest.raises(ValueError, match="does not tile"):
        walls.wall_layer({"kind": "square", "pitch": 1.5}, 0.5, 1, 20.0, 10.0)


def test_a_square_lattice_holds_a_grain_as_deep_as_its_pockets_are_in_closed_form():
    """Touching d spheres at pitch d: a d grain rests in a pocket at sqrt(1/2) d above the
    centres' plane and must rise to the saddle between two spheres, sqrt(3/4) d, to slide along
    x. The map is sampled at 0.02 d; h is smooth (quadratic) at the pocket and the saddle, and
    both lie on grid points, so the error is well below 1e-3 d (bisection: 1e-12 d)."""
    g = walls.grip(SQUARE, grain_diameters=(1.0, 1.1))
    assert g["1"]["rest_depth"] == pytest.approx(math.sqrt(0.75) - math.sqrt(0.5), abs=1e-3)
    # a 1.1 d grain: sqrt(1.05^2 - 0.25) - sqrt(1.05^2 - 0.5)
    assert g["1.1"]["rest_depth"] == pytest.approx(math.sqrt(1.05**2 - 0.25) - math.sqrt(1.05**2 - 0.5),
                                                   abs=1e-3)
    assert g["1"]["hole_fraction"] == 0.0


def test_the_random_layer_grips_less_than_the_lattice_and_lets_no_grain_through():
    """Random sequential addition at 0.6 d saturates: every point of the plane lies within
    0.6 d of a centre, so a grain of 0.9 d is held everywhere (no holes), in shallower pockets
    than the lattice's (the issue's 'bumps about 0.4 d deep, no pocket to lock in')."""
    rand = walls.grip(None, seed=3, grain_diameters=(0.9,))
    square = walls.grip(SQUARE, grain_diameters=(0.9,))
    assert rand["0.9"]["hole_fraction"] == 0.0
    assert 0.0 < rand["0.9"]["rest_depth"] < 0.5 * square["0.9"]["rest_depth"]


@pytest.fixture(scope="module")
def small_packing():
    return prepare_packing(150, 3, settle_time=0.5, fine_steps=5, rest_max_time=0.0, fine_max_sweeps=10000)


def _gaps(grains, radii, wall_pos, wall_r, lx):
    d = grains[:, None, :] - wall_pos[None]
    d[..., 0] -= lx * np.round(d[..., 0] / lx)
    return np.linalg.norm(d, axis=2) - (radii[:, None] + wall_r[None])


def test_rewalled_packing_lays_the_new_walls_touching_the_bed_without_overlap(small_packing):
    """The same grains between square walls: each layer moved away from the bed just far
    enough that its nearest grain touches it (gap 0 to round-off) and none overlaps."""
    p = rewalled_packing(small_packing, SQUARE)
    np.testing.assert_array_equal(p["positions"], small_packing["positions"])
    assert json.loads(str(p["wall_construction"]))["kind"] == "square"
    lx = float(p["box_lx"])
    for name in ("bottom", "top"):
        assert len(p[f"{name}_radii"]) == 20 * 10  # 20 x 10 d at pitch 1
        gaps = _gaps(p["positions"], p["radii"], p[f"{name}_positions"], p[f"{name}_radii"], lx)
        # the clearance is solved in closed form per pair: the nearest grain touches to round-off
        assert gaps.min() == pytest.approx(0.0, abs=1e-9)
    assert walls.packing_wall_attrs(p)["wall_escape_depth"] == pytest.approx(0.159, abs=1e-3)


@pytest.mark.slow
def test_a_packing_prepared_on_square_walls_records_them_and_its_grains_rest_on_them(tmp_path):
    """prepare_packing with walls = square: the walls are the lattice (20 x 10 spheres each),
    the construction travels in the packing file, and a run from it records the construction
    and the grip in its raw records, which reduce carries into the profile (run_*)."""
    from wallfriction.io.packing import read_packing, write_packing
    from wallfriction.reduce.profiles import reduce_case, run_attrs
    from wallfriction.simulate import CaseSpec, run_case

    p = prepare_packing(150, 3, settle_time=0.5, fine_steps=5, rest_max_time=0.0, fine_max_sweeps=10000,
                        walls={"kind": "square"})
    assert len(p["bottom_radii"]) == len(p["top_radii"]) == 200
    np.testing.assert_allclose(p["bottom_positions"][:, 2], 0.5)
    gaps = _gaps(p["positions"], p["radii"], p["bottom_positions"], p["bottom_radii"], float(p["box_lx"]))
    # no grain fell into the lattice (that would be an overlap of a good part of d): what is left
    # is deposition's overlaps, coarse steps of 1e-2 at landing speeds of a few sqrt(g d)
    assert gaps.min() > -0.05
    write_packing(p, tmp_path / "packing.nc")
    back = read_packing(tmp_path / "packing.nc")
    assert walls.from_attr(str(back["wall_construction"])) == SQUARE
    spec = CaseSpec(case="V1_M0.2_mu0.3", V=1.0, M=0.2, mu_pw=0.3, displacement_per_step=5e-3, dt_max=5e-3,
                    warmup_displacement=0.1, production_displacement=0.5, sample_displacement=0.25)
    import xarray as xr

    with xr.open_dataset(run_case(spec, back, tmp_path / "raw.nc", log=lambda *_: None),
                         engine="netcdf4") as ds:
        ds = ds.load()
    assert walls.from_attr(ds.attrs["wall_construction"]) == SQUARE
    assert ds.attrs["wall_escape_depth"] == pytest.approx(0.159, abs=1e-3)
    prof = reduce_case(ds)
    prof.attrs.update(run_attrs(ds))
    assert walls.from_attr(prof.attrs["run_wall_construction"]) == SQUARE


def test_an_archive_of_random_walls_matches_a_config_that_names_them_and_refuses_the_lattice():
    """archive/paper_random predates the option (its packing spec has no walls): a config that spells
    out the random layer matches it, one with the square lattice is refused by name."""
    config = wf.load_config([ROOT / "config.yaml"])
    config["archive"] = "archive/paper_random"
    config["preparation"]["walls"] = {"kind": "random", "min_distance": 0.6}
    assert wf.archive_index(config, ROOT)["cases"]
    config["preparation"]["walls"] = {"kind": "square"}
    with pytest.raises(ValueError, match="walls"):
        wf.archive_index(config, ROOT)


def test_the_config_schema_refuses_an_unknown_construction_and_a_key_of_the_other_kind():
    for walls_spec in ({"kind": "hexagonal"}, {"kind": "random", "pitch": 1.0},
                       {"kind": "square", "min_distance": 0.6}, {"pitch": 1.0}):
        config = wf.load_config([ROOT / "config.yaml"])
        config["preparation"]["walls"] = walls_spec
        with pytest.raises(ValueError, match="walls"):
            wf.validate_config(config)


def _sc(n):
    return np.indices((n, n, n)).reshape(3, -1).T.astype(float) + 1.0


def _fcc(n):
    base = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.indices((n, n, n)).reshape(3, -1).T
    return ((cells[:, None, :] + base[None]) * math.sqrt(2.0)).reshape(-1, 3) + 1.0


@pytest.mark.parametrize("lattice, q4, q6", [(_sc, 0.76376, 0.35355), (_fcc, 0.19094, 0.57452)])
def test_steinhardt_order_of_a_grain_inside_a_crystal_is_the_crystals(lattice, q4, q6):
    """Inside a simple cubic or fcc crystal of touching unit grains, q_4 and q_6 take their
    tabulated values (Steinhardt et al. 1983) to round-off; the period along x is the crystal's."""
    x = lattice(6)
    r = np.full(len(x), 0.5)
    lx = 6.0 * (1.0 if lattice is _sc else math.sqrt(2.0))
    inner = np.all((x[:, 1:] > x[:, 1:].min() + 1.2) & (x[:, 1:] < x[:, 1:].max() - 1.2), axis=1)
    # the grains are exactly on the lattice: q_l is exact to round-off; 1e-4 is the tabulated
    # values' last digit
    for l, want in ((4, q4), (6, q6)):
        qlm, count, _ = local_qlm(x, r, lx, l)
        np.testing.assert_allclose(q_l(qlm)[inner], want, atol=1e-4)
    edges = np.array([x[inner, 2].min() - 0.1, x[inner, 2].max() + 0.1])
    if lattice is _fcc:  # inside the crystal every bond is ordered (q_6 . q_6* = 1 > 0.7)
        assert order_by_height(x, r, lx, edges)["crystal_like"][0] > 0.9


def test_a_random_packing_has_no_crystal_like_grains_by_height():
    """Grains at random positions (a gas at the same density): no slice crystal-like. Random
    bonds give normalised q_6 q_6* near 0 with a spread of about 1/sqrt(13); 7 of them above 0.7
    at once is rare, so a share above 5 % would mean the criterion is wrong."""
    rng = np.random.default_rng(1)
    x = rng.uniform([0, 0, 0], [10, 10, 10], (1000, 3))
    o = order_by_height(x, np.full(1000, 0.5), 10.0, np.array([2.0, 5.0, 8.0]))
    assert np.all(o["crystal_like"] < 0.05)


def test_a_scene_files_square_layer_is_the_lattice_and_its_pitch_is_named_pitch():
    """Scene files use the config's name: kind square with pitch builds the same spheres as the
    older grid with spacing; the other kind's key is refused by name."""
    from wallfriction.scenes.scenefile import SceneError, scene_from_dict

    def scene(layer):
        return {"grains": {"positions": [[1.0, 1.0, 2.0]], "radii": [0.5]},
                "walls": [{"name": "floor", "friction": 0.5, "spheres": {"layer": layer}}]}

    base = {"origin": [0, 0, 0.5], "size": [4.0, 3.0], "diameter": 1.0}
    square = scene_from_dict(scene({**base, "kind": "square", "pitch": 1.0}))[0].walls[0]
    grid = scene_from_dict(scene({**base, "kind": "grid", "spacing": 1.0}))[0].walls[0]
    assert len(square.sphere_radii) == 12
    np.testing.assert_array_equal(square.sphere_positions, grid.sphere_positions)
    with pytest.raises(SceneError, match="pitch"):
        scene_from_dict(scene({**base, "kind": "square", "spacing": 1.0}))


def test_the_approach_cuts_real_raw_records_into_windows_with_their_own_sidewall_contacts(short_run):
    """studies/walls on a real run (conftest's short run through simulate): a window of all
    samples reduces to the whole run's profile, and each one-sample window holds exactly that
    sample's sidewall contacts and ends at that sample's wall travel."""
    import xarray as xr

    from wallfriction.reduce.profiles import reduce_case
    from wallfriction.studies.walls import approach, order_near_walls, sample_window

    _, raw = short_run
    with xr.open_dataset(raw, engine="netcdf4") as ds:
        ds = ds.load()
    n = ds.sizes["sample"]
    assert n >= 2
    whole = reduce_case(sample_window(ds, 0, n), n_blocks=1, pdf_heights=())
    full = reduce_case(ds, n_blocks=1, pdf_heights=())
    np.testing.assert_array_equal(whole["vx"].values, full["vx"].values)
    for s in range(n):
        w = sample_window(ds, s, s + 1)
        assert w.sizes["side_contact"] == int(ds["side_count"][s])
        first = int(ds["side_count"][:s].sum())
        np.testing.assert_array_equal(w["side_force"].values,
                                      ds["side_force"].values[first:first + w.sizes["side_contact"]])
    V = float(ds["V"])
    spacing = float(np.diff(ds["time"].values).mean()) * V
    rows = approach(raw, spacing)
    assert [r["d_end"] for r in rows] == pytest.approx(list(ds["time"].values * V))
    assert all(r["regime"] in ("A", "B", "C", "ambiguous") for r in rows)
    order = order_near_walls(raw)
    assert [r["where"] for r in order][:3] == ["bottom layer 1", "bottom layer 2", "bottom layer 3"]
    assert sum(r["grains"] for r in order if "layer" in r["where"]) > 0


def test_a_profile_compared_with_itself_differs_by_nothing_and_with_another_by_its_largest_gap():
    """studies/walls.compare_profiles on archived profiles: zero against itself; against the
    mu_pw = 0.2 case of the same group, the largest v_x gap it reports is the one a direct
    reading of both files gives."""
    import xarray as xr

    from wallfriction.studies.walls import compare_profiles

    a = ROOT / "archive/paper_random/profiles/V10_M0.2_mu0.3.nc"
    b = ROOT / "archive/paper_random/profiles/V10_M0.2_mu0.2.nc"
    same = compare_profiles(a, a)
    assert same["vx_max_diff"] == 0.0 and same["mu_ratio_max_diff_inner"] == 0.0
    assert same["regime_a"] == same["regime_b"] == "A"
    with xr.open_dataset(a, engine="netcdf4") as pa, xr.open_dataset(b, engine="netcdf4") as pb:
        n = min(pa.sizes["z"], pb.sizes["z"])
        want = float(np.nanmax(np.abs(pa["vx"].values[:n] - pb["vx"].values[:n]))) / 10.0
    assert compare_profiles(a, b)["vx_max_diff"] == pytest.approx(want, rel=1e-12)


def test_an_approach_table_is_read_back_as_it_was_written_and_a_fresh_run_replaces_its_rows(short_run,
                                                                                           tmp_path):
    """`approach --rows` keeps runs whose records are gone: a table read back and written again
    is the same file, and a run given again as raw records is not counted twice."""
    from wallfriction.studies.walls import main, read_rows

    _, raw = short_run
    first = tmp_path / "a.csv"
    assert main(["approach", str(raw), "--window", "0.25", "-o", str(first)]) == 0
    again = tmp_path / "b.csv"
    assert main(["approach", "--rows", str(first), "-o", str(again)]) == 0
    assert again.read_text() == first.read_text()
    both = tmp_path / "c.csv"
    assert main(["approach", str(raw), "--rows", str(first), "--window", "0.25", "-o", str(both)]) == 0
    assert both.read_text() == first.read_text()
    rows = read_rows(first)
    assert rows and all(isinstance(r["d_end"], float) and r["code"] == "project" for r in rows)
