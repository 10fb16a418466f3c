# A SLURM cluster: `pip install -e ".[cluster]"`, then
#   snakemake --profile profiles/slurm
# Every rule declares `runtime` (minutes) and `mem_mb`; simulate's runtime comes from the cost
# model (`python -m wallfriction estimate` prints it per case), with a factor 2 of margin.
# A job killed at its time limit is resubmitted (retries) and resumes from its checkpoint.
executor: slurm
jobs: 32                 # at most this many jobs queued or running at once
retries: 3               # a simulate job that hits its time limit resumes when retried
latency-wait: 60         # shared file systems show outputs late
rerun-triggers: [mtime, params, input]
default-resources:
  slurm_partition: main  # your cluster's partition
  runtime: 30
  mem_mb: 1000
# The x-slab sweep has 2 slabs: 2 threads per case (1.72x at N = 10000); more gain nothing.
set-threads:
  simulate: 2
