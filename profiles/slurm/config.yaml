# SLURM via snakemake-executor-plugin-slurm: same DAG, resources per rule here only.
executor: slurm
jobs: 100
rerun-incomplete: true
retries: 1
default-resources:
  slurm_partition: ""
  runtime: 60
  mem_mb: 4000
  cpus_per_task: 1
set-resources:
  pretrain_expert:
    runtime: 1440
    mem_mb: 16000
set-threads:
  pretrain_expert: 2
