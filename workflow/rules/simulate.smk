rule simulate:
    """Build the scene's deck and run it with LAMMPS (epd run); the scene file is an input."""
    input:
        scene_inputs,
    output:
        run_json="results/runs/{scene}/run.json",
        dump="results/runs/{scene}/dump.lammpstrj",
    params:
        scene=lambda wc: scene_arg(wc.scene),
        steps=lambda wc: f"--steps {config['steps']}" if config.get("steps") else "",
        folder="results/runs/{scene}",
        epd_version=EPD_VERSION,
    log:
        "logs/simulate/{scene}.log",
    benchmark:
        "logs/benchmarks/simulate/{scene}.tsv"
    threads: 1
    resources:
        runtime=runtime_min("run"),
        mem_mb=mem_mb("run"),
        **slurm_resources(),
    shell:
        "rm -rf {params.folder} && {EPD} run {params.scene} -o {params.folder} {params.steps} --no-progress > {log} 2>&1"
