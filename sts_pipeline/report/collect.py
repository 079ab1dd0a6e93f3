"""Read the results tree: which subjects, trials and runs exist, and why something is absent.

Nothing here reads the workflow config. Subjects and trials are the ones whose stage
outputs are found under the results directory (model JSONs, sagittal tables, ingest
meta files, inverse-dynamics tables, simulate and baseline outputs) or whose job logs
exist; the runs of a trial are the simulate and baseline JSON files found, each of which
says what it is through its ``"method"`` block (``sts_pipeline.methods``). A JSON
without a readable method block is shown as an unreadable result, never guessed from
its name. Absent runs are known only from the skip files (``--skipped``) and the job
logs: a log whose output JSON is absent and that ends in the CLI's error line gives a
"failed: <that line>" run.
"""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.control.registry import APPROACH_LABEL, FAMILIES, POSTURE_LABEL
from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_json, read_parquet
from sts_pipeline.io.layout import EVENTS_SUFFIX, ResultsLayout, summary_path
from sts_pipeline.methods import Method

log = logging.getLogger(__name__)

STAGES_WITH_RUNS = ("simulate", "baseline")


# ====================================================================== skip files
@dataclass(frozen=True)
class SkipRegistry:
    """Reasons why a stage output is absent: (stage, subject, trial, run) -> reason."""

    entries: Mapping[tuple[str, str, str, str], str] = field(default_factory=dict)

    @classmethod
    def from_files(cls, paths: Iterable[str | Path]) -> SkipRegistry:
        import yaml

        entries: dict[tuple[str, str, str, str], str] = {}
        for path in paths:
            path = Path(path)
            # a skip file the user names is an input: a missing one is an error (it was
            # ignored with a warning, and the page then showed its runs as not found)
            if not path.exists():
                raise InputError(path, "skip file not found")
            if not path.is_file():
                raise InputError(path, "skip file is not a file")
            try:
                data = yaml.safe_load(path.read_text())
            except (yaml.YAMLError, UnicodeDecodeError) as exc:
                raise InputError(path, f"not a valid JSON/YAML skip file ({exc})") from None
            except OSError as exc:
                raise InputError(path, f"cannot read the skip file ({exc.strerror})") from None
            if isinstance(data, Mapping):
                data = data.get("skipped", [data])
            if data is not None and not isinstance(data, list):
                raise InputError(path, f"a skip file holds a list, not a {type(data).__name__}")
            for item in data or []:
                if not isinstance(item, Mapping) or "stage" not in item:
                    raise InputError(path, f"skip entry without 'stage': {item!r:.80}")
                key = (
                    str(item["stage"]),
                    str(item.get("subject", "")),
                    str(item.get("trial", "")),
                    str(item.get("run", "")),
                )
                entries[key] = str(item.get("reason", "skipped by the workflow"))
        return cls(entries)

    def reason(self, stage: str, subject: str, trial: str = "", run: str = "") -> str | None:
        for key in (
            (stage, subject, trial, run),
            (stage, subject, trial, ""),
            (stage, subject, "", ""),
            (stage, "", "", ""),
        ):
            if key in self.entries:
                return self.entries[key]
        return None

    def runs(self, subject: str, trial: str) -> list[tuple[str, str]]:
        """(stage, run key) of the simulate/baseline entries naming this trial."""
        found = []
        for stage, s, t, run in self.entries:
            if stage in STAGES_WITH_RUNS and s == subject and t == trial:
                found.append((stage, run if stage == "simulate" else "baseline"))
        return [(st, key) for st, key in found if key]

    def subjects_and_trials(self) -> set[tuple[str, str]]:
        return {(s, t) for _, s, t, _ in self.entries if s and t}


def skip_reason(data: Mapping[str, Any] | None) -> str | None:
    """The reason of a stage output marked ``"skipped": true``, else None."""
    if isinstance(data, Mapping) and data.get("skipped"):
        return str(data.get("reason") or "skipped by the stage")
    return None


# =================================================================== results tree
_LOG_ERROR = re.compile(r"^sts [\w-]+: (error|internal error|interrupted)(?:: (.*))?$")


def log_error_line(path: Path) -> tuple[str, str | None] | None:
    """The last CLI error line of a job log (``sts <stage>: error: <message>``) as (kind,
    message), kind ``error``, ``internal error`` or ``interrupted``; None without one or
    when the file cannot be read."""
    try:
        text = path.read_text(errors="replace")
    except OSError:
        return None
    found = None
    for line in text.splitlines():
        m = _LOG_ERROR.match(line.strip())
        if m:
            found = (m.group(1), m.group(2))
    return found


@dataclass
class Results:
    """The results tree (and the workflow's logs), read lazily with caches.

    ``errors`` collects the files that exist but could not be read (path relative to
    the results directory -> the reader's message).
    """

    root: Path
    logs: Path | None = None
    json_cache: dict[Path, dict | None] = field(default_factory=dict)
    table_cache: dict[Path, pd.DataFrame | None] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)

    @property
    def layout(self) -> ResultsLayout:
        return ResultsLayout(self.root)

    def glob(self, pattern: Path) -> list[Path]:
        """The files matching a layout path built with ``*`` wildcards."""
        return sorted(self.root.glob(str(pattern.relative_to(self.root))))

    def log_files(self, stage: str, pattern: str) -> list[Path]:
        """Job logs ``<logs>/<stage>/<pattern>`` (the workflow's log tree)."""
        if self.logs is None or not (self.logs / stage).is_dir():
            return []
        return sorted((self.logs / stage).glob(pattern))

    def log_error(self, stage: str, subject: str, trial: str = "", run: str = "") -> str | None:
        """The error line of the job's workflow log (``sts <stage>: error: ...``), if any."""
        if self.logs is None:
            return None
        candidates = [self.logs / stage / subject / trial / f"{run}.log"] if run else []
        candidates += [self.logs / stage / subject / f"{trial}.log"] if trial else []
        candidates += [self.logs / stage / subject / trial / "log"] if trial else []
        candidates += [self.logs / stage / f"{subject}.log"]
        for path in candidates:
            found = log_error_line(path)
            if found:
                return f"{stage} {found[0]}: {found[1]} (log {path})"
        return None

    def rel(self, path: Path) -> str:
        try:
            return str(path.relative_to(self.root))
        except ValueError:
            return str(path)

    def absent(self, path: Path) -> str:
        """Why a stage output is not there: unreadable (with the reader's message) or not found."""
        rel = self.rel(path)
        if rel in self.errors:
            return f"unreadable output {rel}: {self.errors[rel]}"
        return f"output not found: {rel}"

    def json(self, path: Path) -> dict | None:
        if path not in self.json_cache:
            try:
                self.json_cache[path] = read_json(path) if path.is_file() else None
            except InputError as exc:
                self.errors[self.rel(path)] = exc.message
                self.json_cache[path] = None
        return self.json_cache[path]

    def table(
        self, path: Path, *, required: Sequence[str] = ("time_s",), text: Sequence[str] = ()
    ) -> pd.DataFrame | None:
        if path not in self.table_cache:
            try:
                self.table_cache[path] = (
                    read_parquet(path, columns=tuple(required), text=tuple(text))
                    if path.is_file()
                    else None
                )
            except InputError as exc:
                self.errors[self.rel(path)] = exc.message
                self.table_cache[path] = None
        return self.table_cache[path]


# ========================================================================= runs
@dataclass(frozen=True)
class Outcome:
    """One run on one trial: status, reason, the stage JSON and trajectory."""

    subject: str
    trial: str
    method: Method
    status: str  # "ok" | "skipped" | "failed"
    reason: str
    summary: Mapping[str, Any] | None
    table: pd.DataFrame | None = field(repr=False, compare=False)


def unidentified(stage: str, key: str) -> Method:
    """The identity of a run whose JSON gives none: only where it is (stage and file stem)."""
    return Method(
        key=key, family="", approach="", posture="", controller="", variant="",
        label=f"{stage} output {key} (unidentified)",
    )  # fmt: skip


def method_of(summary: Mapping[str, Any] | None) -> Method | None:
    """The run's ``"method"`` block, or None when it has no readable one."""
    block = (summary or {}).get("method")
    if not isinstance(block, Mapping):
        return None
    try:
        return Method.from_json_dict(dict(block))
    except (KeyError, TypeError):
        return None


def run_json(layout: ResultsLayout, stage: str, subject: str, trial: str, key: str) -> Path:
    """The summary JSON of a simulate run (file stem ``key``) or of the baseline."""
    if stage == "baseline":
        return summary_path(layout.baseline(subject, trial))
    return summary_path(layout.simulate(subject, trial, key))


def read_run(
    results: Results, skips: SkipRegistry, *, stage: str, subject: str, trial: str, key: str
) -> Outcome | None:
    """What is known of one run: its JSON, a skip entry or its job log (None: nothing)."""
    js = run_json(results.layout, stage, subject, trial, key)
    summary = results.json(js)
    rel = results.rel(js)
    log_run = key if stage == "simulate" else ""
    if summary is None:
        if rel in results.errors:
            reason = f"unreadable output {rel}: {results.errors[rel]}"
            return Outcome(subject, trial, unidentified(stage, key), "failed", reason, None, None)
        why = skips.reason(stage, subject, trial, log_run)
        if why:
            return Outcome(subject, trial, unidentified(stage, key), "skipped", why, None, None)
        failure = results.log_error(stage, subject, trial, log_run)
        if failure:
            return Outcome(subject, trial, unidentified(stage, key), "failed", failure, None, None)
        return None
    method = method_of(summary)
    if method is None:
        reason = f'unreadable output {rel}: no readable "method" block (key, family, ... label)'
        return Outcome(subject, trial, unidentified(stage, key), "failed", reason, None, None)
    why = skip_reason(summary) or skips.reason(stage, subject, trial, log_run)
    if why:
        return Outcome(subject, trial, method, "skipped", why, summary, None)
    table = results.table(js.with_suffix(".parquet"))
    if summary.get("success") is False:
        msg = summary.get("message") or "stage reported failure"
        return Outcome(subject, trial, method, "failed", str(msg), summary, table)
    return Outcome(subject, trial, method, "ok", "", summary, table)


def _order(o: Outcome) -> tuple:
    m = o.method
    known = m.family in FAMILIES
    return (
        not known,
        FAMILIES.index(m.family) if known else 0,
        list(APPROACH_LABEL).index(m.approach) if m.approach in APPROACH_LABEL else 9,
        list(POSTURE_LABEL).index(m.posture) if m.posture in POSTURE_LABEL else 9,
        m.key,
    )


def trial_runs(results: Results, skips: SkipRegistry, subject: str, trial: str) -> list[Outcome]:
    """Every run of a trial found in the results, the skip files or the logs."""
    layout = results.layout
    jsons = results.glob(run_json(layout, "simulate", subject, trial, "*"))
    logs = results.log_files("simulate", f"{subject}/{trial}/*.log")
    keys = [("simulate", p.stem) for p in (*jsons, *logs)]
    if run_json(layout, "baseline", subject, trial, "baseline").exists() or results.log_files(
        "baseline", f"{subject}/{trial}.log"
    ):
        keys.append(("baseline", "baseline"))
    keys += skips.runs(subject, trial)
    found = [
        read_run(results, skips, stage=stage, subject=subject, trial=trial, key=key)
        for stage, key in dict.fromkeys(keys)
    ]
    return sorted((o for o in found if o is not None), key=_order)


# ===================================================================== subjects
@dataclass(frozen=True)
class TrialData:
    name: str
    sagittal: pd.DataFrame | None = field(repr=False)
    events: Mapping[str, Any] | None
    meta: Mapping[str, Any] | None
    invdyn: pd.DataFrame | None = field(repr=False)
    invdyn_summary: Mapping[str, Any] | None
    reasons: Mapping[str, str]

    @property
    def seat_off_s(self) -> float:
        v = (self.events or {}).get("seat_off_s")
        return math.nan if v is None else float(v)


# The subject's settings as the sagittal stage recorded them in its events JSON.
SETTING_KEYS = ("height_m", "body_mass_kg", "foot_length_m", "chair_height_m", "head_offset_m",
                "chair_plate", "feet_plate")  # fmt: skip


@dataclass(frozen=True)
class SubjectData:
    name: str
    settings: Mapping[str, Any]  # SETTING_KEYS from the first events JSON found
    model: Mapping[str, Any] | None
    trials: Mapping[str, TrialData]
    simulate_trials: Sequence[str]  # the trials with a simulate or baseline run
    contact: Mapping[str, Any]  # "gaussian", "kelvin_voigt", "mean", "figures"
    reasons: Mapping[str, str]

    @property
    def has_chair(self) -> bool | None:
        """Whether the sagittal stage had a chair plate (None: no events JSON says)."""
        if "chair_plate" not in self.settings:
            return None
        return str(self.settings["chair_plate"]).lower() not in ("none", "null", "")

    @property
    def body_weight_n(self) -> float:
        mass = (self.model or {}).get("mass_kg") or self.settings.get("body_mass_kg") or math.nan
        g = (self.model or {}).get("g_m_s2", 9.81)
        return float(mass) * float(g)


def found_trials(results: Results, skips: SkipRegistry) -> dict[str, list[str]]:
    """Subject -> trials whose outputs, logs or skip entries exist (sorted)."""
    lay = results.layout
    pairs: set[tuple[str, str]] = set()
    for pattern in (lay.sagittal("*", "*"), lay.meta("*", "*"), lay.invdyn("*", "*"),
                    summary_path(lay.baseline("*", "*"))):  # fmt: skip
        for p in results.glob(pattern):
            trial = p.parent.name if p.name == "meta.json" else p.stem
            subject = p.parents[1].name if p.name == "meta.json" else p.parent.name
            pairs.add((subject, trial))
    for p in results.glob(lay.events("*", "*")):
        pairs.add((p.parent.name, p.name.removesuffix(EVENTS_SUFFIX)))
    for p in results.glob(lay.simulate_dir("*", "*")):
        if p.is_dir():
            pairs.add((p.parent.name, p.name))
    for stage in ("ingest", "sagittal", "invdyn", "baseline"):
        pairs |= {(p.parent.name, p.stem) for p in results.log_files(stage, "*/*.log")}
    pairs |= {(p.parent.name, p.name) for p in results.log_files("simulate", "*/*") if p.is_dir()}
    pairs |= skips.subjects_and_trials()
    subjects = {p.stem: [] for p in results.glob(lay.model("*"))}
    subjects |= {p.stem: [] for p in results.log_files("model", "*.log")}
    for subject, trial in sorted(pairs):
        subjects.setdefault(subject, []).append(trial)
    return dict(sorted(subjects.items()))


def _has_values(table: pd.DataFrame, column: str) -> bool:
    return column in table.columns and bool(np.isfinite(table[column].to_numpy(dtype=float)).any())


def load_trial(results: Results, skips: SkipRegistry, subject: str, trial: str) -> TrialData:
    lay = results.layout
    reasons: dict[str, str] = {}
    sag = results.table(lay.sagittal(subject, trial))
    events = results.json(lay.events(subject, trial))
    if sag is None:
        reasons["sagittal"] = (
            skip_reason(events)
            or skips.reason("sagittal", subject, trial)
            or results.log_error("sagittal", subject, trial)
            or results.log_error("ingest", subject, trial)
            or results.absent(lay.sagittal(subject, trial))
        )
    meta = results.json(lay.meta(subject, trial))
    inv = results.table(lay.invdyn(subject, trial))
    inv_summary = results.json(summary_path(lay.invdyn(subject, trial)))
    if inv is None:
        reasons["invdyn"] = (
            skip_reason(inv_summary)
            or skips.reason("invdyn", subject, trial)
            or results.log_error("invdyn", subject, trial)
            or results.absent(lay.invdyn(subject, trial))
        )
    elif not _has_values(inv, "tau_hip_measured_Nm_per_side") or (
        ((inv_summary or {}).get("forces_available") or {}).get("chair_measured") is False
    ):
        reasons["e1/e3"] = "no measured chair force (no chair plate): e1 and e3 not available"
    return TrialData(trial, sag, events, meta, inv, inv_summary, reasons)


def _read_mean(results: Results, path: Path) -> pd.DataFrame | None:
    if not path.is_file():
        return None
    return results.table(path, required=("time_from_seat_off_s",))


def load_subject(
    results: Results, skips: SkipRegistry, name: str, trial_names: Sequence[str],
    runs: Mapping[str, Sequence[Outcome]],
) -> SubjectData:  # fmt: skip
    """A subject's outputs; ``runs`` maps its trials to their runs (``trial_runs``)."""
    lay = results.layout
    reasons: dict[str, str] = {}
    model = results.json(lay.model(name))
    if model is None or skip_reason(model):
        reasons["model"] = (
            skip_reason(model)
            or skips.reason("model", name)
            or results.log_error("model", name)
            or results.absent(lay.model(name))
        )
        model = None
    trials = {t: load_trial(results, skips, name, t) for t in trial_names}
    settings: dict[str, Any] = {}
    for t in trials.values():
        if t.events and not settings:
            settings = {k: t.events[k] for k in SETTING_KEYS if k in t.events}
    gauss = results.json(lay.contact(name))
    contact: dict[str, Any] = {}
    creason = skip_reason(gauss) or skips.reason("contact", name)
    if creason is None and gauss is None:
        chair = settings.get("chair_plate", "unknown")
        creason = (
            results.log_error("contact", name)
            or ("no chair plate (sagittal stage: chair_plate none)" if chair is None else None)
            or results.absent(lay.contact(name))
        )
    if creason:
        reasons["contact"] = creason
    else:
        figures = lay.contact_dir(name) / "figures"
        contact = {
            "gaussian": gauss,
            "kelvin_voigt": results.json(lay.contact(name, "kelvin_voigt")),
            "mean": _read_mean(results, lay.contact_mean(name)),
            "figures": sorted(figures.glob("*.png")) if figures.is_dir() else [],
        }
    sim_trials = [t for t in trial_names if runs.get(t)]
    return SubjectData(name, settings, model, trials, sim_trials, contact, reasons)


@dataclass(frozen=True)
class Collected:
    """Everything the report shows: the subjects and every run found."""

    results: Results
    skips: SkipRegistry
    subjects: Sequence[SubjectData]
    outcomes: Sequence[Outcome]


def collect(results: Results, skips: SkipRegistry) -> Collected:
    """Read the whole results tree (subjects, trials, runs) without any config."""
    subjects, outcomes = [], []
    for name, trial_names in found_trials(results, skips).items():
        log.info("reading results of subject %s", name)
        runs = {t: trial_runs(results, skips, name, t) for t in trial_names}
        subjects.append(load_subject(results, skips, name, trial_names, runs))
        outcomes += [o for t in trial_names for o in runs[t]]
    return Collected(results, skips, subjects, outcomes)
