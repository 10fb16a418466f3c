"""Grain-plane contacts (a flat sidewall or floor), from the ``gp`` pairs: the gap is the
centre's distance to the plane less the radius, the normal the plane's. The plane's motion is
prescribed (kinds/static_body.py); it is body ``n_walls + q`` of the static table. A plane that
is a face of a wall is the wall-plane kind's (kinds/wall_plane.py).
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import add_contact


@kernel
def gather(x, v, radius, pairs, obstacles, box, step, out, k):
    """Active grain-plane contacts (gap < alert) into the Geometry ``out`` from index k;
    returns the next free index."""
    gp_g, gp_p = pairs.gp_g, pairs.gp_p
    n_walls, pl_pt, pl_n, pl_v = obstacles.n_walls, obstacles.pl_pt, obstacles.pl_n, obstacles.pl_v
    pl_wall = obstacles.pl_wall
    alert = step[0]
    for p in range(gp_g.shape[0]):
        q = gp_p[p]
        if pl_wall[q] >= 0:
            continue  # a face of a wall: kinds/wall_plane.py
        i = gp_g[p]
        nx, ny, nz = pl_n[q, 0], pl_n[q, 1], pl_n[q, 2]
        gap = (
            (x[i, 0] - pl_pt[q, 0]) * nx + (x[i, 1] - pl_pt[q, 1]) * ny + (x[i, 2] - pl_pt[q, 2]) * nz
        ) - radius[i]
        if gap < alert:
            un0 = nx * (v[i, 0] - pl_v[q, 0]) + ny * (v[i, 1] - pl_v[q, 1]) + nz * (v[i, 2] - pl_v[q, 2])
            add_contact(out, k, (i, n_walls + q, p), (nx, ny, nz), gap, un0, step)
            k += 1
    return k
