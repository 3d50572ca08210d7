# Slurm profile (snakemake-executor-plugin-slurm): every run, analysis and scene job is a batch job.
#   snakemake --profile workflow/profiles/slurm --configfile config/campaigns/<c>.yaml
# Runtime, memory, partition and account come from the workflow config (config/config.yaml
# `resources`, `slurm`; a campaign may override its run resources); tasks per run from the campaign
# (`tasks`, `mpi_points`). Runs on several tasks are MPI jobs as the plugin documents them: the
# rule declares `tasks` and an `mpi` resource and starts `{resources.mpi} -n {resources.tasks} epd run`;
# here mpi = srun with the PMI-2 plugin, which the venv's mpich (the lammps[mpi] wheel) speaks.
# Without Slurm accounting (sacct), add `--slurm-status-command squeue` (needs MinJobAge >= 120 s).
executor: slurm
jobs: 50
keep-going: true
rerun-incomplete: true
show-failed-logs: true
latency-wait: 30
local-cores: 1
# local rules' run: jobs in a thread of this process, not a fresh snakemake process apiece (see the local profile)
force-use-threads: true
set-resources:
  campaign_run_mpi:
    mpi: "srun --mpi=pmi2"
