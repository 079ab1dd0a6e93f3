# What the rules share: the validated config bound to the planning and option functions of
# sts_pipeline/workflow (plan.py: which jobs run and the files they read; params.py: each
# job's options), which take the config as an argument and are tested without Snakemake.
# Every path under results_dir comes from the package's one layout (sts_pipeline/io/layout.py):
# LAYOUT.sagittal("{subject}", "{trial}") is the rule pattern of a sagittal table.
import os
import shlex
import sys
from functools import partial

from snakemake.exceptions import WorkflowError

from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.contact.settings import ContactSettings
from sts_pipeline.control import registry
from sts_pipeline.control.settings import (
    IntegratorSettings,
    OscSettings,
    QpSettings,
    SimulationSettings,
    WhatIfSettings,
)
from sts_pipeline.dynamics.settings import InvdynSettings
from sts_pipeline.guards import WORKFLOW_ENV, workflow_token
from sts_pipeline.io.layout import ResultsLayout, run_stem, summary_path
from sts_pipeline.io.settings import IngestSettings
from sts_pipeline.opensim.settings import ExportSettings, MocoSettings
from sts_pipeline.predict.settings import TemplateSettings
from sts_pipeline.signal import Lowpass
from sts_pipeline.workflow import params, plan
from sts_pipeline.workflow.params import (
    GAINS,
    contact_arg,
    ingest_files,
    input_folder,
    output_folder,
    synth_options,
)
from sts_pipeline.workflow.plan import NAME, path

# Jobs stop when this snakemake process is gone (killed alone, they were orphaned before):
# sts_pipeline/guards.py watches the process named here.
os.environ[WORKFLOW_ENV] = workflow_token()


wildcard_constraints:
    subject=NAME,
    trial=NAME,
    # the method names of sts_pipeline/control/registry.py
    approach=registry.wildcard("approach"),
    posture=registry.wildcard("posture"),
    controller=registry.wildcard("variant"),


# Names and cross-references the schema cannot check stop the workflow before any job is
# planned, each naming its config key.
PROBLEMS = plan.config_problems(config)
if PROBLEMS:
    raise WorkflowError("config error: " + "; ".join(PROBLEMS))

RESULTS = config["results_dir"]
LAYOUT = ResultsLayout(RESULTS)
PREDICT = config.get("predict", {})
OPENSIM = config["opensim"]
OPENSIM_KINDS = plan.opensim_kinds(config)
WHATIF_TABLE = LAYOUT.whatif("{subject}", "{trial}")
# Limits of the long jobs (contact, simulate, whatif, baseline, moco): passed to `sts` as
# --max-wall-s/--max-memory-gb and declared as Snakemake resources (params.job_limits).
JOB_LIMITS, JOB_MEM_MB, JOB_RUNTIME_MIN = params.job_limits(config)
REPORT_OPTIONS = params.report_options(config)


def bound(function):
    """``function`` with the config bound: Snakemake passes the rest (wildcards, input...)."""
    return partial(function, config)


# files of one job (paths, input functions, the synth cohorts' files)
log_path = bound(plan.log_path)
benchmark_path = bound(plan.benchmark_path)
raw_inputs = bound(plan.raw_inputs)
averaged_sagittal = bound(plan.averaged_sagittal)
averaged_events = bound(plan.averaged_events)
contact_input = bound(plan.contact_input)
true_model_file = bound(plan.true_model_file)
synth_outputs = bound(plan.synth_outputs)
truth_outputs = bound(plan.truth_outputs)
rise_files = bound(plan.rise_files)
validation_files = bound(plan.validation_files)
# every job of a kind (targets of rule all and the report's inputs)
all_opensim = bound(plan.all_opensim)
all_moco = bound(plan.all_moco)
all_truth = bound(plan.all_truth)
all_true_body_invdyn = bound(plan.all_true_body_invdyn)
report_inputs = bound(plan.report_inputs)
# options of one job: declared settings fields through flags(), the rest by hand
flags = bound(params.flags)
VERDICT = params.verdict(config)
LOWPASS = flags(Lowpass, "lowpass_hz")
sagittal_params = bound(params.sagittal_params)
model_params = bound(params.model_params)
controller_options = bound(params.controller_options)
controller_gains = bound(params.controller_gains)
qp_backend_option = bound(params.qp_backend_option)
rise_options = bound(params.rise_options)
predict_options = bound(params.predict_options)


def results_root(wildcards):
    return RESULTS


def report_after_failure():
    """After a failed job (with the profile's keep-going: once every other job is done),
    the report of everything that exists, listing what failed (`sts report --partial`,
    docs/report.md "When a job fails"). Snakemake still exits non-zero. Not after an
    interruption (Ctrl-C: the scheduler's set of failed jobs is empty)."""
    failed = getattr(getattr(workflow, "scheduler", None), "failed", None)
    if failed is not None and not failed:
        print(
            "the workflow stopped without a failed job: no report built",
            file=sys.stderr,
        )
        return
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
