rule analyze:
    """Packing, order, clusters, state and t_c of a run's dump (epd analyze)."""
    input:
        dump="results/runs/{scene}/dump.lammpstrj",
        run_json="results/runs/{scene}/run.json",
    output:
        json="results/analysis/{scene}/analysis.json",
    params:
        folder="results/analysis/{scene}",
        epd_version=EPD_VERSION,
    log:
        "logs/analyze/{scene}.log",
    benchmark:
        "logs/benchmarks/analyze/{scene}.tsv"
    threads: 1
    resources:
        runtime=runtime_min("analyze"),
        mem_mb=mem_mb("analyze"),
        **slurm_resources(),
    shell:
        "{EPD} analyze {input.dump} --run-json {input.run_json} -o {params.folder} --overwrite > {log} 2>&1"
