# Local runs (Snakemake reads this profile by default): the two cores of a workstation.
cores: 2
