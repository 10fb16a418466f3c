"""The contact kinds: one table, read by every stage that loops over contacts.

A kind is a pair of a geometry and a law:

- ``gather``: which candidate pairs touch (gap below the alert distance), with their normal
  and gap, written after the previous kinds' contacts (contacts.gather);
- ``law``: a module with the kind's local Delassus block (``delassus``), its local solve
  inside a sweep (``sweep``), the velocity change of an impulse (``apply``), the relative
  velocity for the residual (``velocity``), the force it puts on a wall or plane
  (``force``) and a pass of the position projection (``project``, from its velocity and
  apply: engine/projection.py), each over a contact range [lo, hi) or one contact k, with the
  same arguments for every kind;
- ``group``: the persistent pair group (GROUPS) it reads its candidates from and stores its
  impulses into between steps (the warm start); several kinds may share one;
- ``split``: how the slab-parallel sweep divides it (contacts.partition_domains): PAIR (two
  grains: a contact inside a slab, or on an interface between two), ONE (one grain: the slab
  of that grain) or SERIAL (a body that spans the bed: swept serially after the slabs).

The contacts of a step lie in table order, kind q in [start[q], start[q + 1]) of the
ContactSet, and every stage visits the kinds in that order, so the order of the arithmetic
is the table's. A new kind is a module with its gather and its law and one entry below
(docs/engine.md, "Adding a contact kind").

The loops over the table are unrolled at compile time (numba.literal_unroll over the tuples
GATHER, SWEEP, ...): each kind's kernel is called once per contact range, never per contact.
"""

import warnings
from dataclasses import dataclass
from types import ModuleType

import numpy as np
from numba.core.errors import NumbaExperimentalFeatureWarning

from wallfriction.engine.kinds import free_wall, grain_grain, grain_plane, grain_wall, static_body, wall_plane

# literal_unroll types a tuple of kernels as first-class functions, which numba calls
# experimental; here it only picks, per contact range, which compiled kernel runs
warnings.filterwarnings("ignore", "First-class function type", NumbaExperimentalFeatureWarning)

PAIR, ONE, SERIAL = 0, 1, 2
# the persistent pair groups, in the order of the Simulation's stored impulses (P_gg, P_gw, P_gp)
GROUPS = ("gg", "gw", "gp")


@dataclass(frozen=True)
class Kind:
    name: str
    group: str
    gather: object
    law: ModuleType
    split: int


KINDS = (
    Kind("grain-grain", "gg", grain_grain.gather, grain_grain, PAIR),
    Kind("grain-plane", "gp", grain_plane.gather, static_body, ONE),
    Kind("grain-wall", "gw", grain_wall.gather_prescribed, static_body, ONE),
    Kind("grain-free-wall", "gw", grain_wall.gather_free, free_wall, SERIAL),
    Kind("grain-wall-plane", "gp", wall_plane.gather, free_wall, SERIAL),
)

N_KINDS = len(KINDS)
NAMES = tuple(k.name for k in KINDS)
GATHER = tuple(k.gather for k in KINDS)
DELASSUS = tuple(k.law.delassus for k in KINDS)
SWEEP = tuple(k.law.sweep for k in KINDS)
APPLY = tuple(k.law.apply for k in KINDS)
VELOCITY = tuple(k.law.velocity for k in KINDS)
FORCE = tuple(k.law.force for k in KINDS)
PROJECT = tuple(k.law.project for k in KINDS)
GROUP = np.array([GROUPS.index(k.group) for k in KINDS], np.int64)
SPLIT = np.array([k.split for k in KINDS], np.int64)


def index(name: str) -> int:
    """The table position of the kind called ``name``."""
    return NAMES.index(name)
