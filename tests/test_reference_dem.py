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


def test_a_stopped_reference_resumes_from_its_checkpoint(reference, tmp_path):
    """SIGTERM after the first production sample: the run saves LAMMPS's restart file and its
    samples, raises StopRequested and writes no output; a rerun resumes and finishes. The
    checkpoint's folder does not exist yet, as results/checkpoints/ on a fresh clone whose
    first job is a reference (LAMMPS's write_restart does not create it)."""
    import os
    import signal

    from wallfriction.io.stopping import StopRequested

    packing, whole = reference
    args = dict(V=0.5, M=0.2, mu_pw=0.3, warmup_displacement=0.25, production_displacement=0.5,
                sample_displacement=0.25)
    out, ckpt = tmp_path / "raw.nc", tmp_path / "checkpoints" / "ref.npz"
    lines = []

    def stop_after_the_first_sample(line):
        lines.append(line)
        if line.startswith("reference production 1/"):
            os.kill(os.getpid(), signal.SIGTERM)  # handled after the sample: the flag is set

    with pytest.raises(StopRequested):
        reference_dem.run_reference(packing, out, **args, checkpoint=ckpt, log=stop_after_the_first_sample)
    assert not out.exists() and ckpt.exists() and len(list(ckpt.parent.glob("ref.npz.*.lammps"))) == 1
    ds = reference_dem.run_reference(packing, out, **args, checkpoint=ckpt, log=lines.append)
    assert any("resumed from" in line and "after 2 of 3 samples" in line for line in lines)
    assert out.exists() and not ckpt.exists() and not list(ckpt.parent.glob("ref.npz.*.lammps"))
    np.testing.assert_array_equal(ds["time"].values, whole["time"].values)
    # the sample taken before the stop comes back from the checkpoint bit for bit
    for name in ("position", "velocity", "contact_moment"):
        np.testing.assert_array_equal(ds[name][0].values, whole[name][0].values)
    np.testing.assert_array_equal(ds["side_force"][: int(ds["side_count"][0])].values,
                                  whole["side_force"][: int(whole["side_count"][0])].values)
    assert ds.attrs["run_parts"] == 2 and whole.attrs["run_parts"] == 1
    # the second part began after 2 samples (the warm-up's and the first production sample)
    assert ds.attrs["run_part_starts"] == "0 2" and whole.attrs["run_part_starts"] == "0"
    from wallfriction.io.provenance import source_commit
    assert ds.attrs["run_part_commits"] == f"{source_commit()}, {source_commit()}"
    # the sample after it: the resumed run parts from the uninterrupted one (the restart does
    # not keep every pair contact's spring: test below), over these 0.5 time units (5000
    # steps) by 2e-3 d when this test was written and by 0.039 d on a later machine (lammps
    # 2025.7.22.4.0, Zen 5): a resume is another realisation. The bounds are set by what they must catch,
    # not by that divergence: a lost bottom-wall origin shifts the floor and its grains by
    # 0.5 V t = 0.25 d, and a lost top wall undoes its motion between these samples (from
    # -0.074 to +0.078 d, 0.15 d); 0.05 d is a fifth and a third of those
    moved = ds["position"][1].values - whole["position"][1].values
    moved[:, 0] -= 20.0 * np.round(moved[:, 0] / 20.0)
    assert 0 < np.abs(moved).max() < 0.05
    assert float(ds["top_z"][1]) == pytest.approx(float(whole["top_z"][1]), abs=0.05)


def test_what_a_lammps_restart_keeps(packing, tmp_path):
    """From one state, before and after write_restart / read_restart: the grains' positions,
    velocities and spins and the sidewall contacts (their tangential springs: the force is
    recomputed from them) are the same to the bit. The pair contacts' springs are not all
    kept (the docstring of run_reference): this test records that, so that a LAMMPS that
    keeps them shows up here."""
    a = reference_dem.Cell(packing, V=0.5, M=0.2, mu_pw=0.3)
    a.run(0.5)
    restart = tmp_path / "state.lammps"
    a.lmp.command(f"write_restart {restart}")
    a.lmp.command("run 0")  # forces from the full-step velocities, as after a restart
    before = {k: a._by_id(k) for k in ("x", "v", "omega", "f")}
    side_before = a._by_id("side", "fix")
    a.close()
    b = reference_dem.Cell(packing, V=0.5, M=0.2, mu_pw=0.3, restart=str(restart), top_z0=a.top_z0)
    for k in ("x", "v", "omega"):
        np.testing.assert_array_equal(b._by_id(k), before[k])
    touching = side_before[:, 0] > 0
    assert touching.any()
    np.testing.assert_array_equal(b._by_id("side", "fix"), side_before)
    # the lost springs: a force change beyond 1 m g (a grain's weight). Recomputing the forces
    # twice in one process, with every spring kept, changes them by 3e-5; resetting the springs
    # changed them by up to 11.5 (docs/notes/2026-12-18-second-seed.md at commit 2276497)
    grains = slice(0, a.n)
    assert np.abs(b._by_id("f")[grains] - before["f"][grains]).max() > 1.0
    b.close()


def test_openmp_threads_give_the_same_forces(packing):
    """Two OpenMP threads (gran/hooke/history/omp, nve/sphere/omp, rigid/omp) run the same model
    as one: after 20 steps from the same state, positions and forces agree to round-off. The
    threads sum each grain's pair forces in another order (relative 1e-16 per step); over 20
    steps of a dense bed that grows by far less than the 1e-9 allowed here, while a different
    model or a lost contact would change a force by order 1 (a grain's weight)."""
    a = reference_dem.Cell(packing, V=0.5, M=0.2, mu_pw=0.3)
    b = reference_dem.Cell(packing, V=0.5, M=0.2, mu_pw=0.3, threads=2)
    assert (a.threads, b.threads) == (1, 2)
    # the two-thread cell runs the OPENMP pair style (compute pair names an active style exactly),
    # so the comparison below is between two implementations, not one run twice
    b.lmp.command("compute active_pair all pair gran/hooke/history/omp")
    with pytest.raises(Exception, match="Unused pair style gran/hooke/history/omp"):
        a.lmp.command("compute active_pair all pair gran/hooke/history/omp")
    out = []
    for cell in (a, b):
        cell.run(20 * cell.dt)
        out.append({k: cell._by_id(k)[: cell.n] for k in ("x", "f")})
        cell.close()
    scale = np.abs(out[0]["f"]).max()
    assert scale > 1.0  # the bed is loaded: the comparison sees its contact forces
    np.testing.assert_allclose(out[1]["x"], out[0]["x"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(out[1]["f"], out[0]["f"], rtol=0, atol=1e-9 * scale)


def test_a_state_lammps_sheared_starts_a_project_run(packing):
    """Cell.packing: grains where LAMMPS has them and moving as they move, the bottom wall moved
    by V t along x (wrapped into the box), the top wall where it sank or rose; the project
    builds its cell from it (benchmarks/cost_vs_lammps.py's V~ = 10 state is made so)."""
    from wallfriction.simulate import CaseSpec, build_case

    cell = reference_dem.Cell(packing, V=0.5, M=0.2, mu_pw=0.3)
    cell.run(0.5)
    state, sample = cell.packing(packing), cell.sample()
    top_z = cell._by_id("x")[cell._by_id("type") == 3, 2]
    cell.close()
    np.testing.assert_array_equal(state["positions"][:, 1:], sample["position"][:, 1:])
    np.testing.assert_allclose(state["positions"][:, 0], sample["position"][:, 0] % 20.0)
    np.testing.assert_array_equal(state["velocities"], sample["velocity"])
    np.testing.assert_allclose(state["bottom_positions"][:, 0],
                               (np.asarray(packing["bottom_positions"])[:, 0] + 0.25) % 20.0, atol=1e-9)
    np.testing.assert_array_equal(state["top_positions"][:, 2], top_z)
    assert np.abs(state["angular_velocities"]).max() > 0.0  # the grains' spins are kept
    spec = CaseSpec(case="V0.5_M0.2_mu0.3", V=0.5, M=0.2, mu_pw=0.3, displacement_per_step=5e-3,
                    dt_max=5e-3, warmup_displacement=0.0, production_displacement=0.1,
                    sample_displacement=0.1)
    build_case(spec, state).step(spec.dt)
