"""Solver variants that lost against plain NLGS on the shear cell (benchmarks/convergence.py).

Kept, with the engine's sweep kernels, so that the measurement can be repeated: Anderson
acceleration of the sweep map and a two-level correction of the vertical column mode.
Over-relaxation is in the engine (SolverSettings.omega). Not used by the pipeline.
"""
