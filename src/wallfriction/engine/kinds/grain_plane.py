"""Grain-plane contacts (a flat sidewall or floor), from the ``gp`` pairs: the gap is the
centre's distance to the plane less the radius, the normal the plane's. The plane's motion is
prescribed (kinds/static_body.py); it is body ``n_walls + q`` of the static table. A plane that
is a face of a wall is the wall-plane kind's (kinds/wall_plane.py).
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import add_contact, normal_speed, plane_gap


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
        gap, nx, ny, nz = plane_gap(x, radius, i, pl_pt, pl_n, q)
        if gap < alert:
            un0 = normal_speed(v, i, pl_v, q, nx, ny, nz)
            add_contact(out, k, (i, n_walls + q, p), (nx, ny, nz), gap, un0, step)
            k += 1
    return k
