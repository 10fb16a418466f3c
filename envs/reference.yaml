# Conda environment of the LAMMPS reference jobs (rule accuracy_paper_reference), for
# `snakemake --sdm conda`: the workflow's environment plus pyproject.toml's `lammps` extra
# (the PyPI wheel with its MPI library, which studies/reference_dem.py loads itself).
name: wallfriction-reference
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python>=3.11
  - numpy>=1.26
  - numba>=0.59
  - scipy>=1.11
  - xarray>=2024.1
  - netcdf4>=1.6
  - matplotlib>=3.8
  - pyyaml>=6.0
  - jsonschema>=4.0
  - pip
  - pip:
      - lammps[mpi]
