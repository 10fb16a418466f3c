import numpy as np
import pytest

import naive
from wallfriction.engine import cells


@pytest.mark.parametrize("box", [(6.0, 0.0, 0.0), (6.0, 4.5, 0.0), (0.0, 0.0, 0.0), (5.0, 5.0, 5.0)])
def test_pairs_match_brute_force(box):
    """Cell-list candidates equal the all-pairs search, periodic images and walls included
    (a 4.5-long axis has fewer than 3 cells: offsets must be deduplicated)."""
    rng = np.random.default_rng(1)
    box = np.array(box)
    n_grains, n_wall = 120, 30
    extent = np.where(box > 0, box, 5.0)
    pos = rng.uniform(0, 1, (n_grains + n_wall, 3)) * extent
    radius = rng.uniform(0.4, 0.55, n_grains + n_wall)
    a, b = cells.build_pairs(pos, radius, n_grains, box, 0.3)
    got = set(zip(a.tolist(), b.tolist(), strict=True))
    assert len(got) == len(a), "duplicate pairs"
    assert got == naive.pairs(pos, radius, n_grains, box, 0.3)


def test_plane_pairs_match_brute_force():
    rng = np.random.default_rng(2)
    pos = rng.uniform(0, 4, (200, 3))
    radius = np.full(200, 0.5)
    points = np.array([[0, 0, 0.0], [0, 4.0, 0]])
    normals = np.array([[0, 0, 1.0], [0, -1.0, 0]])
    g, p = cells.build_plane_pairs(pos, radius, points, normals, 0.2)
    got = set(zip(g.tolist(), p.tolist(), strict=True))
    want = {(i, k) for i in range(200) for k in range(2)
            if (pos[i] - points[k]) @ normals[k] - radius[i] < 0.2}
    assert got == want


def test_max_displacement_uses_minimum_image():
    box = np.array([10.0, 0.0, 0.0])
    ref = np.array([[9.9, 0.0, 0.0]])
    pos = np.array([[0.1, 0.0, 0.0]])  # moved 0.2 across the boundary
    assert cells.max_displacement(pos, ref, box) == pytest.approx(0.2)
