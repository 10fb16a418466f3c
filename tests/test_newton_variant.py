"""The nonsmooth Newton variant of the convergence benchmark (benchmarks/variants/newton.py).

It is a benchmark, not the default solver, but its numbers are quoted as a measured loss, so its
Jacobian and its solution are checked here."""

import sys
from pathlib import Path

import numpy as np
import pytest

from wallfriction.engine import nlgs
from wallfriction.simulate import CaseSpec, build_case

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from convergence import _solver_args  # noqa: E402
from variants import newton  # noqa: E402


@pytest.fixture(scope="module")
def sheared_step(packing):
    """A step of the small shear cell after 20 steps of shear, prepared (contacts, warm start):
    open, sticking and sliding contacts, and contacts with the free top wall."""
    spec = CaseSpec(case="newton", V=1.0, M=0.2, mu_pw=0.3)
    sim = build_case(spec, packing)
    sim.settings.momentum = 0.0
    for _ in range(20):
        sim.step(spec.dt)
    sim.settings.slabs = 1
    sim.prepare(spec.dt)
    assert sim.cs.n > sim.cs.n_static, "the step must have contacts with the free wall"
    return sim, (sim.v.copy(), sim.w.copy(), sim.wall_v.copy(), sim.cs.impulse.copy())


def _restored(sheared_step):
    sim, snap = sheared_step
    sim.v[:], sim.w[:], sim.wall_v[:], sim.cs.impulse[:] = snap
    return sim


def _residual(sim, P, v, w, wall_v, rho):
    cs = sim.cs
    n = cs.n
    state, geo, F = np.zeros(n, np.int64), np.zeros((n, 5)), np.zeros((n, 3))
    newton.residual(cs.n_gg, cs.n_static, n, cs.ci, cs.cj, cs.normal, cs.bias, cs.mu, P, v, w, sim.radius,
                    sim.static_v, wall_v, sim.rotation, rho, state, geo, F)
    return F, state, geo


def test_jacobian_equals_finite_differences(sheared_step):
    """J x against (F(P + eps x) - F(P)) / eps, bodies moved by M^-1 H eps x, on every contact
    that keeps its state. Open and sticking rows are affine in P, so only round-off separates
    them (eps 1e-7 of the impulse scale: about 1e-9 relative); sliding rows curve with the slip direction,
    an error of about eps |x| / |xi_t| relative, under 1e-6 here: the bound 1e-5 of max |J x|
    leaves a factor 10 and fails for any wrong term (those are O(1))."""
    sim = _restored(sheared_step)
    cs = sim.cs
    n = cs.n
    Wg = np.zeros((n, 3, 3))
    newton._global_blocks(cs.n_gg, cs.n_static, n, cs.normal, cs.wn, cs.wt, cs.frame, cs.W, Wg)
    rho = np.zeros((n, 2))
    newton.scaling(n, cs.normal, Wg, rho)
    P = cs.impulse.copy()
    F0, state, geo = _residual(sim, P, sim.v, sim.w, sim.wall_v, rho)
    assert set(np.unique(state)) == {0, 1, 2}, f"need every state, got {np.bincount(state)}"
    x = np.random.default_rng(1).normal(size=(n, 3)) * np.abs(P[:n]).max()
    dv, dw, dwall = np.zeros_like(sim.v), np.zeros_like(sim.w), np.zeros_like(sim.wall_v)
    nlgs.apply_impulses(cs.n_gg, cs.n_static, n, cs.ci, cs.cj, cs.normal, x, dv, dw, sim.inv_m, sim.rot,
                        dwall, sim.wall_invm, sim.rotation)
    eps = 1e-7
    P1 = P.copy()
    P1[:n] += eps * x
    F1, state1, _ = _residual(sim, P1, sim.v + eps * dv, sim.w + eps * dw, sim.wall_v + eps * dwall, rho)
    Jx = np.zeros((n, 3))
    newton._jacobian(cs.n_gg, cs.n_static, n, cs.ci, cs.cj, cs.normal, x, sim.inv_m, sim.rot, sim.radius,
                     sim.wall_invm, sim.rotation, rho, state, geo, dv * 0, dw * 0, dwall * 0,
                     np.zeros_like(sim.static_v), Jx)
    keep = state1 == state
    assert keep.sum() >= n - 2
    err = np.abs((F1 - F0) / eps - Jx)[keep].max()
    assert err <= 1e-5 * np.abs(Jx).max()


@pytest.mark.slow
def test_newton_hybrid_solves_the_contact_law(sheared_step):
    """Run to Quad 1e-10 with a Newton step every 3 sweeps, the impulses satisfy the
    Signorini-Coulomb law: the natural-map residual (nlgs.diagnose, relative) is of the order of
    the Quad tolerance; 1e-7 leaves a factor 1000 for the conditioning of the cell. The Newton
    steps must have been accepted at least once (a line search that always refuses would leave
    plain NLGS doing all the work and the test proving nothing about them)."""
    sim = _restored(sheared_step)
    cs = sim.cs
    f0, f1, it, _ = newton.newton_step(cs.n_gg, cs.n_static, cs.n, cs.ci, cs.cj, cs.normal, cs.bias, cs.wn,
                                       cs.wt, cs.mu, cs.impulse, sim.v, sim.w, sim.radius, sim.inv_m, sim.rot,
                                       sim.static_v, sim.wall_v, sim.wall_invm, cs.frame, cs.W, sim.rotation,
                                       10, 1, 1e-3)
    assert it > 0 and f1 < f0, "the first Newton step from the warm start lowers |F|"
    sweeps, quad, steps, krylov = newton.solve_newton(*_solver_args(sim), 1e-10, 5000, np.zeros(0),
                                                      2, 3, 10, 1, 0.0)
    assert quad < 1e-10 and steps > 0 and krylov > 0
    res = nlgs.diagnose(cs.n_gg, cs.n_static, cs.n, cs.ci, cs.cj, cs.normal, cs.gap, cs.bias, cs.wn, cs.mu,
                        cs.impulse, sim.v, sim.w, sim.radius, sim.static_v, sim.wall_v, sim.rotation)[0]
    assert res < 1e-7
