# Campaigns: point scenes -> runs -> analyses -> one table and one phase diagram per campaign.
#   results/campaigns/<c>/scenes/<point>/seed<s>.yaml      the run's scene (content-hashed point id)
#   results/campaigns/<c>/runs/<point>/seed<s>_np<n>/       the run folder (appears when it completed)
#   results/campaigns/<c>/analysis/<point>/seed<s>_np<n>/   epd analyze output
#   results/campaigns/<c>/table.csv, phase_diagram.png      one row per run; the Fig. 4 style diagram
#   logs/campaigns/<c>/<rule>/..., logs/benchmarks/campaigns/<c>/<rule>/...
# The logic lives in epd.campaign; these rules only declare files and call it.

localrules:
    campaign_scene,
    campaign_manifest,
    campaign_table,
    campaign_figure,


rule campaign_scene:
    """The scene of one run: the base scene with the point's axis values, the preset and the seed."""
    output:
        scene="results/campaigns/{campaign}/scenes/{point}/seed{seed}.yaml",
    params:
        scene=lambda wc: CAMPAIGNS[wc.campaign].point(wc.point).run_scene(int(wc.seed)),
        base_dir=lambda wc: str(CAMPAIGNS[wc.campaign].base_path.parent),
        comments=lambda wc: [f"campaign {wc.campaign}, point {wc.point}, seed {wc.seed}",
                             f"base scene {CAMPAIGNS[wc.campaign].base_path}"]
        + [f"axis {k} = {v}" for k, v in sorted(CAMPAIGNS[wc.campaign].point(wc.point).axes.items())],
    log:
        "logs/campaigns/{campaign}/scene/{point}_seed{seed}.log",
    # one above its run's: a long run's scene is written before shorter runs take the cores
    priority: lambda wc: CAMPAIGNS[wc.campaign].run_priority(wc.point) + 1
    run:
        from epd.campaign.spec import write_scene_job

        write_scene_job(params.scene, output.scene, log[0], params.base_dir, params.comments)


rule campaign_run:
    """One run on one task (epd run into <folder>.partial, moved into place when it completed)."""
    input:
        scene="results/campaigns/{campaign}/scenes/{point}/seed{seed}.yaml",
    output:
        run=directory("results/campaigns/{campaign}/runs/{point}/seed{seed}_np1"),
    params:
        steps=campaign_steps,
        epd_version=EPD_VERSION,
    log:
        "logs/campaigns/{campaign}/run/{point}_seed{seed}_np1.log",
    # longest first (estimated atom-steps per task): the short runs fill in around the long ones
    priority: lambda wc: CAMPAIGNS[wc.campaign].run_priority(wc.point)
    benchmark:
        "logs/benchmarks/campaigns/{campaign}/run/{point}_seed{seed}_np1.tsv"
    threads: 1
    resources:
        runtime=runtime_min("run"),
        mem_mb=mem_mb("run"),
        **slurm_resources(),
    shell:
        "rm -rf {output.run}.partial && "
        "( {EPD} run {input.scene} -o {output.run}.partial {params.steps} --no-progress > {log} 2>&1 "
        "|| ( echo 'epd campaign {wildcards.campaign}: run {wildcards.point} seed {wildcards.seed} FAILED: "
        "scene {input.scene}, log {log}' >&2; exit 1 ) ) && "
        "{CAMPAIGN_PY} finish {output.run}.partial {output.run} >> {log} 2>&1"


rule campaign_run_mpi:
    """One run on n MPI tasks: {resources.mpi} -n {resources.tasks} epd run (srun under the slurm profile)."""
    input:
        scene="results/campaigns/{campaign}/scenes/{point}/seed{seed}.yaml",
    output:
        run=directory("results/campaigns/{campaign}/runs/{point}/seed{seed}_np{np}"),
    wildcard_constraints:
        np="[2-9]|[1-9][0-9]+",
    params:
        steps=campaign_steps,
        epd_version=EPD_VERSION,
    log:
        "logs/campaigns/{campaign}/run/{point}_seed{seed}_np{np}.log",
    # longest first (estimated atom-steps per task): the short runs fill in around the long ones
    priority: lambda wc: CAMPAIGNS[wc.campaign].run_priority(wc.point)
    benchmark:
        "logs/benchmarks/campaigns/{campaign}/run/{point}_seed{seed}_np{np}.tsv"
    # locally the n ranks occupy n cores; under Slurm the job gets n tasks of one CPU each
    threads: lambda wc: int(wc.np)
    resources:
        runtime=runtime_min("run"),
        mem_mb=mem_mb("run"),
        **slurm_resources(),
        tasks=lambda wc: int(wc.np),
        cpus_per_task=1,
        mpi=LOCAL_MPI,
    shell:
        "rm -rf {output.run}.partial && "
        "( {resources.mpi} -n {resources.tasks} {EPD} run {input.scene} -o {output.run}.partial {params.steps} "
        "--no-progress > {log} 2>&1 || ( echo 'epd campaign {wildcards.campaign}: run {wildcards.point} seed {wildcards.seed} FAILED: "
        "scene {input.scene}, log {log}' >&2; exit 1 ) ) && "
        "{CAMPAIGN_PY} finish {output.run}.partial {output.run} >> {log} 2>&1"


rule campaign_analyze:
    """Packing, order, state and t_c of one run (epd analyze)."""
    input:
        run="results/campaigns/{campaign}/runs/{point}/{run}",
    output:
        json="results/campaigns/{campaign}/analysis/{point}/{run}/analysis.json",
    params:
        folder=subpath(output.json, parent=True),
        epd_version=EPD_VERSION,
    log:
        "logs/campaigns/{campaign}/analyze/{point}_{run}.log",
    benchmark:
        "logs/benchmarks/campaigns/{campaign}/analyze/{point}_{run}.tsv"
    threads: 1
    resources:
        runtime=runtime_min("analyze"),
        mem_mb=mem_mb("analyze"),
        **slurm_resources(),
    shell:
        "{EPD} analyze {input.run}/dump.lammpstrj --run-json {input.run}/run.json -o {params.folder} --overwrite > {log} 2>&1"


rule campaign_manifest:
    """The campaign's points (ids, axis values, tasks) and seeds, for the table and the figure."""
    output:
        "results/campaigns/{campaign}/manifest.json",
    params:
        manifest=lambda wc: CAMPAIGNS[wc.campaign].manifest(),
    log:
        "logs/campaigns/{campaign}/manifest.log",
    run:
        from epd.campaign.spec import write_json_job

        write_json_job(params.manifest, output[0], log[0])


rule campaign_table:
    """One row per run: axes, seed, ranks, state, t_c, packing density, psi6, deposit count, wall time."""
    input:
        manifest="results/campaigns/{campaign}/manifest.json",
        runs=lambda wc: campaign_runs(wc.campaign),
        analyses=lambda wc: campaign_analyses(wc.campaign),
    output:
        table=report("results/campaigns/{campaign}/table.csv", category="{campaign}",
                     caption="../report/table.rst"),
    log:
        "logs/campaigns/{campaign}/table.log",
    shell:
        "{CAMPAIGN_PY} table {input.manifest} -o {output.table} > {log} 2>&1"


rule campaign_figure:
    """The phase diagram in the style of the paper's Fig. 4, drawn from the table."""
    input:
        table="results/campaigns/{campaign}/table.csv",
        manifest="results/campaigns/{campaign}/manifest.json",
    output:
        png=report("results/campaigns/{campaign}/phase_diagram.png", category="{campaign}",
                   caption="../report/phase_diagram.rst"),
    log:
        "logs/campaigns/{campaign}/figure.log",
    shell:
        "{CAMPAIGN_PY} figure {input.table} {input.manifest} -o {output.png} > {log} 2>&1"
