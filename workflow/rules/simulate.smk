rule simulate:
    """Build the scene's deck and run it with LAMMPS (epd run)."""
    output:
        run_json="results/runs/{scene}/run.json",
        dump="results/runs/{scene}/dump.lammpstrj",
    params:
        scene=lambda wc: scene_arg(wc.scene),
        steps=lambda wc: f"--steps {config['steps']}" if config.get("steps") else "",
        folder="results/runs/{scene}",
    log:
        "results/logs/simulate/{scene}.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=240,
    shell:
        "rm -rf {params.folder} && {EPD} run {params.scene} -o {params.folder} {params.steps} --no-progress > {log} 2>&1"
