"""Solver variants that lost against the engine's solvers on the shear cell (benchmarks/convergence.py).

Kept, with the engine's sweep kernels, so that the measurement can be repeated: a two-level
correction of the vertical column mode (coarse.py), an active-set conjugate-gradient
correction (active_cg.py), other contact visiting orders (ordering.py). Over-relaxation,
Anderson acceleration and momentum are engine options (SolverSettings.omega, anderson_depth,
momentum). Not used by the pipeline.
"""
