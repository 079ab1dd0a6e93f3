# The report reads the results tree only (no config): its inputs are every output it shows.
rule report:
    input:
        report_inputs,
    output:
        html=report(
            path(LAYOUT.report_dir() / "index.html"),
            caption="../report/report.rst",
            category="Report",
        ),
        summary=report(
            path(LAYOUT.report_dir() / "summary.csv"),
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
