"""Which jobs the workflow runs and which files each reads, from the validated config.

Every function takes the config (and, for a rule's input function, the job's wildcards)
and returns paths as strings, laid out by ``io.layout.ResultsLayout``; none reads a
Snakemake global (``workflow/rules/common.smk`` binds the config).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from typing import Any

from sts_pipeline.control import registry
from sts_pipeline.io.layout import OPENSIM_TRIAL_FILES, ResultsLayout, run_stem, summary_path

#: a subject, trial, person or scenario name: letters (any script), digits, _ and -; no dot
#: (a file extension) or space
NAME = r"[\w\-]+"


def layout(config: Mapping) -> ResultsLayout:
    return ResultsLayout(config["results_dir"])


def logs_dir(config: Mapping) -> str:
    """The job logs' folder, under results_dir: two configs in one checkout never share a log."""
    return os.path.join(config["results_dir"], "logs")


def log_path(config: Mapping, pattern: str) -> str:
    """The log file of a job: ``<results_dir>/logs/<pattern>``."""
    return os.path.join(logs_dir(config), pattern)


def benchmark_path(config: Mapping, pattern: str) -> str:
    """The benchmark file of a job: ``<results_dir>/benchmarks/<rule>/<wildcards>.tsv``
    (Snakemake's TSV of wall, CPU and memory: benchmarks/workflow_table.py turns them into
    the per-rule table of docs/results.md; never committed)."""
    return os.path.join(config["results_dir"], "benchmarks", pattern)


def path(p: Any) -> str:
    """A layout path as the string Snakemake wants."""
    return str(p)


# ---------------------------------------------------------------- trials of a subject
def trial_entry(config: Mapping, subject: str, trial: str) -> dict:
    """A trial of the config as a mapping: markers, and optionally forces and static."""
    entry = config["subjects"][subject]["trials"][trial]
    return {"markers": entry} if isinstance(entry, str) else entry


def static_entry(config: Mapping, subject: str, trial: str) -> dict:
    """The static trial of a trial (its own, else the subject's) as a mapping: markers and
    optionally forces; empty without one."""
    static = trial_entry(config, subject, trial).get("static") or config["subjects"][subject].get(
        "static"
    )
    if not static:
        return {}
    return {"markers": static} if isinstance(static, str) else static


def raw_inputs(config: Mapping, wildcards) -> dict[str, str]:
    """Every raw file one ingest job reads: markers, forces, static trial and its forces."""
    raw = config["raw_dir"]
    entry = trial_entry(config, wildcards.subject, wildcards.trial)
    static = static_entry(config, wildcards.subject, wildcards.trial)
    files = {"markers": os.path.join(raw, entry["markers"])}
    if entry.get("forces"):
        files["forces"] = os.path.join(raw, entry["forces"])
    if static.get("markers"):
        files["static"] = os.path.join(raw, static["markers"])
        if static.get("forces"):
            files["static_forces"] = os.path.join(raw, static["forces"])
    return files


def plate_arg(value: Any) -> str:
    """A plate role as sts takes it: one index, a comma list (plates summed), or none."""
    if value in (None, "none"):
        return "none"
    if isinstance(value, list):
        return ",".join(str(v) for v in value)
    return str(value)


def has_chair(config: Mapping, subject: str) -> bool:
    return plate_arg(config["subjects"][subject].get("chair_plate", "none")) != "none"


def average_trials(config: Mapping, subject: str) -> list[str]:
    """The trials a subject's model and contact fit average: all by default."""
    cfg = config["subjects"][subject]
    return cfg.get("average_trials") or list(cfg["trials"])


def simulate_trials(config: Mapping, subject: str) -> list[str]:
    """The subject's simulated trials: all by default, none for an empty list."""
    cfg = config["subjects"][subject]
    listed = cfg.get("simulate_trials")
    return list(cfg["trials"]) if listed is None else listed


def trial_condition(config: Mapping, subject: str, trial: str) -> str | None:
    """The trial's `condition` in the config (None: not given, the stages say normal)."""
    entry = config["subjects"][subject]["trials"][trial]
    return None if isinstance(entry, str) else entry.get("condition")


def simulate_run_stems(sim: Mapping) -> list[str]:
    """The run names (``{approach}_{posture}_{controller}``) of the simulate config ``sim``:
    approach x posture x controller, plus the triple pendulum and the QP variants switched
    on (``registry.workflow_runs``), each once."""
    return [run_stem(*run) for run in registry.workflow_runs(sim)]


def config_problems(config: Mapping) -> list[str]:
    """Names and cross-references the schema cannot check, each naming its config key."""
    problems = []
    for subject, sub in config["subjects"].items():
        key = f"subjects.{subject}"
        if not re.fullmatch(NAME, subject):
            problems.append(f"{key}: a subject name holds only letters, digits, _ and -")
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
    moco = config["opensim"]["moco"]
    runs = simulate_run_stems(config["simulate"])
    if moco["enabled"] and moco["window_from"] not in runs:  # as all_moco plans it
        problems.append(
            f"opensim.moco.window_from: {moco['window_from']!r} is not a configured "
            f"simulate run (runs: {', '.join(runs)})"
        )
    for i, entry in enumerate(config.get("synth") or []):
        if entry["subject"] not in config["subjects"]:
            problems.append(f"synth[{i}].subject: {entry['subject']!r} is not in subjects")
    return problems


# ---------------------------------------------------------------- inputs of one job
def averaged_sagittal(config: Mapping, wildcards) -> list[str]:
    """The sagittal tables of the trials a subject's model and contact fit average."""
    s = wildcards.subject
    return [path(layout(config).sagittal(s, t)) for t in average_trials(config, s)]


def averaged_events(config: Mapping, wildcards) -> list[str]:
    """The events JSON beside each averaged sagittal table (the stages read them too)."""
    s = wildcards.subject
    return [path(layout(config).events(s, t)) for t in average_trials(config, s)]


def contact_input(config: Mapping, wildcards) -> str | list:
    """The Gaussian contact fit of the subject, or nothing without a chair plate."""
    if has_chair(config, wildcards.subject):
        return path(layout(config).contact(wildcards.subject, "gaussian"))
    return []


def true_body_entries(config: Mapping) -> list[Mapping]:
    """The synth entries whose subject is configured, when invdyn.true_body is on."""
    if not config["invdyn"]["true_body"]:
        return []
    return [e for e in config.get("synth") or [] if e["subject"] in config["subjects"]]


def true_model_file(config: Mapping, wildcards) -> str:
    """A synthetic subject's true body (`sts synth` writes it beside the trials)."""
    entry = next(e for e in true_body_entries(config) if e["subject"] == wildcards.subject)
    return os.path.join(config["raw_dir"], entry["out"], "true_model.json")


def synth_outputs(config: Mapping, entry: Mapping) -> list[str]:
    """The raw files `sts synth` writes for one synth entry."""
    folder = os.path.join(config["raw_dir"], entry["out"])
    trials = [f"trial{i:02d}" for i in range(1, entry["trials"] + 1)]
    if entry["layout"] == "opensim":
        files = [os.path.join(folder, "static.trc")]
        exts = (".trc", ".mot", ".truth.json")
    else:
        files, exts = [], (".c3d", ".truth.json")
    files += [os.path.join(folder, name) for name in ("cohort.json", "true_model.json")]
    return files + [os.path.join(folder, f"{t}{ext}") for t in trials for ext in exts]


def truth_outputs(config: Mapping, entry: Mapping) -> list[str]:
    """The results-tree truth of a synthetic subject (`sts truth`)."""
    subject, out = entry["subject"], layout(config)
    trials = [f"trial{i:02d}" for i in range(1, entry["trials"] + 1)]
    return [path(out.truth(subject))] + [path(out.truth_trial(subject, t)) for t in trials]


# ---------------------------------------------------------------- every job of a kind
def _per_simulated_trial(config: Mapping, table) -> list[str]:
    """The summary of ``table(subject, trial)`` for every simulated trial."""
    return [
        path(summary_path(table(subject, trial)))
        for subject in config["subjects"]
        for trial in simulate_trials(config, subject)
    ]


def all_simulations(config: Mapping, wildcards=None) -> list[str]:
    """Every simulate summary: approach x posture x controller, plus extras, per trial."""
    runs, out = simulate_run_stems(config["simulate"]), layout(config)
    return [
        path(summary_path(out.simulate(subject, trial, run)))
        for subject in config["subjects"]
        for trial in simulate_trials(config, subject)
        for run in runs
    ]


def all_whatifs(config: Mapping, wildcards=None) -> list[str]:
    """The knee-strength sweep of every simulated trial (none without QP or strengths)."""
    qp = config["simulate"]["qp"]
    if not (qp["enabled"] and qp["knee_strength_sweep"]):
        return []
    return _per_simulated_trial(config, layout(config).whatif)


def all_baselines(config: Mapping, wildcards=None) -> list[str]:
    if not config["baseline"]["enabled"]:
        return []
    return _per_simulated_trial(config, layout(config).baseline)


def all_moco(config: Mapping, wildcards=None) -> list[str]:
    if not config["opensim"]["moco"]["enabled"]:
        return []
    out = layout(config)
    return _per_simulated_trial(config, lambda s, t: out.simulate(s, t, "moco"))


def all_truth(config: Mapping, wildcards=None) -> list[str]:
    """The truth of every synthetic subject that is also a configured subject."""
    return [
        f
        for entry in config.get("synth") or []
        if entry["subject"] in config["subjects"]
        for f in truth_outputs(config, entry)
    ]


def all_true_body_invdyn(config: Mapping, wildcards=None) -> list[str]:
    """True-body inverse dynamics of every trial of every synthetic subject (and the JSON)."""
    files = []
    out = layout(config)
    for entry in true_body_entries(config):
        for trial in config["subjects"][entry["subject"]]["trials"]:
            table = out.invdyn_true_body(entry["subject"], trial)
            files += [path(table), path(summary_path(table))]
    return files


def opensim_kinds(config: Mapping) -> list[str]:
    """The files of one trial's OpenSim export (the check's only when it is on)."""
    check = config["opensim"]["check"] != "off"
    return [k for k in OPENSIM_TRIAL_FILES if k not in ("check", "check_table") or check]


def all_opensim(config: Mapping, wildcards=None) -> list[str]:
    if not config["opensim"]["enabled"]:
        return []
    out, kinds, files = layout(config), opensim_kinds(config), []
    for subject, cfg in config["subjects"].items():
        files.append(path(out.opensim_model(subject)))
        for trial in cfg["trials"]:
            files += [path(out.opensim_trial(subject, trial, k)) for k in kinds]
    return files


def opensim_check_files(config: Mapping) -> list[str]:
    """The OpenSim inverse-dynamics check of every trial (JSON + curves), when configured."""
    if not config["opensim"]["enabled"] or config["opensim"]["check"] == "off":
        return []
    return [
        path(layout(config).opensim_trial(subject, trial, kind))
        for subject, cfg in config["subjects"].items()
        for trial in cfg["trials"]
        for kind in ("check", "check_table")
    ]


# ---------------------------------------------------------------- prediction (issue 20)
def predict_rises(config: Mapping) -> list[tuple[str, str]]:
    """(subject, trial) of every rise the template and the validation use."""
    which = config.get("predict", {}).get("trials", "average")
    pick = {"average": average_trials, "simulate": simulate_trials}
    return [
        (s, t)
        for s, cfg in config["subjects"].items()
        for t in (pick[which](config, s) if which in pick else list(cfg["trials"]))
    ]


def rise_files(config: Mapping, wildcards=None) -> list[str]:
    """What sts template reads per rise (io.layout): sagittal table, events, model and the
    Gaussian contact fit where the subject has a chair plate."""
    out, files = layout(config), []
    for s, t in predict_rises(config):
        files += [out.sagittal(s, t), out.events(s, t), out.model(s)]
        if has_chair(config, s):
            files.append(out.contact(s, "gaussian"))
    return [path(f) for f in dict.fromkeys(files)]


def validation_files(config: Mapping, wildcards=None) -> list[str]:
    """The rises' files plus each rise's inverse dynamics and, where it runs, its baseline."""
    out, files = layout(config), rise_files(config)
    for s, t in predict_rises(config):
        files.append(path(out.invdyn(s, t)))
        if config["baseline"]["enabled"] and t in simulate_trials(config, s):
            files.append(path(out.baseline(s, t)))
    return files


def _mm(value: Any) -> str:
    return f"{round(1000 * float(value))}"


def predict_scenarios(config: Mapping) -> dict[str, str]:
    """Scenario name -> sts predict options (names: letters, digits, _ only)."""
    sc = config.get("predict", {}).get("scenarios", {})
    out = {"base": ""}
    for h in sc.get("chair_height_m", []):
        out[f"chair{_mm(h)}mm"] = f"--scenario-chair-height-m {h}"
    for k in sc.get("strength_scale", []):
        name = "strength_" + "_".join(f"{round(100 * float(v))}" for v in k)
        out[name] = "--strength-scale " + " ".join(str(v) for v in k)
    for m in sc.get("added_mass_kg", []):
        out[f"mass{_mm(m)}g"] = f"--added-mass-kg {m}"
    return out


def all_predictions(config: Mapping, wildcards=None) -> list[str]:
    """Every prediction summary, and the validation table, when the config enables them."""
    predict = config.get("predict", {})
    if not predict.get("enabled", False):
        return []
    out = layout(config)
    files = [
        path(summary_path(out.prediction(person, scenario)))
        for person in predict.get("people", {})
        for scenario in predict_scenarios(config)
    ]
    if predict.get("validate", True):
        files.append(path(out.validation()))
    return files


# ---------------------------------------------------------------- report (issue 29)
def report_inputs(config: Mapping, wildcards=None) -> list[str]:
    """Every file the report reads (it reads the results tree, never the config): per trial
    the ingest meta, sagittal table and events, invdyn table and summary; per subject the model
    and the contact fits; every simulate, baseline, what-if and Moco table and summary; the
    predictions and the OpenSim check."""
    out, files = layout(config), []
    for subject, cfg in config["subjects"].items():
        files.append(out.model(subject))
        if has_chair(config, subject):
            files += [
                out.contact(subject, "gaussian"),
                out.contact(subject, "kelvin_voigt"),
                out.contact_mean(subject),
            ]
        for trial in cfg["trials"]:
            inv = out.invdyn(subject, trial)
            files += [
                out.meta(subject, trial),
                out.sagittal(subject, trial),
                out.events(subject, trial),
                inv,
                summary_path(inv),
            ]
    runs = [
        *all_simulations(config),
        *all_baselines(config),
        *all_whatifs(config),
        *all_moco(config),
    ]
    files += [p for run in runs for p in (run, os.path.splitext(run)[0] + ".parquet")]
    predictions = all_predictions(config)  # the prediction section (issue 20)
    files += predictions
    files += opensim_check_files(config)  # the OpenSim inverse-dynamics check (issue 29)
    for f in predictions:
        if f.endswith(".json"):
            files.append(os.path.splitext(f)[0] + ".parquet")
        elif f.endswith("validation.csv"):
            files += [out.validation_rises(), out.validation_motions()]
    real = config.get("predict", {}).get("real_validation")
    if real:  # another config's run (issue 31): not built here
        files += [real, os.path.splitext(real)[0] + ".csv"]
    return [path(f) for f in files]
