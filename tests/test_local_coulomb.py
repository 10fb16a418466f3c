"""Local solvers against brute force and against the Coulomb law itself."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import naive
from wallfriction.engine.local_coulomb import (
    coulomb_diag,
    coulomb_diag_vec,
    coulomb_general,
    natural_map,
    tangent_basis,
)

finite = st.floats(-10, 10, allow_nan=False)
positive = st.floats(0.05, 10, allow_nan=False)
# zero, or a physical coefficient (subnormal ones would only test underflow of the checks)
friction = st.one_of(st.just(0.0), st.floats(1e-6, 1.5, allow_nan=False))


@settings(max_examples=60, deadline=None)
@given(finite, finite, finite, positive, positive, friction)
def test_diag_matches_brute_force_projection(qn, q1, q2, wn, wt, mu):
    """P_n = max(0, -q_n/wn) and P_t = nearest point of the disc of radius mu P_n to -q_t/wt,
    found by scanning a polar grid; the grid step (radius / 400) bounds the difference."""
    pn, p1, p2 = coulomb_diag(qn, q1, q2, 1 / wn, 1 / wt, mu)
    ref_n = max(0.0, -qn / wn)
    assert pn == ref_n or math.isclose(pn, ref_n, rel_tol=1e-14)
    ref_t = naive.project_disc(np.array([-q1 / wt, -q2 / wt]), mu * ref_n)
    assert np.allclose([p1, p2], ref_t, atol=2.0 * mu * ref_n / 400 + 1e-12)


def _random_spd(rng, scale):
    A = rng.normal(size=(3, 3))
    W = np.diag(rng.uniform(0.5, 4.0, 3)) + scale * (A @ A.T)
    return W


def _coulomb_violation(W, q, mu, P):
    """Largest violation of the inelastic Coulomb law at (P, u = q + W P), scaled."""
    u = q + W @ P
    scale = np.abs(q).max() + 1e-300
    pn, pt = P[0], P[1:]
    ut = u[1:]
    v = [max(0.0, -pn), max(0.0, np.linalg.norm(pt) - mu * pn), max(0.0, -u[0]) / scale,
         abs(pn * u[0]) / (scale * (abs(pn) + 1e-300))]
    if np.linalg.norm(pt) < mu * pn * (1 - 1e-9):
        v.append(np.linalg.norm(ut) / scale)  # sticking: no sliding
    elif pn > 0 and mu > 0 and np.linalg.norm(ut) > 1e-12 * scale:
        # sliding: u_t = -lambda P_t with lambda >= 0 (collinear, opposite)
        cos = -ut @ pt / (np.linalg.norm(ut) * np.linalg.norm(pt) + 1e-300)
        v.append(1.0 - cos)
    return max(v)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 10**6), friction, st.floats(0.0, 1.0))
def test_general_solve_satisfies_coulomb_law(seed, mu, coupling):
    """Any SPD W: the returned P satisfies the law (checked on its definition) and the
    natural map vanishes; 1e-9 is round-off of the bisection on the sliding angle."""
    rng = np.random.default_rng(seed)
    W = _random_spd(rng, coupling)
    q = rng.normal(size=3) * 3
    P = np.array(coulomb_general(W, np.linalg.inv(W), q[0], q[1], q[2], mu))
    assert _coulomb_violation(W, q, mu, P) < 1e-9
    u = q + W @ P
    r = natural_map(P[0], P[1], P[2], u[0], u[1], u[2], mu, 1.0 / W[0, 0])
    assert np.linalg.norm(r) <= 1e-8 * (np.linalg.norm(P) + np.abs(q).max())


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10**6), friction)
def test_general_solve_matches_fixed_point_reference(seed, mu):
    """Against the slow projected fixed point of tests/naive.py (unique solution for a
    nearly diagonal W, the case of a heavy free wall)."""
    rng = np.random.default_rng(seed)
    W = _random_spd(rng, 0.02)
    q = rng.normal(size=3)
    P = np.array(coulomb_general(W, np.linalg.inv(W), q[0], q[1], q[2], mu))
    ref = naive.coulomb_fixed_point(W, q, mu)
    assert np.allclose(P, ref, atol=1e-9 * (np.abs(ref).max() + 1))


@settings(max_examples=60, deadline=None)
@given(finite, finite, finite, positive, positive, friction)
def test_general_equals_closed_form_when_diagonal(qn, q1, q2, wn, wt, mu):
    W = np.diag([wn, wt, wt])
    a = np.array(coulomb_general(W, np.linalg.inv(W), qn, q1, q2, mu))
    b = np.array(coulomb_diag(qn, q1, q2, 1 / wn, 1 / wt, mu))
    assert np.allclose(a, b, rtol=1e-9, atol=1e-12 * (np.abs(b).max() + 1))


@settings(max_examples=60, deadline=None)
@given(finite, finite, finite, positive, positive, friction, st.integers(0, 10**6))
def test_vector_form_equals_frame_form(qn, q1, q2, wn, wt, mu, seed):
    """The sweep's basis-free form equals the local-frame form in any tangent basis."""
    n = np.random.default_rng(seed).normal(size=3)
    n /= np.linalg.norm(n)
    t1, t2 = tangent_basis(n)
    q = q1 * t1 + q2 * t2
    pn, px, py, pz = coulomb_diag_vec(qn, q[0], q[1], q[2], 1 / wn, 1 / wt, mu)
    ref = coulomb_diag(qn, q1, q2, 1 / wn, 1 / wt, mu)
    assert pn == ref[0]
    assert np.allclose([px, py, pz], ref[1] * t1 + ref[2] * t2, rtol=1e-12, atol=1e-14 * (abs(ref[0]) + 1))


def test_named_edge_cases():
    # separating contact: no impulse
    assert coulomb_diag(0.3, 1.0, 0.0, 1.0, 1 / 3.5, 0.5) == (0.0, 0.0, 0.0)
    # zero normal approach exactly: no impulse
    assert coulomb_diag(0.0, 1.0, 0.0, 1.0, 1 / 3.5, 0.5) == (0.0, 0.0, 0.0)
    # stick impulse exactly mu times normal: on the boundary, kept as is
    pn, p1, p2 = coulomb_diag(-1.0, -2.0, 0.0, 1.0, 0.5, 1.0)
    assert (pn, p1, p2) == (1.0, 1.0, 0.0)
    # frictionless: no tangential impulse at all
    assert coulomb_diag(-1.0, 5.0, 5.0, 1.0, 1 / 3.5, 0.0)[1:] == (0.0, 0.0)
