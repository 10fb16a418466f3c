# Conda environment of the workflow's jobs, for `snakemake --sdm conda`: pyproject.toml's
# runtime dependencies. The package itself is not installed here: every job puts the
# workflow's own src/ first on PYTHONPATH (rules/common.smk), so the env file works from
# wherever Snakemake copies it, and the jobs run the code of the checkout they belong to.
# Snakemake itself (and its report extras) belongs to the environment that runs snakemake.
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
  - pyyaml>=6.0
  - jsonschema>=4.0
