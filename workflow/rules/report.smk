# The report reads the results tree only (no config): its inputs are every output it shows.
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
    shell:
        "sts report --results '{params.results}' --out '{params.out}' --logs logs > '{log}' 2>&1"
