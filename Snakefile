# sts-pipeline workflow: raw c3d -> sagittal -> subject model -> chair contact -> inverse
# dynamics -> OSC simulation (every approach and posture inverse) -> Bezier baseline -> report.
# Every rule only calls `sts <stage>`; the logic lives in the sts_pipeline package.
from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

from sts_pipeline.config_schema import config_problem

min_version("9.0")


# The default config runs the demo cohort; `--configfile other.yaml` replaces it (not merged:
# a merged config would run the demo subjects too).
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"


# The schema file's structure plus every declared option (sts_pipeline/config_schema.py);
# defaults filled in, the first problem as one line naming the config file and the key.
CONFIG_PROBLEM = config_problem(
    config,
    f"{workflow.basedir}/workflow/schemas/config.schema.yaml",  # beside this Snakefile
    [str(f) for f in workflow.overwrite_configfiles] or ["config/config.yaml"],
)
if CONFIG_PROBLEM:
    raise WorkflowError(CONFIG_PROBLEM)


include: "workflow/rules/common.smk"
include: "workflow/rules/compile.smk"
include: "workflow/rules/synth.smk"
include: "workflow/rules/ingest.smk"
include: "workflow/rules/sagittal.smk"
include: "workflow/rules/model.smk"
include: "workflow/rules/contact.smk"
include: "workflow/rules/invdyn.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/whatif.smk"
include: "workflow/rules/baseline.smk"
include: "workflow/rules/predict.smk"
include: "workflow/rules/opensim.smk"
include: "workflow/rules/report.smk"


# report/complete.json: only a report of a finished workflow has it, so after a failed job
# (the report of what exists, workflow/rules/report.smk) the next run retries that job.
rule all:
    input:
        f"{RESULTS}/report/index.html",
        path(LAYOUT.report_complete()),
        all_opensim,
        all_moco,
