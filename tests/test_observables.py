"""Every variable of profiles.nc checked end to end: a simulated or constructed state goes
through the real sampling (observe.py, simulate.Records), the raw-record dataset
(simulate.records_dataset) and the reduction (reduce.profiles.reduce_case), and is compared
with an exact answer. docs/observables.md lists which test checks which variable."""

import math

import numpy as np
import pytest

import naive
from wallfriction import observe, units
from wallfriction.engine import Grains, Plane, Scene, Simulation, SolverSettings
from wallfriction.reduce.profiles import reduce_case
from wallfriction.reduce.slabs import sphere_volume_below
from wallfriction.scenes import shear_cell
from wallfriction.simulate import Records, records_dataset

H = 1e-3


def _dataset(sim, rec, **kw):
    return records_dataset(sim, rec, V=kw.get("V", 0.0), M=0.2, mu_pw=0.3, dt=sim.last_dt,
                           warmup_steps=0, sample_every=1)


# -- the per-grain contact moments --------------------------------------------------------------

def test_two_spheres_on_a_floor_carry_two_weights():
    """Two unit spheres stacked on a floor: the lower one has the floor's 2 m g at lever -d/2
    and the upper one's m g at +d/2, the upper one the lower one's m g at -d/2: the summed
    m_zz is -(1 + 0.5 + 0.5) m g d = -2 m g d (before the fix, grain j's term was missing:
    -1.5). Solved to tol 1e-10, so the forces are exact to far below 1e-8."""
    scene = Scene(Grains([[1.0, 1.0, 0.5], [1.0, 1.0, 1.5]], 0.5),
                  planes=[Plane([0, 0, 0], [0, 0, 1], 0.5, "floor")])
    sim = Simulation(scene, SolverSettings(tol=1e-10, max_sweeps=10000))
    for _ in range(5):
        sim.step(H)
    m = observe.contact_moments(sim)
    assert m[:, 2].sum() == pytest.approx(-2.0 * units.G, rel=1e-8)
    assert m[:, 2] == pytest.approx([-1.5, -0.5], rel=1e-8)
    assert np.allclose(m[:, [0, 1, 3]], 0.0, atol=1e-12)


def test_contact_moments_match_the_naive_loop(packing):
    """A sheared cell (every contact kind, friction, the free top wall): the sampling's moments
    equal the loop over contacts of tests/naive.py to round-off, and the raw records hold them."""
    sim = Simulation(shear_cell.scene_from_packing(packing, 0.5, 0.3, V=1.0, M=0.2),
                     SolverSettings(tol=1.666e-4, max_sweeps=1000))
    rec = Records()
    for _ in range(30):
        rep = sim.step(2e-3)
        rec.add_step(sim, rep)
    rec.add_sample(sim)
    c = sim.contact_arrays()
    assert c["n_gg"] > 0 and c["n_planes_end"] > c["n_gg"] and len(c["i"]) > c["n_static"]
    ref = naive.contact_moments(sim)
    scale = np.abs(ref).max()
    assert np.allclose(observe.contact_moments(sim), ref, rtol=0, atol=1e-12 * scale)
    ds = _dataset(sim, rec, V=1.0)
    assert np.allclose(ds["contact_moment"].values[0], ref, rtol=1e-6, atol=1e-6 * scale)  # float32


# -- the settled bed: sigma_zz against the weight above --------------------------------------------

@pytest.fixture(scope="module")
def rest_bed():
    """A narrow cell (6 d x 6 d, 500 grains, about 14 d tall) prepared until at rest."""
    return shear_cell.prepare_packing(500, 1, settle_time=1.0, fine_steps=10, fine_dt=2e-3, lx=6.0,
                                      ly=6.0, rest_max_time=60.0)


@pytest.mark.slow
def test_preparation_ends_at_rest(rest_bed):
    """The packing meets its stated criterion, and its own velocities say so (independently of
    what settle_to_rest reports)."""
    assert rest_bed["rest_reached"] == 1
    assert abs(rest_bed["rest_sink_rate"]) < 1e-4 and rest_bed["rest_mean_speed"] < 1e-4
    assert np.sqrt((rest_bed["velocities"] ** 2).sum(1)).mean() < 1e-4


def test_settled_bed_stress_is_the_load_above(rest_bed):
    """Held at rest (V = 0, the reference load), the force across a horizontal plane z is the
    top wall's load, plus the weight of the solid above z (caps of cut grains included), less
    what the sidewalls carry above z (their recorded contact forces), plus the momentum change
    above z over the step (small at rest, kept so that the balance is exact). Its average over
    a slice, divided by the area, is the exact sigma_zz of the slice.

    The reduction shares each grain's moment among slices by volume fraction: exact for the
    grain as a whole, not within it. The true share of a grain's moment in a slice is some
    number in [0, 1] whose mean over the grain's placement is its volume fraction p; a variable
    in [0, 1] with mean p has a variance of at most p (1 - p), and the grains' shares are
    independent, so the slice's error has a standard deviation of at most
    sigma = sqrt(sum p (1 - p) m_zz^2) / volume. We allow 3 sigma per slice, and require the mean
    relative error over the interior slices within 3 of its own sigmas (slices independent).
    Measured: 1-3 % per slice here (83 grains per slice), the mean 0.6 %."""
    lx, ly = shear_cell.box_of(rest_bed)
    sim = Simulation(shear_cell.scene_from_packing(rest_bed, 0.5, 0.3),
                     SolverSettings(tol=1.666e-4, max_sweeps=5000))
    assert sim.wall_v[shear_cell.BOTTOM_WALL, 0] == 0.0
    assert sim.wall_mass[shear_cell.TOP_WALL] == pytest.approx(0.2 * sim.mass.sum())
    h = 2e-3
    for _ in range(5):  # the first steps of a new simulation start cold
        sim.step(h)
    rec, planes = Records(), []
    for _ in range(3):
        v0 = sim.v.copy()
        rep = sim.step(h)
        rec.add_step(sim, rep)
        rec.add_sample(sim)
        side = observe.plane_contacts(sim)
        planes.append((sim.x.copy(), sim.mass * (sim.v[:, 2] - v0[:, 2]) / h,
                       float(sim.wall_force[shear_cell.TOP_WALL, 2]), side["point"][:, 2],
                       side["force"][:, 2]))
    ds = _dataset(sim, rec)
    out = reduce_case(ds, width=2.0, n_blocks=1)
    r, vol = sim.radius, 4.0 / 3.0 * np.pi * sim.radius**3

    def load(z, x, dp, top, side_z, side_fz):
        above = 1.0 - sphere_volume_below(z, x[:, 2], r) / vol
        return top + units.G * (sim.mass @ above) + side_fz[side_z > z].sum() + dp @ above

    c = observe.contact_forces(sim)
    walls = np.arange(len(c["i"])) >= c["n_planes_end"]
    z_bottom = c["point"][walls & (c["j"] == shear_cell.BOTTOM_WALL), 2].max()
    z_top = c["point"][walls & (c["j"] == shear_cell.TOP_WALL), 2].min()
    edges = out["z_bounds"].values
    interior = (edges[:, 0] > z_bottom) & (edges[:, 1] < z_top)
    assert interior.sum() >= 5
    m_zz = ds["contact_moment"].values[-1, :, 2].astype(float)
    rel, rel_sigma = [], []
    for k in np.flatnonzero(interior):
        zs = np.linspace(edges[k, 0], edges[k, 1], 401)
        exact = np.mean([np.mean([load(z, *pl) for z in zs]) for pl in planes]) / (lx * ly)
        x = planes[-1][0]
        p = (sphere_volume_below(edges[k, 1], x[:, 2], r)
             - sphere_volume_below(edges[k, 0], x[:, 2], r)) / vol
        sigma = math.sqrt(np.sum(p * (1 - p) * m_zz**2)) / (lx * ly * (edges[k, 1] - edges[k, 0]))
        got = float(out["sigma_zz"][k])
        assert abs(got - exact) < 3 * sigma, (float(out["z"][k]), got, exact, sigma)
        rel.append(got / exact - 1.0)
        rel_sigma.append(sigma / exact)
    assert abs(np.mean(rel)) < 3 * np.sqrt(np.sum(np.square(rel_sigma))) / len(rel)
    # the test has teeth: the sidewalls carry a sizeable part of the load, and the top wall's
    # load is most of what the upper slices carry
    assert -np.mean([pl[4].sum() for pl in planes]) > 0.1 * sim.mass.sum()
    # at rest the kinetic part is negligible (below 1e-6 of the contact part)
    assert np.all(np.abs(out["sigma_zz_kinetic"].values[interior]) < 1e-6 * out["sigma_zz"].values[interior])


# -- a lattice with prescribed velocities and impulses: exact answers ------------------------------

NX, NY, NZ = 20, 10, 12


def _lattice_sim():
    """Unit spheres on a simple cubic lattice of pitch 1 filling the 20 x 10 cell, touching each
    other and both sidewalls (gap 0: every neighbour pair is an active contact), no gravity."""
    ix, iy, iz = np.meshgrid(np.arange(NX), np.arange(NY), np.arange(NZ), indexing="ij")
    pos = np.column_stack([ix.ravel() + 0.5, iy.ravel() + 0.5, iz.ravel() + 0.5])
    scene = Scene(Grains(pos, 0.5), gravity=[0, 0, 0], periodic={"x": float(NX)},
                  planes=[Plane([0, 0, 0], [0, 1, 0], 0.3, "sidewall_y0"),
                          Plane([0, NY, 0], [0, -1, 0], 0.3, "sidewall_y1")])
    sim = Simulation(scene)
    return sim, (ix.ravel(), iy.ravel(), iz.ravel())


def test_lattice_kinematics_are_exact():
    """Prescribed velocities v = (a z + b + s e, s_y e, c + s_z e) with e = (-1)^(ix+iy+iz): in
    every slice of two layers (and in the sidewall rows) the signs balance, so the mean profile
    is exactly linear (gamma_dot = a), the fluctuations about it at each grain's centre are
    exactly +-s, and the answers are: T_x = s^2, T_z = s_z^2, sigma_kin = rho phi (s^2, s_y^2,
    s_z^2, s s_z), phi = pi / 6. Exact up to the float32 of the raw records (rtol 1e-5)."""
    sim, (ix, iy, iz) = _lattice_sim()
    a, b, c, s, sy, sz = 0.3, 0.1, -0.02, 0.05, 0.03, 0.04
    e = (-1.0) ** (ix + iy + iz)
    rec = Records()
    for _ in range(2):
        sim.v[:] = 0.0
        sim.step(H)  # nothing moves: no gravity, no velocity, no impulse
        z = sim.x[:, 2]
        sim.v[:] = np.column_stack([a * z + b + s * e, sy * e, c + sz * e])
        rec.add_sample(sim)
    assert len(rec.side["grain"][0]) == 2 * NX * NZ  # both sidewall rows are in contact
    out = reduce_case(_dataset(sim, rec), width=2.0, n_blocks=1, z_max=NZ)
    mid = slice(1, NZ // 2 - 1)  # np.interp holds the end slices' means flat beyond their centres
    zc = out["z"].values[mid]
    rho_phi = units.RHO * np.pi / 6
    expect = {"phi": np.pi / 6, "vx": a * zc + b, "vz": c, "vx_bulk": a * zc + b, "Tx": s**2, "Tz": sz**2,
              "gamma_dot": a, "gamma_dot_side": a, "sigma_xx_kinetic": rho_phi * s**2,
              "sigma_yy_kinetic": rho_phi * sy**2, "sigma_zz_kinetic": rho_phi * sz**2,
              "sigma_xz_kinetic": rho_phi * s * sz, "n_side_contacts": 2 * NX * 2,
              "sigma_zz_contact": 0.0}
    for name, value in expect.items():
        assert np.allclose(out[name].values[mid], value, rtol=1e-5, atol=1e-7), name
    assert np.allclose(out["phi"].values, np.pi / 6, rtol=1e-6)  # every slice, ends included


def test_lattice_column_stress_from_prescribed_impulses():
    """Each vertical contact of the lattice carries the weight of the layers above it (m g per
    grain, g = 1): grain k's moment is -(H - z_k) m g d (half the loads below and above it), so
    the slices of two layers give the hydrostatic sigma_zz = rho_b g (H - z) at their centre,
    rho_b = 1 m per d^3. Each contact along x carries a force t along z (a shear): each grain's
    two such contacts give m_xz = 2 (-t / 2) = -t, so sigma_xz_contact = rho_b t. Then p =
    sigma_zz / 3 and mu_xz = 3 t / (H - z). Exact up to the float32 of the raw records."""
    sim, _ = _lattice_sim()
    sim.step(H)
    c = sim.contact_arrays()
    n_gg = c["n_gg"]
    P = c["impulse"]
    P[:] = 0.0
    normal, i, j = c["normal"][:n_gg], c["i"][:n_gg], c["j"][:n_gg]
    vertical = np.abs(normal[:, 2]) > 0.5
    upper = np.where(normal[:, 2] > 0, i, j)  # the normal points towards grain i
    load = NZ - np.floor(sim.x[upper, 2])  # grains at and above the upper one, 1 m g each
    P[:n_gg][vertical, 2] = np.sign(normal[vertical, 2]) * load[vertical] * H
    along_x = np.abs(normal[:, 0]) > 0.5
    t = 0.2
    P[:n_gg][along_x, 2] = np.sign(normal[along_x, 0]) * t * H
    rec = Records()
    rec.add_sample(sim)
    out = reduce_case(_dataset(sim, rec), width=2.0, n_blocks=1, z_max=NZ)
    interior = slice(1, NZ // 2)  # the bottom layer has no floor below it to carry it
    assert np.allclose(out["sigma_zz"].values[interior], (NZ - out["z"].values[interior]), rtol=1e-6)
    assert np.allclose(out["sigma_xz"].values[interior], t, rtol=1e-6)
    assert np.allclose(out["p"].values[interior], (NZ - out["z"].values[interior]) / 3, rtol=1e-6)
    assert np.allclose(out["mu_xz"].values[interior], 3 * t / (NZ - out["z"].values[interior]), rtol=1e-6)


def test_wall_friction_and_force_angles_from_prescribed_wall_forces():
    """Prescribed impulses on the sidewall contacts of the lattice: normal push 1, tangential
    (x, z) force of size q at angles taken from a known list. mu_w = sum f_x / sum |f_y| of the
    force of the grains on the walls, and the PDF of the angle is the histogram of that list,
    both exact (the angles sit at bin centres, no binning error)."""
    sim, _ = _lattice_sim()
    sim.step(H)
    c = sim.contact_arrays()
    side = slice(c["n_gg"], c["n_planes_end"])
    n_side = c["n_planes_end"] - c["n_gg"]
    P = c["impulse"]
    n_angles = 36
    centres = -np.pi + (np.arange(n_angles) + 0.5) * 2 * np.pi / n_angles
    which = (np.arange(n_side) * 7) % 5  # five of the bins, in unequal shares
    theta = centres[which]
    q = 0.4
    P[side] = 0.0
    P[side, 1] = c["normal"][side, 1] * H  # pushes the grain away from its wall
    P[side, 0] = q * np.cos(theta) * H
    P[side, 2] = q * np.sin(theta) * H
    rec = Records()
    rec.add_sample(sim)
    heights = (3.0, 7.0)
    out = reduce_case(_dataset(sim, rec), width=2.0, n_blocks=1, pdf_heights=heights, pdf_width=4.0,
                      n_angles=n_angles)
    z = observe.contact_forces(sim)["point"][side, 2]
    for k in range(NZ // 2):
        inside = (z >= 2 * k) & (z < 2 * k + 2)
        # force of the grains on the wall is -P / h: f_x = -q cos(theta), |f_y| = 1
        assert out["mu_w"].values[k] == pytest.approx(-q * np.cos(theta[inside]).mean(), rel=1e-5)
    dtheta = 2 * np.pi / n_angles
    for h_idx, zc in enumerate(heights):
        inside = np.abs(z - zc) <= 2.0
        expected = np.bincount(which[inside], minlength=n_angles) / (inside.sum() * dtheta)
        assert np.allclose(out["force_angle_pdf"].values[h_idx], expected, rtol=1e-6)


# -- sidewall friction of simulated grains: sliding and rolling ----------------------------------

def _grains_on_a_sidewall(gravity, velocity, mu_pw):
    """Grains spaced 2 d apart (no grain-grain contact) resting on the sidewall y = 0 of a
    20 x 10 cell, gravity pressing them onto it."""
    xs, zs = np.meshgrid(np.arange(10) * 2.0 + 1.0, np.arange(6) * 2.0 + 1.0, indexing="ij")
    pos = np.column_stack([xs.ravel(), np.full(xs.size, 0.5), zs.ravel()])
    scene = Scene(Grains(pos, 0.5, velocities=np.tile(velocity, (len(pos), 1))), gravity=gravity,
                  periodic={"x": 20.0}, planes=[Plane([0, 0, 0], [0, 1, 0], mu_pw, "sidewall_y0"),
                                                Plane([0, 10, 0], [0, -1, 0], mu_pw, "sidewall_y1")])
    return Simulation(scene, SolverSettings(tol=1e-10, max_sweeps=1000))


@pytest.mark.parametrize("case", ["sliding", "rolling"])
def test_wall_friction_of_sliding_and_rolling_grains(case):
    """Sliding (v_x = 1 at t = 0, gravity -y): the wall force sits on the cone, mu_w = mu_pw.
    Rolling without slipping on a sidewall tilted by theta (gravity g (sin theta, -cos theta,
    0), tan theta = 0.3 < 7/2 mu_pw): friction (2/7) m g sin theta against m g cos theta,
    mu_w = (2/7) tan theta < mu_pw. Solved to tol 1e-10: exact to 1e-8."""
    mu_pw = 0.3
    if case == "sliding":
        sim, expected = _grains_on_a_sidewall([0, -1, 0], [1.0, 0, 0], mu_pw), mu_pw
    else:
        th = math.atan(0.3)
        sim = _grains_on_a_sidewall([math.sin(th), -math.cos(th), 0], [0, 0, 0], mu_pw)
        expected = 2 / 7 * math.tan(th)
    rec = Records()
    for _ in range(20):
        sim.step(H)
        rec.add_sample(sim)
    out = reduce_case(_dataset(sim, rec), width=2.0, n_blocks=4)
    assert np.allclose(out["mu_w"].values, expected, rtol=1e-8)
    assert np.allclose(out["n_side_contacts"].values, 10)  # ten grains per slice, one contact each
    # the slip at the contact point (normal +y, lever -r e_y): u_x = v_x + r w_z, zero when rolling
    slip = np.abs(sim.v[:, 0] + 0.5 * sim.w[:, 2])
    if case == "rolling":
        assert np.all(slip < 1e-8 * np.abs(sim.v[:, 0]))
    else:  # still sliding after 20 steps (it rolls only from t = 2 v0 / (7 mu g) = 0.95)
        assert np.all(slip > 0.5)


def test_bottom_slip_of_a_prescribed_velocity(packing):
    """Grains moving at (1 - s) V: the slip of those touching the bottom wall is s exactly."""
    V, s = 1.0, 0.25
    sim = Simulation(shear_cell.scene_from_packing(packing, 0.5, 0.3, V=V, M=0.2))
    sim.step(2e-3)
    sim.v[:, 0] = (1 - s) * V
    rec = Records()
    rec.add_sample(sim)
    ds = _dataset(sim, rec, V=V)
    assert float(ds["bottom_slip"][0]) == pytest.approx(s, rel=1e-12)


def test_the_sidewall_observables_count_only_grains_in_contact(packing, monkeypatch):
    """A sheared bed's contact list also holds sidewall contacts that are open (gap > 0 at the
    step's start, within the alert distance) and carry no force: their grains do not touch the
    wall. The sampling leaves exactly those out. Through the real sampling and reduction, from
    the same samples: mu_w is unchanged (they add nothing to its sums), and each slice has as
    many fewer sidewall contacts per sample as open ones were left out of it."""
    sim = Simulation(shear_cell.scene_from_packing(packing, 0.5, 0.3, V=1.0, M=0.2))

    def every_plane_contact(s):  # the sampling before 2026-12-22
        c = observe.contact_forces(s)
        sel = slice(c["n_gg"], c["n_planes_end"])
        return {"grain": c["i"][sel], "plane": c["j"][sel] - s.n_walls, "point": c["point"][sel],
                "force": -c["force"][sel], "gap": c["gap"][sel]}

    new_rec, old_rec, open_z = Records(), Records(), []
    for _ in range(4):
        for _ in range(25):
            sim.step(5e-3)
        new_rec.add_sample(sim)
        with monkeypatch.context() as m:
            m.setattr(observe, "plane_contacts", every_plane_contact)
            old_rec.add_sample(sim)
        every = every_plane_contact(sim)
        is_open = (every["gap"] > 0.0) & np.all(every["force"] == 0.0, axis=1)
        open_z.append(every["point"][is_open, 2])
        assert len(new_rec.side["grain"][-1]) == (~is_open).sum()
    open_z = np.concatenate(open_z)
    assert len(open_z) > 0  # the list holds open sidewall contacts: the test has something to leave out
    new = reduce_case(_dataset(sim, new_rec, V=1.0), width=1.0, n_blocks=1)
    was = reduce_case(_dataset(sim, old_rec, V=1.0), width=1.0, n_blocks=1)
    np.testing.assert_allclose(new["mu_w"].values, was["mu_w"].values, rtol=1e-12)
    left_out = np.array([((open_z >= lo) & (open_z < hi)).sum() for lo, hi in new["z_bounds"].values]) / 4
    np.testing.assert_allclose(new["n_side_contacts"].values,
                               was["n_side_contacts"].values - left_out, atol=1e-12)
