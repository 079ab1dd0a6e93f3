# The report reads the results tree only (no config): its inputs are every output it shows.
# complete.json is written only by a report of a workflow that finished, so a report built
# by the onerror handler below (after a failed job) is rebuilt by the next run.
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
        complete=path(LAYOUT.report_complete()),
    log:
        log_path("report.log"),
    benchmark:
        benchmark_path("report.tsv")
    conda:
        "../envs/sts.yaml"
    params:
        options=REPORT_OPTIONS,
    shell:
        "sts report {params.options} > {log:q} 2>&1"


onerror:
    report_after_failure()
