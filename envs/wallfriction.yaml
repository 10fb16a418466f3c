# Conda environment for `snakemake --sdm conda`; matches pyproject.toml's dependencies.
name: wallfriction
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
  - snakemake>=8.0
  - pygments
  - docutils
  - jinja2
  - pyyaml>=6.0
  - jsonschema>=4.0
  - pip
  - pip:
      - -e ../
