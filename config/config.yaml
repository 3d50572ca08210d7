# The workflow config (schema: workflow/schemas/config.schema.yaml). Campaign files in
# config/campaigns/ add to it: snakemake --profile workflow/profiles/local --configfile config/campaigns/fig4a_local.yaml
#
# Single scenes to run and analyse (shipped names, or keys of scene_files for your own YAML files).
scenes:
  - default
# Your own scene files: name -> path (relative to the working directory).
scene_files: {}
# Run only this many steps of each single scene (null: the scene's whole duration).
steps: null
# Campaigns: name -> {base_scene, set, axes, seeds, preset, ...}; see config/campaigns/*.yaml.
campaigns: {}
# Job resources. Locally they bound what runs at once (--resources); under Slurm they become
# sbatch --time/--mem. A campaign may override `run` (resources: {run: {...}}).
resources:
  run: {runtime_min: 240, mem_mb: 2000}
  analyze: {runtime_min: 30, mem_mb: 2000}
# Slurm: partition and account of every job (null: the cluster's default). How runs on several
# tasks start under Slurm is the profile's (workflow/profiles/slurm: mpi = "srun --mpi=pmi2").
slurm:
  partition: null
  account: null
