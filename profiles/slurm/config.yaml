# Workflow profile for a SLURM cluster:
#   pip install snakemake-executor-plugin-slurm   (in the project's .venv: `pip install -e '.[dev]'`)
#   snakemake --workflow-profile profiles/slurm --configfile config/mystudy.yaml
# Every job is one `sts <stage>` call on one trial or subject, so jobs are small and many.
# Adjust the account/partition to your site (or pass --default-resources slurm_account=...).
executor: slurm
jobs: 200
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  slurm_partition: "standard"
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  simulate:
    runtime: 20
  baseline:
    runtime: 60
    mem_mb: 4000
  report:
    runtime: 30
    mem_mb: 4000
