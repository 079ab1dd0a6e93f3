# The report reads the results tree only (no config): its inputs are every output it shows.
rule report:
    input:
        report_inputs,
        truth=all_truth,
        true_body=all_true_body_invdyn,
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
        log_path("report.log"),
    benchmark:
        benchmark_path("report.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        results=results_root,
        out=output_folder,
        logs=LOGS,
    shell:
        "sts report --results {params.results:q} --out {params.out:q} --logs {params.logs:q} "
        "> {log:q} 2>&1"
