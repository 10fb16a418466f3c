"""reduce/overlaps.py: the pair search against a brute-force one, and the stored strain."""

import numpy as np
import pytest

from wallfriction.reduce.overlaps import grain_gaps, overlap_strain, stored_strain


def brute_gaps(x, r, lx):
    """Every pair by a double loop, minimum image along x only."""
    out = {}
    for a in range(len(r)):
        for b in range(a + 1, len(r)):
            d = x[a] - x[b]
            d[0] -= lx * np.round(d[0] / lx)
            out[(a, b)] = float(np.linalg.norm(d) - r[a] - r[b])
    return out


def test_the_pairs_and_gaps_are_the_brute_force_ones():
    rng = np.random.default_rng(3)
    lx = 6.0
    x = rng.uniform([-1.0, 0.0, 0.0], [7.0, 4.0, 5.0], size=(120, 3))  # some outside the period
    r = rng.uniform(0.45, 0.55, 120)
    g = grain_gaps(x, r, lx)
    ref = brute_gaps(x, r, lx)
    near = {k: v for k, v in ref.items() if v + r[k[0]] + r[k[1]] < 2 * r.max()}
    got = {(min(i, j), max(i, j)): gap for i, j, gap in zip(g["i"], g["j"], g["gap"], strict=True)}
    assert set(got) == set(near)
    assert np.allclose([got[k] for k in near], [near[k] for k in near], rtol=0, atol=1e-12)
    assert any(v < 0 for v in near.values())  # the comparison saw overlaps


def test_x_is_periodic_and_y_is_not():
    lx, r = 20.0, np.full(2, 0.5)
    across_x = np.array([[0.1, 5.0, 3.0], [lx - 0.1, 5.0, 3.0]])
    assert grain_gaps(across_x, r, lx)["gap"] == pytest.approx([-0.8])
    # grains on the two sidewalls (gap 10 d) face each other through no boundary
    across_y = np.array([[3.0, 0.1, 3.0], [3.0, 9.9, 3.0]])
    assert len(grain_gaps(across_y, r, lx)["gap"]) == 0


def test_the_stored_strain_of_one_overlap_sits_in_its_slice():
    lx, ly, delta = 20.0, 10.0, 0.01
    x = np.array([[5.0, 5.0, 3.0 - 0.5 + delta / 2], [5.0, 5.0, 3.0 + 0.5 - delta / 2], [12.0, 5.0, 9.0]])
    edges = np.arange(0.0, 12.01, 2.0)
    gaps = grain_gaps(x, np.full(3, 0.5), lx)
    s = overlap_strain(gaps, lx, ly, edges)
    # the midpoint is at z = 3, in the slice [2, 4); overlap delta along a branch of 1 - delta
    expected = np.zeros(6)
    expected[1] = delta * (1 - delta) / (lx * ly * 2.0)
    assert s["strain"] == pytest.approx(expected, rel=1e-12, abs=0)
    assert list(s["count"]) == [0, 1, 0, 0, 0, 0]
    assert s["max_overlap"] == pytest.approx(delta)
    # over the whole 12 d column: the same sum, over six slices' volume
    assert stored_strain(gaps, lx * ly * 12.0) == pytest.approx(expected[1] / 6, rel=1e-12)


def test_a_run_whose_overlaps_store_more_than_half_the_phi_target_is_flagged():
    """run_health flags a profile whose last sample stores more than 0.25 % (half phi's 0.5 %
    target), not one below it, nor one reduced before the attribute existed."""
    from wallfriction.analysis.run_health import profile_warnings

    flagged = profile_warnings({"stored_overlap_strain": 3e-3})
    assert len(flagged) == 1 and flagged[0].startswith("overlaps store 0.3 % of the bed's volume")
    assert profile_warnings({"stored_overlap_strain": 1.4e-3}) == []  # V1_M2_mu0.1's 0.14 %
    assert profile_warnings({}) == []
