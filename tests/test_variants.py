"""The solver variants that lost (benchmarks/variants: two-level, active-set CG, visiting
orders) still solve the contact law, so that the losses quoted in docs/studies.md stay
reproducible. The Newton variant has its own tests (test_newton_variant.py)."""

import sys
from pathlib import Path

import numpy as np
import pytest

from wallfriction.engine import nlgs

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from convergence import _solver_args, variant_table  # noqa: E402
from test_newton_variant import _restored, sheared_step  # noqa: E402, F401  (the shared fixture)

VARIANTS = ["two_level_2d", "active_cg_10x30", "nlgs_z_up", "nlgs_symmetric", "nlgs_random"]


@pytest.mark.parametrize("name", VARIANTS)
def test_variant_solves_the_contact_law(sheared_step, name):  # noqa: F811
    """Run to Quad 1e-8 on the frozen sheared step: the impulses satisfy the Signorini-Coulomb
    law, the natural-map residual (nlgs.diagnose, relative) of the order of the tolerance;
    1e-5 leaves a factor 1000 for the conditioning of the cell, as for the Newton variant."""
    sim = _restored(sheared_step)
    cs = sim.cs
    sweeps, quad = variant_table(sim)[name](_solver_args(sim), 1e-8, 20000, np.zeros(0))
    assert quad < 1e-8 and 0 < sweeps < 20000
    res = nlgs.diagnose(cs.n_gg, cs.n_static, cs.n, cs.ci, cs.cj, cs.normal, cs.gap, cs.bias, cs.wn, cs.mu,
                        cs.impulse, sim.v, sim.w, sim.radius, sim.static_v, sim.wall_v, sim.rotation)[0]
    assert res < 1e-5
