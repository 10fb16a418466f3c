"""Grain-wall contacts: a grain against one sphere of a rigid bumpy wall, from the ``gw``
pairs. Two kinds read these pairs: the walls whose motion is prescribed on every axis
(:func:`gather_prescribed`, solved by kinds/static_body.py) and the walls free along some axis
(:func:`gather_free`, kinds/free_wall.py). The other body is the wall, body ``j`` of the static
table (walls come first).
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import add_contact, normal_speed, sphere_gap


@kernel
def gather_prescribed(x, v, radius, pairs, obstacles, box, step, out, k):
    """Active contacts with the spheres of prescribed walls from index k; returns the next."""
    return _gather(x, v, radius, pairs, obstacles, box, step, out, k, False)


@kernel
def gather_free(x, v, radius, pairs, obstacles, box, step, out, k):
    """Active contacts with the spheres of free walls from index k; returns the next."""
    return _gather(x, v, radius, pairs, obstacles, box, step, out, k, True)


@kernel
def _gather(x, v, radius, pairs, obstacles, box, step, out, k, free):
    gw_g, gw_s = pairs.gw_g, pairs.gw_s
    ws_pos, ws_r, ws_wall = obstacles.ws_pos, obstacles.ws_r, obstacles.ws_wall
    wall_v, wall_is_free = obstacles.wall_v, obstacles.wall_is_free
    alert = step[0]
    for p in range(gw_g.shape[0]):
        s = gw_s[p]
        wl = ws_wall[s]
        if wall_is_free[wl] != free:
            continue
        i = gw_g[p]
        gap, dist, dx, dy, dz = sphere_gap(x, i, ws_pos, s, box, radius[i], ws_r[s])
        if gap < alert:
            inv = 1.0 / dist
            nx, ny, nz = dx * inv, dy * inv, dz * inv
            un0 = normal_speed(v, i, wall_v, wl, nx, ny, nz)
            add_contact(out, k, (i, wl, p), (nx, ny, nz), gap, un0, step)
            k += 1
    return k
