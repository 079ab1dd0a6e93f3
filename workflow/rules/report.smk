# The report reads the results tree only (no config): its inputs are every output it shows.
# complete.json is written only by a report of a workflow that finished, so a report built
# by the onerror handler below (after a failed job) is rebuilt by the next run.
import sys

REPORT_OPTIONS = (
    f"--results {shlex.quote(RESULTS)} --out {shlex.quote(path(LAYOUT.report_dir()))} "
    f"--logs {shlex.quote(LOGS)}"
)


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
    conda:
        "../envs/sts.yaml"
    params:
        options=REPORT_OPTIONS,
    shell:
        "sts report {params.options} > {log:q} 2>&1"


def report_after_failure():
    """After a failed job (with the profile's keep-going: once every other job is done),
    the report of everything that exists, listing what failed (`sts report --partial`,
    docs/report.md "When a job fails"). Snakemake still exits non-zero."""
    report_log = log_path("report.log")
    try:
        shell(f"sts report {REPORT_OPTIONS} --partial > {shlex.quote(report_log)} 2>&1")
    except Exception:  # the report itself failed: its log says why
        print(
            f"the report of what exists failed too: see {report_log}", file=sys.stderr
        )
        return
    html = LAYOUT.report_dir() / "index.html"
    print(
        f"a job failed; report of what exists: {html} (see its 'What failed')",
        file=sys.stderr,
    )


onerror:
    report_after_failure()
