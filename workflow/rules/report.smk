rule report:
    input:
        all_models,
        all_contacts,
        all_invdyn,
        all_simulations,
        all_baselines,
    output:
        html=report(
            f"{RESULTS}/report/index.html",
            caption="../report/report.rst",
            category="Report",
        ),
        summary=report(
            f"{RESULTS}/report/summary.csv",
            caption="../report/summary.rst",
            category="Report",
        ),
    log:
        "logs/report.log",
    conda:
        "../envs/sts.yaml"
    params:
        results=results_root,
        out=output_folder,
        config=config_file,
    shell:
        "sts report --results {params.results} --config {params.config} "
        "--out {params.out} > {log} 2>&1"
