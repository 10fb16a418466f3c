"""Reduced units of the whole project: mean diameter d = 1, gravity g = 1, and a grain
density such that a sphere of diameter 1 has mass 1 (so the force unit is m g)."""

import math

D = 1.0
G = 1.0
RHO = 6.0 / math.pi  # mass of a sphere of diameter 1 is rho * pi / 6 = 1
