"""Solver variants that lost against plain NLGS on the shear cell (benchmarks/convergence.py).

Kept, with the engine's sweep kernels, so that the measurement can be repeated: Anderson
acceleration of the sweep map, a two-level correction of the vertical column mode, and
over-relaxed sweeps. Not used by the pipeline.
"""
