"""The LAMMPS reference (studies/reference_dem.py) writes records that the project's reduction
reads as its own. Needs the ``lammps`` extra (installed by .ci/run)."""

import numpy as np
import pytest

from wallfriction.studies import reference_dem

pytestmark = pytest.mark.skipif(not reference_dem.available(), reason="needs the lammps extra")


@pytest.fixture(scope="module")
def reference(packing, tmp_path_factory):
    path = tmp_path_factory.mktemp("ref") / "raw.nc"
    ds = reference_dem.run_reference(packing, path, V=0.5, M=0.2, mu_pw=0.3, warmup_displacement=0.25,
                                     production_displacement=0.5, sample_displacement=0.25,
                                     log=lambda *_: None)
    return packing, ds


def test_grains_keep_their_identity_and_the_walls_their_place(reference):
    packing, ds = reference
    # 1.5 time units at V = 0.5: no grain moves more than 1 d (LAMMPS reorders its atoms)
    moved = np.asarray(ds["position"][-1]) - np.asarray(packing["positions"])
    moved[:, 0] -= 20.0 * np.round(moved[:, 0] / 20.0)
    assert np.abs(moved).max() < 1.0
    np.testing.assert_array_equal(ds["radius"].values, packing["radii"])
    assert ds.sizes["sample"] == 2 and float(ds["time"][-1]) == pytest.approx(1.5)


def test_sidewall_forces_obey_coulomb_and_point_into_the_walls(reference):
    _, ds = reference
    f = ds["side_force"].values.astype(float)
    wall = ds["side_wall"].values
    y = ds["side_point"].values[:, 1]
    assert len(f) > 0
    np.testing.assert_allclose(y[wall == 0], 0.0, atol=1e-5)
    np.testing.assert_allclose(y[wall == 1], 10.0, atol=1e-5)
    # the grains push the walls outwards: -y at y = 0, +y at y = l_y (in total: a separating
    # contact's damping can make one force briefly tensile, which LAMMPS's Hookean law allows)
    for w, outwards in ((0, -1.0), (1, 1.0)):
        if np.any(wall == w):
            assert outwards * f[wall == w, 1].sum() > 0
    # LAMMPS's Coulomb cap on the tangential spring, to float32 rounding
    tangential = np.hypot(f[:, 0], f[:, 2])
    assert np.all(tangential <= 0.3 * np.abs(f[:, 1]) * (1 + 1e-5) + 1e-6)


def test_the_reduction_reads_the_reference(reference):
    from wallfriction.reduce.profiles import reduce_case

    packing, ds = reference
    prof = reduce_case(ds, width=1.0, n_blocks=2, pdf_heights=(1.0,), pdf_width=1.0)
    # the volume fractions share each grain's volume among slices exactly
    volume = (np.pi / 6.0 * (2.0 * packing["radii"]) ** 3).sum()
    assert float(prof["phi"].sum()) * 20.0 * 10.0 * 1.0 == pytest.approx(volume, rel=1e-5)
    assert ds.attrs["stiffness_number"] > 1e3 and ds.attrs["dt_over_collision_time"] < 0.05
    # the bed carries its weight: the contact stress is compressive where the grains are
    assert float(prof["sigma_zz_contact"].where(prof["phi"] > 0.2).min()) > 0
