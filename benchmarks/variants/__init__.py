"""Solver variants that lost against plain NLGS on the shear cell (benchmarks/convergence.py).

Kept, with the engine's sweep kernels, so that the measurement can be repeated: a two-level
correction of the vertical column mode. Over-relaxation and Anderson acceleration are engine
options (SolverSettings.omega, SolverSettings.anderson_depth). Not used by the pipeline.
"""
