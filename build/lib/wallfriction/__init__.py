"""wallfriction: non-smooth contact dynamics of wall-bounded dense granular flows.

The engine (:mod:`wallfriction.engine`) is a Moreau-Jean / nonlinear Gauss-Seidel contact
dynamics code for frictional rigid spheres, written as numba kernels over flat arrays.
"""

__version__ = "0.1.0"
