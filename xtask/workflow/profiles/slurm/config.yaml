# Snakemake profile for a Slurm cluster (Snakemake >= 8 with the Slurm
# executor plugin: pip install snakemake-executor-plugin-slurm). Each shard
# is one job of `threads` cores for the minutes the Snakefile estimates;
# set the account and partition of your site.
executor: slurm
jobs: 64
latency-wait: 60
retries: 1
default-resources:
  slurm_account: "your-account"
  slurm_partition: "your-partition"
  mem_mb: 2000
  runtime: 20
set-threads:
  shard: 2
