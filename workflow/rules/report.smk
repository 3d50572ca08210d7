# The reproduction report (issue 13): real runs of the report's campaigns -> docs/reproduction.md.
#   .venv/bin/snakemake report --profile workflow/profiles/local --configfile config/report.yaml   (= make report)
# The report's campaigns are ordinary campaigns (results/campaigns/<c>/..., content-hashed points reused
# across invocations); these rules add, per run, a small summary JSON (<data>/runs/<c>/<point>/<run>.json),
# a copy of each campaign's manifest (<data>/campaigns/<c>.json), and the page with its figures and
# numbers.json (<data> = docs/reproduction/data for output docs/reproduction.md). Logic: epd.report.

if "report" in config:
    import glob

    from epd.report.build import check_config as _check_report_config
    from epd.report.build import report_campaigns as _report_campaigns

    REPORT = config["report"]
    try:  # before any run: a bad section would otherwise fail only when the page is built, after them
        _check_report_config(REPORT)
    except InputError as exc:
        raise WorkflowError(f"config: {exc}") from None
    REPORT_MD = REPORT.get("output", "docs/reproduction.md")
    REPORT_DIR = os.path.splitext(REPORT_MD)[0]
    REPORT_DATA = f"{REPORT_DIR}/data"
    REPORT_FIGURES = f"{REPORT_DIR}/figures"
    REPORT_CAMPAIGNS = _report_campaigns(REPORT)
    for _c in REPORT_CAMPAIGNS:
        if _c not in CAMPAIGNS:
            raise WorkflowError(f"config: report: campaign {_c!r} is used by a section but not defined in campaigns")

    # a kept summary whose run's scene is not what its point resolves to now (a preset's values or a default
    # changed) moves aside, so that its run is made again instead of silently standing for the new setting
    from epd.report.summary import supersede_stale_summaries as _supersede_stale_summaries

    # (workflow.dryrun is not known while the Snakefile is read: the command line says it)
    _dry = any(a in ("-n", "--dry-run", "--dryrun", "--just-print") or (a[:1] == "-" and a[1:2] != "-" and "n" in a[1:])
               for a in sys.argv[1:])
    for _line in _supersede_stale_summaries({c: CAMPAIGNS[c] for c in REPORT_CAMPAIGNS}, REPORT_DATA, dry_run=_dry):
        print(_line, file=sys.stderr)

    def _report_path(p):
        """A report input path: relative to the working directory, else to the repository (Snakefile's folder)."""
        return p if os.path.isabs(p) or os.path.exists(p) else os.path.join(workflow.basedir, p)

    def report_summaries():
        return [f"{REPORT_DATA}/runs/{c}/{r.point.id}/{r.key}.json" for c in REPORT_CAMPAIGNS for r in CAMPAIGNS[c].runs]

    localrules:
        report_summary,
        report_manifest,
        report,

    rule report_summary:
        """The summary of one run (identity, run.json and analysis.json values, the jobs' benchmarks)."""
        input:
            run="results/campaigns/{campaign}/runs/{point}/{run}",
            analysis="results/campaigns/{campaign}/analysis/{point}/{run}/analysis.json",
        output:
            f"{REPORT_DATA}/runs/{{campaign}}/{{point}}/{{run}}.json",
        params:
            label=lambda wc: CAMPAIGNS[wc.campaign].point(wc.point).label,
            # written by snakemake when the run and analyze jobs ended (absent for runs made elsewhere)
            bench_run=lambda wc: f"logs/benchmarks/campaigns/{wc.campaign}/run/{wc.point}_{wc.run}.tsv",
            bench_analyze=lambda wc: f"logs/benchmarks/campaigns/{wc.campaign}/analyze/{wc.point}_{wc.run}.tsv",
        run:
            from epd.report.summary import write_summary_job

            write_summary_job(input.run, input.analysis, output[0], wildcards.campaign, wildcards.point,
                              wildcards.run, params.label, params.bench_run, params.bench_analyze)

    rule report_manifest:
        """A copy of a campaign's manifest (points, labels, axes, seeds) beside the summaries."""
        input:
            "results/campaigns/{campaign}/manifest.json",
        output:
            f"{REPORT_DATA}/campaigns/{{campaign}}.json",
        shell:
            "cp {input} {output}"

    rule report:
        """docs/reproduction.md, its figures and numbers.json, from the summaries (and the runs' dumps for figures)."""
        input:
            summaries=report_summaries(),
            manifests=[f"{REPORT_DATA}/campaigns/{c}.json" for c in REPORT_CAMPAIGNS],
            paper=_report_path(REPORT["paper_numbers"]),
            # the generator and the page skeleton: a changed one rebuilds the page (not the runs)
            generator=sorted(glob.glob(os.path.join(os.path.dirname(epd.__file__), "report", "*.py")))
            + [os.path.join(os.path.dirname(epd.__file__), "report", "templates", "reproduction.md")],
        output:
            md=REPORT_MD,
            numbers=f"{REPORT_DATA}/numbers.json",
            figures=directory(REPORT_FIGURES),
        params:
            report=REPORT,
            epd_version=EPD_VERSION,
        log:
            "logs/report/report.log",
        benchmark:
            "logs/benchmarks/report/report.tsv"
        run:
            from epd.report.build import build_job

            build_job(params.report, REPORT_DATA, output.md, output.figures, workflow.basedir, input.paper,
                      input.summaries, input.manifests, log[0])
