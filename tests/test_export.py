"""`wallfriction export`: a case's samples, walls included, as OVITO and ParaView read them.
Needs the export extra (ase, meshio) and OVITO's Python module (the test extra)."""

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

pytest.importorskip("ase")
pytest.importorskip("meshio")


@pytest.fixture(scope="module")
def case(packing, short_run):
    """A short real run (simulate's own records) and the packing it started from."""
    tmp, raw = short_run
    return tmp, raw, packing


def test_extxyz_opens_in_ovito_with_grains_walls_radii_and_velocities(case):
    ovito_io = pytest.importorskip("ovito.io")
    tmp, raw, packing = case
    out = tmp / "case.extxyz"
    subprocess.run([sys.executable, "-m", "wallfriction", "export", str(raw), "-o", str(out)], check=True)
    n_walls = len(packing["bottom_radii"]) + len(packing["top_radii"])
    with xr.open_dataset(raw, engine="netcdf4") as ds:
        pipeline = ovito_io.import_file(str(out))
        assert pipeline.source.num_frames == ds.sizes["sample"] == 2
        data = pipeline.compute(1)
        n = ds.sizes["grain"]
        assert data.particles.count == n + n_walls
        np.testing.assert_allclose(data.particles["Radius"][:n], ds["radius"].values, rtol=1e-6)
        close = dict(rtol=1e-6, atol=1e-6)  # float32 records
        np.testing.assert_allclose(data.particles["Velocity"][:n], ds["velocity"][1].values, **close)
        np.testing.assert_allclose(data.particles["Position"][:n], ds["position"][1].values, **close)
        kind = np.asarray(data.particles["kind"])
        assert (kind[:n] == 0).all() and (kind[n:] > 0).all()
        # the bottom wall has moved by V t along x (wrapped into the 20 d box)
        t = float(ds["time"][1])
        bottom = np.asarray(data.particles["Position"])[kind == 1]
        np.testing.assert_allclose(bottom[:, 0], (np.asarray(packing["bottom_positions"])[:, 0] + t) % 20.0,
                                   atol=1e-5)
        np.testing.assert_allclose(data.particles["Velocity"][kind == 1][:, 0], 1.0)


def test_vtu_frames_read_back_with_meshio(case):
    import meshio

    tmp, raw, packing = case
    subprocess.run([sys.executable, "-m", "wallfriction", "export", str(raw), "--format", "vtu",
                    "--samples", "-1", "--no-walls", "-o", str(tmp / "snap.vtu")], check=True)
    mesh = meshio.read(tmp / "snap_0000.vtu")
    with xr.open_dataset(raw, engine="netcdf4") as ds:
        np.testing.assert_allclose(mesh.points, ds["position"][-1].values, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(mesh.point_data["velocity"], ds["velocity"][-1].values, rtol=1e-6)
        np.testing.assert_allclose(mesh.point_data["radius"], ds["radius"].values)
