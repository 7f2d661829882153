# Run the workflow on a SLURM cluster:  snakemake --profile profiles/slurm
# Edit the settings marked EDIT for your cluster. Requires snakemake-executor-plugin-slurm
# (in environment.txt) and a shared file system between the login node and the compute nodes.
executor: slurm
jobs: 50                      # jobs in the queue at once
latency-wait: 60              # s to wait for outputs to appear on a shared file system
retries: 1
rerun-incomplete: true
printshellcmds: true
max-checksum-file-size: 16MB  # a gather re-run byte-identical re-runs nothing after it (docs/workflow.md, Re-running one stage)

default-resources:
  slurm_account: "my_account"  # EDIT: your account (sbatch -A)
  slurm_partition: "debug"     # EDIT: your partition (sbatch -p)
  runtime: 30                  # minutes
  mem_mb: 2000
  cpus_per_task: 1

# Every rule declares its own mem_mb and runtime (measured; workflow/rules/*.smk). A fluid-force
# job takes fluid.dumps_per_chunk dumps, one at a time, and asks for fluid.job.mem_mb and
# fluid.job.seconds_per_dump per dump (config/config.yaml): set those there, or override a rule
# here, for example
# set-resources:
#   fluid_forces_chunk:
#     mem_mb: 2000

# Job status: without SLURM accounting storage `sacct` fails and Snakemake waits forever;
# squeue works everywhere. On clusters with accounting, delete these two lines to use sacct.
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 5
