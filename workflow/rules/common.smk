# Helpers shared by the rules: paths and per-subject parameters read from the validated config.
# Every path under results_dir comes from the package's one layout (sts_pipeline/io/layout.py):
# LAYOUT.sagittal("{subject}", "{trial}") is the rule pattern of a sagittal table.
import os
import re
import shlex
import sys

from snakemake.exceptions import WorkflowError

from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.control import registry
from sts_pipeline.control.settings import (
    IntegratorSettings,
    OscSettings,
    QpSettings,
    SimulationSettings,
)
from sts_pipeline.dynamics.settings import InvdynSettings
from sts_pipeline.guards import WORKFLOW_ENV, workflow_token
from sts_pipeline.io.layout import (
    OPENSIM_TRIAL_FILES,
    ResultsLayout,
    run_stem,
    summary_path,
)
from sts_pipeline.settings import config_flags
from sts_pipeline.signal import Lowpass
from sts_pipeline.stages.options import VERDICT_PREFIX
from sts_pipeline.verdict import VerdictLimits

# Jobs stop when this snakemake process is gone (killed alone, they were orphaned before):
# sts_pipeline/guards.py watches the process named here.
os.environ[WORKFLOW_ENV] = workflow_token()

# Limits of the long jobs (contact, simulate, whatif, baseline, moco): passed to `sts` as
# --max-wall-s/--max-memory-gb (the job stops with one line, sts_pipeline/guards.py) and
# declared as Snakemake resources, so a scheduler (or --resources mem_mb=...) can plan them.
JOB_LIMITS = (
    f"--max-wall-s {config['limits']['wall_s']} "
    f"--max-memory-gb {config['limits']['memory_gb']}"
)
JOB_MEM_MB = int(config["limits"]["memory_gb"] * 1024) or 1000
JOB_RUNTIME_MIN = -(-int(config["limits"]["wall_s"]) // 60) or 10080

RAW = config["raw_dir"]
RESULTS = config["results_dir"]
SIM = config["simulate"]
LAYOUT = ResultsLayout(RESULTS)
# Job logs live under results_dir: two configs in one checkout never share a log.
LOGS = os.path.join(RESULTS, "logs")


def log_path(pattern):
    """The log file of a job: ``<results_dir>/logs/<pattern>``."""
    return os.path.join(LOGS, pattern)


# Every job's wall, CPU and memory (Snakemake's benchmark TSV): benchmarks/workflow_table.py
# turns them into the per-rule table of docs/results.md. Never committed (under results_dir).
BENCHMARKS = os.path.join(RESULTS, "benchmarks")


def benchmark_path(pattern):
    """The benchmark file of a job: ``<results_dir>/benchmarks/<rule>/<wildcards>.tsv``."""
    return os.path.join(BENCHMARKS, pattern)


def path(p):
    """A layout path as the string Snakemake wants."""
    return str(p)


def flags(cls, *more, prefix="", exclude=(), **keys):
    """A rule's params: options of settings classes from their config keys, as the fields
    declare them (``sts_pipeline.settings.config_flags``: flag, config key, the default when
    the config lacks the key). ``flags(A, B)``: every field of A, then of B, with a config
    key (but ``exclude``), so a new field with a config key reaches the job by itself;
    ``flags(A, "x", "y")``: those fields of A, in that order. ``{wildcard}`` parts of a key
    come from the job's wildcards, or from ``keys``."""
    classes = [cls, *(m for m in more if isinstance(m, type))]
    names = [m for m in more if isinstance(m, str)] or None

    def params(wildcards):
        filled = {**dict(wildcards.items()), **keys}
        words = (
            config_flags(config, c, names, keys=filled, prefix=prefix, exclude=exclude)
            for c in classes
        )
        return " ".join(w for w in words if w)

    return params


# Names: letters (any script), digits, _ and -; no dot (a file extension) or space.
NAME = r"[\w\-]+"


wildcard_constraints:
    subject=NAME,
    trial=NAME,
    # the method names of sts_pipeline/control/registry.py
    approach=registry.wildcard("approach"),
    posture=registry.wildcard("posture"),
    controller=registry.wildcard("variant"),


def subject_cfg(wildcards):
    return config["subjects"][wildcards.subject]


def trial_entry(wildcards):
    """A trial of the config as a mapping: markers, and optionally forces and static."""
    entry = subject_cfg(wildcards)["trials"][wildcards.trial]
    return {"markers": entry} if isinstance(entry, str) else entry


def raw_file(wildcards):
    return os.path.join(RAW, trial_entry(wildcards)["markers"])


def static_entry(wildcards):
    """The static trial of a trial (its own, else the subject's) as a mapping: markers and
    optionally forces; empty without one."""
    static = trial_entry(wildcards).get("static") or subject_cfg(wildcards).get(
        "static"
    )
    if not static:
        return {}
    return {"markers": static} if isinstance(static, str) else static


def static_file(wildcards):
    """The static trial's marker file, or none."""
    static = static_entry(wildcards).get("markers")
    return os.path.join(RAW, static) if static else None


def raw_inputs(wildcards):
    """Every raw file one ingest job reads: markers, forces, static trial and its forces."""
    files = {"markers": raw_file(wildcards)}
    forces = trial_entry(wildcards).get("forces")
    if forces:
        files["forces"] = os.path.join(RAW, forces)
    if static_file(wildcards):
        files["static"] = static_file(wildcards)
        static_forces = static_entry(wildcards).get("forces")
        if static_forces:
            files["static_forces"] = os.path.join(RAW, static_forces)
    return files


def ingest_files(wildcards, input):
    """The --forces/--static/--static-forces options of an ingest job (paths quoted)."""
    options = ""
    if "forces" in input.keys():
        options += f" --forces {shlex.quote(str(input.forces))}"
    if "static" in input.keys():
        options += f" --static {shlex.quote(str(input.static))}"
    if "static_forces" in input.keys():
        options += f" --static-forces {shlex.quote(str(input.static_forces))}"
    return options


def simulate_run_stems(sim):
    """The run names (``{approach}_{posture}_{controller}``) of the simulate config ``sim``:
    approach x posture x controller, plus the triple pendulum and the QP variants switched
    on (``registry.workflow_runs``), each once."""
    return [run_stem(*run) for run in registry.workflow_runs(sim)]


def check_config_references(cfg):
    """Names and cross-references the schema cannot check; a ``WorkflowError`` naming the
    config key, before any job is planned."""
    problems = []
    for subject, sub in cfg["subjects"].items():
        key = f"subjects.{subject}"
        if not re.fullmatch(NAME, subject):
            problems.append(
                f"{key}: a subject name holds only letters, digits, _ and -"
            )
        for trial in sub["trials"]:
            if not re.fullmatch(NAME, trial):
                problems.append(
                    f"{key}.trials.{trial}: a trial name holds only letters, digits, _ and - "
                    "(no dot or space)"
                )
        for listed in ("average_trials", "simulate_trials"):
            unknown = [t for t in sub.get(listed) or [] if t not in sub["trials"]]
            if unknown:
                problems.append(
                    f"{key}.{listed}: unknown trial(s) {', '.join(map(str, unknown))} "
                    f"(trials: {', '.join(sub['trials'])})"
                )
    moco = cfg["opensim"]["moco"]
    runs = simulate_run_stems(cfg["simulate"])
    if moco["enabled"] and moco["window_from"] not in runs:  # as all_moco plans it
        problems.append(
            f"opensim.moco.window_from: {moco['window_from']!r} is not a configured "
            f"simulate run (runs: {', '.join(runs)})"
        )
    for i, entry in enumerate(cfg.get("synth") or []):
        if entry["subject"] not in cfg["subjects"]:
            problems.append(
                f"synth[{i}].subject: {entry['subject']!r} is not in subjects"
            )
    if problems:
        raise WorkflowError("config error: " + "; ".join(problems))


check_config_references(config)


def plate_arg(value):
    """A plate role as sts takes it: one index, a comma list (plates summed), or none."""
    if value in (None, "none"):
        return "none"
    if isinstance(value, list):
        return ",".join(str(v) for v in value)
    return str(value)


def has_chair(subject):
    return plate_arg(config["subjects"][subject].get("chair_plate", "none")) != "none"


def average_trials(subject):
    cfg = config["subjects"][subject]
    return cfg.get("average_trials") or list(cfg["trials"])


def simulate_trials(subject):
    """The subject's simulated trials: all by default, none for an empty list."""
    cfg = config["subjects"][subject]
    listed = cfg.get("simulate_trials")
    return list(cfg["trials"]) if listed is None else listed


def averaged_sagittal(wildcards):
    """The sagittal tables of the trials a subject's model and contact fit average."""
    subject = wildcards.subject
    return [path(LAYOUT.sagittal(subject, t)) for t in average_trials(subject)]


def averaged_events(wildcards):
    """The events JSON beside each averaged sagittal table (the stages read them too)."""
    subject = wildcards.subject
    return [path(LAYOUT.events(subject, t)) for t in average_trials(subject)]


def contact_input(wildcards):
    """The Gaussian contact fit of the subject, or nothing without a chair plate."""
    if has_chair(wildcards.subject):
        return path(LAYOUT.contact(wildcards.subject, "gaussian"))
    return []


def contact_arg(wildcards, input):
    return f"--contact {shlex.quote(str(input.contact))}" if input.contact else ""


def simulation_runs(subject, trial):
    """Every simulate output of one trial: approach x posture x controller, plus extras."""
    return [
        path(summary_path(LAYOUT.simulate(subject, trial, run)))
        for run in simulate_run_stems(SIM)
    ]


def all_simulations(wildcards=None):
    return [
        path
        for subject in config["subjects"]
        for trial in simulate_trials(subject)
        for path in simulation_runs(subject, trial)
    ]


def all_whatifs(wildcards=None):
    """The knee-strength sweep of every simulated trial (none without QP or strengths)."""
    if not (SIM["qp"]["enabled"] and SIM["qp"]["knee_strength_sweep"]):
        return []
    return [
        path(summary_path(LAYOUT.whatif(subject, trial)))
        for subject in config["subjects"]
        for trial in simulate_trials(subject)
    ]


def all_baselines(wildcards=None):
    if not config["baseline"]["enabled"]:
        return []
    return [
        path(summary_path(LAYOUT.baseline(subject, trial)))
        for subject in config["subjects"]
        for trial in simulate_trials(subject)
    ]


def sagittal_params(wildcards):
    cfg = subject_cfg(wildcards)
    return (
        f"--foot-length-m {cfg['foot_length_m']} --head-offset-m {cfg['head_offset_m']} "
        f"--chair-plate {plate_arg(cfg['chair_plate'])} "
        f"--feet-plate {plate_arg(cfg['feet_plate'])} --body-mass-kg {cfg['mass_kg']} "
        f"--height-m {cfg['height_m']} "
        f"--chair-height-m {cfg['chair_height_m']} "
        f"--rise {cfg['rise']} --forward-axis {cfg['forward_axis']} "
        f"--seat-off-threshold-bw {config['sagittal']['seat_off_threshold_bw']} "
        f"--kinematic-seat-off {config['sagittal']['kinematic_seat_off']} "
        f"--mass-check-pct {config['sagittal']['mass_check_pct']}"
        + (f" --marker-set '{cfg['marker_set']}'" if cfg.get("marker_set") else "")
        + (
            f" --seat-off-event {shlex.quote(cfg['seat_off_event'])}"
            if cfg.get("seat_off_event")
            else ""
        )
    )


def model_params(wildcards):
    cfg = subject_cfg(wildcards)
    return (
        f"--height-m {cfg['height_m']} --mass-kg {cfg['mass_kg']} "
        f"--foot-length-m {cfg['foot_length_m']} --chair-height-m {cfg['chair_height_m']} "
        f"--b-x-m {cfg['b_x_m']} --b-y-m {cfg['b_y_m']} "
        f"--body {cfg['body']} --sex {cfg['sex']} --arms {cfg['arms']} "
        f"--eta-seated {config['contact']['eta_seated']} --subject {shlex.quote(wildcards.subject)} "
        f"--lowpass-hz {config['kinematics']['lowpass_hz']}"
    )


def controller_options(wildcards):
    """Controller flags of the run's variant (``registry.variant_options``): e.g. the QP
    what-if weakens the knee (thesis 5.1: Schultz et al.), qplimit bounds the knee angle
    from below; the settings come from config simulate.qp."""
    return registry.variant_options(wildcards.controller, SIM["qp"])


GAINS = ("k_task_1_s2", "xi_task_1_s", "k_posture_1_s2", "xi_posture_1_s")


def controller_gains(wildcards):
    """Gains and posture target of the run's approach (config simulate.gains, thesis
    Tables 5.1 / 5.2 by default; the triple pendulum has no posture gains), the general
    pseudo-inverse only for the posture 'general' runs."""
    general = ("general_inverse",) if wildcards.posture == "general" else ()
    return flags(OscSettings, *GAINS, *general, "phi1_des_rad")(wildcards)


# The plausibility limits (config verdict:) as sts simulate / baseline options.
VERDICT = flags(VerdictLimits, *config["verdict"], prefix=VERDICT_PREFIX)


def synth_outputs(entry):
    folder = os.path.join(RAW, entry["out"])
    trials = [f"trial{i:02d}" for i in range(1, entry["trials"] + 1)]
    if entry["layout"] == "opensim":
        files = [os.path.join(folder, "static.trc")]
        exts = (".trc", ".mot", ".truth.json")
    else:
        files, exts = [], (".c3d", ".truth.json")
    files += [os.path.join(folder, name) for name in ("cohort.json", "true_model.json")]
    return files + [os.path.join(folder, f"{t}{ext}") for t in trials for ext in exts]


def truth_outputs(entry):
    """The results-tree truth of a synthetic subject (`sts truth`)."""
    subject = entry["subject"]
    trials = [f"trial{i:02d}" for i in range(1, entry["trials"] + 1)]
    return [path(LAYOUT.truth(subject))] + [
        path(LAYOUT.truth_trial(subject, t)) for t in trials
    ]


def all_truth(wildcards=None):
    """The truth of every synthetic subject that is also a configured subject."""
    return [
        f
        for entry in config.get("synth") or []
        if entry["subject"] in config["subjects"]
        for f in truth_outputs(entry)
    ]


def true_body_entries():
    """The synth entries whose subject is configured, when invdyn.true_body is on."""
    if not config["invdyn"]["true_body"]:
        return []
    return [e for e in config.get("synth") or [] if e["subject"] in config["subjects"]]


def true_model_file(wildcards):
    """A synthetic subject's true body (`sts synth` writes it beside the trials)."""
    entry = next(e for e in true_body_entries() if e["subject"] == wildcards.subject)
    return os.path.join(RAW, entry["out"], "true_model.json")


def all_true_body_invdyn(wildcards=None):
    """True-body inverse dynamics of every trial of every synthetic subject (and the JSON)."""
    files = []
    for entry in true_body_entries():
        for trial in config["subjects"][entry["subject"]]["trials"]:
            table = LAYOUT.invdyn_true_body(entry["subject"], trial)
            files += [path(table), path(summary_path(table))]
    return files


def synth_options(entry):
    """Layout and sit-back flags of an `sts synth` job."""
    options = f"--layout {entry['layout']}"
    variants = ",".join(f"{t}={v}" for t, v in (entry.get("variants") or {}).items())
    options += f" --variants {variants}" if variants else ""
    return options + (" --sit-back" if entry["sit_back"] else "")


def output_folder(wildcards, output):
    """The folder of a rule's first output (for stages that take an output directory)."""
    return os.path.dirname(output[0])


def input_folder(wildcards, input):
    """The folder of a rule's first input."""
    return os.path.dirname(input[0])


def results_root(wildcards):
    return RESULTS


def report_inputs(wildcards=None):
    """Every file the report reads (it reads the results tree, never the config): per trial
    the ingest meta, sagittal table and events, invdyn table and summary; per subject the model
    and the contact fits; every simulate, baseline and what-if table and summary."""
    files = []
    for subject, cfg in config["subjects"].items():
        files.append(LAYOUT.model(subject))
        if has_chair(subject):
            files += [
                LAYOUT.contact(subject, "gaussian"),
                LAYOUT.contact(subject, "kelvin_voigt"),
                LAYOUT.contact_mean(subject),
            ]
        for trial in cfg["trials"]:
            inv = LAYOUT.invdyn(subject, trial)
            files += [
                LAYOUT.meta(subject, trial),
                LAYOUT.sagittal(subject, trial),
                LAYOUT.events(subject, trial),
                inv,
                summary_path(inv),
            ]
    runs = [*all_simulations(), *all_baselines(), *all_whatifs(), *all_moco()]
    files += [p for run in runs for p in (run, os.path.splitext(run)[0] + ".parquet")]
    files += all_predictions()  # the prediction section (issue 20)
    files += (
        opensim_check_files()
    )  # the OpenSim section's inverse-dynamics check (issue 29)
    for f in all_predictions():
        if f.endswith(".json"):
            files.append(os.path.splitext(f)[0] + ".parquet")
        elif f.endswith("validation.csv"):
            files += [LAYOUT.validation_rises(), LAYOUT.validation_motions()]
    out = [path(f) for f in files]
    if PREDICT.get(
        "real_validation"
    ):  # another config's run (issue 31): not built here
        real = PREDICT["real_validation"]
        out += [real, os.path.splitext(real)[0] + ".csv"]
    return out


OPENSIM = config["opensim"]
OPENSIM_KINDS = [
    k
    for k in OPENSIM_TRIAL_FILES
    if k not in ("check", "check_table") or OPENSIM["check"] != "off"
]


def all_opensim(wildcards=None):
    if not OPENSIM["enabled"]:
        return []
    files = []
    for subject in config["subjects"]:
        files.append(path(LAYOUT.opensim_model(subject)))
        for trial in config["subjects"][subject]["trials"]:
            files += [
                path(LAYOUT.opensim_trial(subject, trial, k)) for k in OPENSIM_KINDS
            ]
    return files


def opensim_check_files():
    """The OpenSim inverse-dynamics check of every trial (JSON + curves), when configured."""
    if not OPENSIM["enabled"] or OPENSIM["check"] == "off":
        return []
    return [
        LAYOUT.opensim_trial(subject, trial, kind)
        for subject, cfg in config["subjects"].items()
        for trial in cfg["trials"]
        for kind in ("check", "check_table")
    ]


def all_moco(wildcards=None):
    if not OPENSIM["moco"]["enabled"]:
        return []
    return [
        path(summary_path(LAYOUT.simulate(subject, trial, "moco")))
        for subject in config["subjects"]
        for trial in simulate_trials(subject)
    ]


def qp_backend_option(wildcards):
    if registry.VARIANT[wildcards.controller].controller != "qp":
        return ""
    # the control rate comes with the variant's flags (registry.variant_options)
    return flags(QpSettings, exclude=("control_rate_hz",))(wildcards)


def whatif_strengths(wildcards):
    return " ".join(str(s) for s in SIM["qp"]["knee_strength_sweep"])


WHATIF_TABLE = LAYOUT.whatif("{subject}", "{trial}")


# ---------------------------------------------------------------- prediction (issue 20)
PREDICT = config.get("predict", {})


def predict_rises():
    """(subject, trial) of every rise the template and the validation use."""
    which = PREDICT.get("trials", "average")
    pick = {"average": average_trials, "simulate": simulate_trials}
    return [
        (s, t)
        for s, cfg in config["subjects"].items()
        for t in (pick[which](s) if which in pick else list(cfg["trials"]))
    ]


def trial_condition(subject, trial):
    """The trial's `condition` in the config (None: not given, the stages say normal)."""
    entry = config["subjects"][subject]["trials"][trial]
    return None if isinstance(entry, str) else entry.get("condition")


def rise_options(wildcards=None):
    """--rise SUBJECT TRIAL for every template rise, --condition SUBJECT TRIAL CONDITION
    where the config names one, --all-rises when predict.all_rises."""
    opts = []
    for s, t in predict_rises():
        opts.append(f"--rise {shlex.quote(s)} {shlex.quote(t)}")
        cond = trial_condition(s, t)
        if cond:
            opts.append(
                f"--condition {shlex.quote(s)} {shlex.quote(t)} {shlex.quote(cond)}"
            )
    if PREDICT.get("all_rises", False):
        opts.append("--all-rises")
    return " ".join(opts)


def rise_files(wildcards=None):
    """What sts template reads per rise (io.layout): sagittal table, events, model and the
    Gaussian contact fit where the subject has a chair plate."""
    files = []
    for s, t in predict_rises():
        files += [LAYOUT.sagittal(s, t), LAYOUT.events(s, t), LAYOUT.model(s)]
        if has_chair(s):
            files.append(LAYOUT.contact(s, "gaussian"))
    return [path(f) for f in dict.fromkeys(files)]


def validation_files(wildcards=None):
    """The rises' files plus each rise's inverse dynamics and, where it runs, its baseline."""
    files = rise_files()
    for s, t in predict_rises():
        files.append(path(LAYOUT.invdyn(s, t)))
        if config["baseline"]["enabled"] and t in simulate_trials(s):
            files.append(path(LAYOUT.baseline(s, t)))
    return files


def _mm(value):
    return f"{round(1000 * float(value))}"


def predict_scenarios():
    """Scenario name -> sts predict options (names: letters, digits, _ only)."""
    sc = PREDICT.get("scenarios", {})
    out = {"base": ""}
    for h in sc.get("chair_height_m", []):
        out[f"chair{_mm(h)}mm"] = f"--scenario-chair-height-m {h}"
    for k in sc.get("strength_scale", []):
        name = "strength_" + "_".join(f"{round(100 * float(v))}" for v in k)
        out[name] = "--strength-scale " + " ".join(str(v) for v in k)
    for m in sc.get("added_mass_kg", []):
        out[f"mass{_mm(m)}g"] = f"--added-mass-kg {m}"
    return out


def predict_options(wildcards):
    """Person, scenario and controller options of one sts predict job (the QP solved as
    the simulate runs solve it: simulate.qp.backend)."""
    p = PREDICT["people"][wildcards.person]
    controller = PREDICT.get("controller", "analytic")
    opts = [
        f"--subject {shlex.quote(wildcards.person)} --height-m {p['height_m']}",
        f"--mass-kg {p['mass_kg']} --chair-height-m {p['chair_height_m']}",
        f"--scenario {wildcards.scenario} {predict_scenarios()[wildcards.scenario]}",
        f"--controller {controller}",
    ]
    if controller == "qp":
        opts.append(f"--qp-backend {SIM['qp']['backend']}")
    if p.get("lengths_m"):
        opts.append("--lengths-m " + " ".join(str(v) for v in p["lengths_m"]))
    if p.get("strength_nm"):
        opts.append("--strength-nm " + " ".join(str(v) for v in p["strength_nm"]))
    if PREDICT.get("chair_law_from"):
        opts.append(f"--chair-law-from {shlex.quote(PREDICT['chair_law_from'])}")
    return " ".join(opts)


def all_predictions(wildcards=None):
    """Every prediction summary, and the validation table, when the config enables them."""
    if not PREDICT.get("enabled", False):
        return []
    files = [
        path(summary_path(LAYOUT.prediction(person, scenario)))
        for person in PREDICT.get("people", {})
        for scenario in predict_scenarios()
    ]
    if PREDICT.get("validate", True):
        files.append(path(LAYOUT.validation()))
    return files


# ---------------------------------------------------------------- report (issue 29)
REPORT_OPTIONS = (
    f"--results {shlex.quote(RESULTS)} --out {shlex.quote(path(LAYOUT.report_dir()))} "
    f"--logs {shlex.quote(LOGS)}"
) + (
    f" --real-validation {shlex.quote(PREDICT['real_validation'])}"
    if PREDICT.get("real_validation")
    else ""
)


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
