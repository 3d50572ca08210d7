# The tests' campaign: 2 x 2 points x 2 seeds of a 30-particle scene, 2 ms of current each
# (a few thousand steps; ~1-2 s of LAMMPS per run here). Not physics: a fast real pipeline.
scenes: []
campaigns:
  tiny:
    description: pipeline test campaign
    base_scene: config/scenes/tiny.yaml
    axes:
      suspension.mg_mM: [0.02, 3.5]
      domain.suspension.fraction: [0.2, 0.3]
    seeds: [1, 2]
    resources:
      run: {runtime_min: 10, mem_mb: 500}
    figure: {title: "tiny test campaign (2 ms runs)", xlog: true}
    # one point runs as a 2-task MPI run (local: the venv's mpirun; Slurm: srun --mpi=pmi2)
    mpi_points:
      - {suspension.mg_mM: 0.02, domain.suspension.fraction: 0.3}
