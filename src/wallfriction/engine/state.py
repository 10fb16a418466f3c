"""The solver's state as three named structures of arrays, the arguments of every solve kernel.

numba compiles a named tuple of arrays into a struct that the kernels read field by field, so a
kernel's signature says what it touches in a few names instead of thirty positional arrays
(measured: the same sweep throughput, benchmarks/solver.py; the same bits, benchmarks/
fingerprint.py). The arrays are views of the Simulation's own (contacts.ContactSet, the body
arrays), built anew for each solve: a kernel writes through them.

- ``Contacts``: the step's active contacts, in the order of the kind table (engine/kinds/):
  kind q in [``start[q]``, ``start[q + 1]``), ``n`` in all; bodies ``ci``, ``cj``;
  ``normal``, ``bias`` (gap term of the velocity law); diagonal Delassus terms ``wn``, ``wt``
  and their inverses; friction ``mu``; impulses ``P`` (global frame, written by the solve);
  the local ``frame``, full Delassus block ``W`` and its inverse ``Winv`` of the kinds that
  need them (free walls).
- ``Bodies``: what the impulses act on: grain velocities ``v``, ``w``, ``radius``, ``inv_m``,
  ``rot`` (r / I); the static bodies' velocities ``static_v`` (walls then planes); the free
  walls' ``wall_v`` and per-axis inverse masses ``wall_invm``; ``rotation`` (False when no
  contact has friction: angular velocities are then neither read nor written).
- ``Geometry``, ``Pairs``, ``Obstacles``: what the contact detection reads and writes
  (contacts.gather, contacts.partition_domains).
- ``Schedule``: how the solve iterates (engine/solver.py): ``tol``, ``max_sweeps``, ``n_dom``
  (slabs swept in parallel; 1: serial), ``momentum`` (heavy-ball beta; 0: off),
  ``active_every`` (sweeps per full sweep of the active-set schedule; 0: off) and
  ``active_scale``.
"""

from collections import namedtuple

Contacts = namedtuple("Contacts", ["start", "n", "ci", "cj", "normal", "bias", "wn", "wt", "inv_wn",
                                   "inv_wt", "mu", "P", "frame", "W", "Winv"])
Bodies = namedtuple("Bodies", ["v", "w", "radius", "inv_m", "rot", "static_v", "wall_v", "wall_invm",
                               "rotation"])
Schedule = namedtuple("Schedule", ["tol", "max_sweeps", "n_dom", "momentum", "active_every", "active_scale"])
# the active-set schedule of a sweep (engine/solver.py): which contacts changed by more than
# sqrt(thr2) in velocity when last visited (mask, uint8 per contact), whether this sweep
# visits every contact (full) or only those, and their compact list (idx, with its ranges
# bounds: nlgs.compact)
Activity = namedtuple("Activity", ["mask", "thr2", "full", "idx", "bounds"])
# what gather writes per contact and partition_domains reorders (views of a ContactSet)
Geometry = namedtuple("Geometry", ["ci", "cj", "src", "normal", "gap", "bias"])
# the persistent candidate pairs, one group per kind of partner: grain-grain (a, b), grain-wall
# sphere (grain, sphere), grain-plane (grain, plane)
Pairs = namedtuple("Pairs", ["gg_a", "gg_b", "gw_g", "gw_s", "gp_g", "gp_p"])
# what the grains meet besides each other: the walls' spheres (placed), the walls' velocities
# and freedom, the planes (and the wall each is a face of, -1: none)
Obstacles = namedtuple("Obstacles", ["ws_pos", "ws_r", "ws_wall", "wall_v", "wall_is_free", "n_walls",
                                     "pl_pt", "pl_n", "pl_v", "pl_wall"])
