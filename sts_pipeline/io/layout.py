"""Every path under ``results/``: one definition for the stages, the report and the workflow.

The workflow (``workflow/rules/common.smk``) builds its rule inputs and outputs from
``ResultsLayout`` with wildcard names as arguments (``layout.sagittal("{subject}",
"{trial}")`` is the rule's pattern), the stages find the files beside their inputs with
the helpers below, and the report finds every stage's outputs with the same methods, so
the tree of docs/contracts.md is written down once.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

EVENTS_SUFFIX = ".events.json"
#: The file of a report whose workflow finished; a report built after a failed job (``sts
#: report --partial``) has none, so the report rule, which declares it, reruns.
REPORT_COMPLETE = "complete.json"
#: Per-trial files under ``opensim/{subject}/``: kind -> name after the trial name.
OPENSIM_TRIAL_FILES = {
    "coordinates": ".mot",
    "loads": "_loads.xml",
    "loads_table": "_loads.mot",
    "invdyn": "_invdyn.sto",
    "check": "_id_check.json",
    "check_table": "_id_check.parquet",  # the check's curves (``CHECK_TABLE`` columns)
}


def events_path(sagittal: str | Path) -> Path:
    """The events JSON beside a sagittal table: ``T.parquet`` -> ``T.events.json``."""
    p = Path(sagittal)
    return p.with_name(p.stem + EVENTS_SUFFIX)


def summary_path(table: str | Path) -> Path:
    """The run summary JSON beside a parquet output (invdyn, simulate, baseline)."""
    return Path(table).with_suffix(".json")


def run_stem(approach: str, posture: str, variant: str) -> str:
    """The file stem of a simulate output: ``{approach}_{posture}_{variant}``."""
    return f"{approach}_{posture}_{variant}"


@dataclass(frozen=True)
class ResultsLayout:
    """The results tree rooted at ``root`` (docs/contracts.md)."""

    root: Path

    def __init__(self, root: str | Path) -> None:
        object.__setattr__(self, "root", Path(root))

    def ingest_dir(self, subject: str, trial: str) -> Path:
        """``markers.parquet``, ``forces.parquet`` and ``meta.json`` of one trial."""
        return self.root / "ingest" / subject / trial

    def meta(self, subject: str, trial: str) -> Path:
        return self.ingest_dir(subject, trial) / "meta.json"

    def sagittal(self, subject: str, trial: str) -> Path:
        return self.root / "sagittal" / subject / f"{trial}.parquet"

    def events(self, subject: str, trial: str) -> Path:
        return events_path(self.sagittal(subject, trial))

    def model(self, subject: str) -> Path:
        return self.root / "model" / f"{subject}.json"

    def model_figure(self, subject: str) -> Path:
        return self.root / "model" / f"{subject}_segment_lengths.png"

    def contact_dir(self, subject: str) -> Path:
        return self.root / "contact" / subject

    def contact(self, subject: str, law: str = "gaussian") -> Path:
        """A contact fit: ``law`` is ``gaussian`` or ``kelvin_voigt``."""
        return self.contact_dir(subject) / f"{law}.json"

    def contact_mean(self, subject: str) -> Path:
        return self.contact_dir(subject) / "mean_forces.parquet"

    def truth(self, subject: str) -> Path:
        """A synthetic subject's ground truth (``sts truth``; absent for recorded subjects)."""
        return self.root / "truth" / f"{subject}.json"

    def truth_trial(self, subject: str, trial: str) -> Path:
        """The true per-side joint torques of one synthetic trial (``sts truth``)."""
        return self.root / "truth" / subject / f"{trial}.parquet"

    def invdyn(self, subject: str, trial: str) -> Path:
        return self.root / "invdyn" / subject / f"{trial}.parquet"

    def invdyn_true_body(self, subject: str, trial: str) -> Path:
        """Inverse dynamics of a synthetic trial with the TRUE body (``sts invdyn --model
        <synth>/true_model.json``; docs/synth.md, "True-body inverse dynamics")."""
        return self.root / "invdyn_true_body" / subject / f"{trial}.parquet"

    def simulate_dir(self, subject: str, trial: str) -> Path:
        return self.root / "simulate" / subject / trial

    def simulate(self, subject: str, trial: str, stem: str) -> Path:
        """A simulate output's parquet; its summary is ``summary_path`` of it."""
        return self.simulate_dir(subject, trial) / f"{stem}.parquet"

    def baseline(self, subject: str, trial: str) -> Path:
        return self.root / "baseline" / subject / f"{trial}.parquet"

    def opensim_dir(self, subject: str) -> Path:
        return self.root / "opensim" / subject

    def opensim_model(self, subject: str) -> Path:
        """The subject's ``.osim`` model (docs/opensim.md)."""
        return self.opensim_dir(subject) / f"{subject}.osim"

    def opensim_trial(self, subject: str, trial: str, kind: str) -> Path:
        """One trial's OpenSim file; ``kind`` is a key of ``OPENSIM_TRIAL_FILES``."""
        return self.opensim_dir(subject) / (trial + OPENSIM_TRIAL_FILES[kind])

    def whatif(self, subject: str, trial: str) -> Path:
        """The knee-strength what-if table of a trial (``sts whatif``); JSON beside it."""
        return self.root / "whatif" / subject / f"{trial}_knee.parquet"

    def predict_dir(self) -> Path:
        """``sts template`` / ``sts predict`` / ``sts validate-prediction`` (docs/predict.md)."""
        return self.root / "predict"

    def template(self) -> Path:
        """The cohort's rise template (``sts template``)."""
        return self.predict_dir() / "template.json"

    def prediction(self, subject: str, scenario: str) -> Path:
        """A predicted rise's parquet (simulate's contract); its JSON is ``summary_path``."""
        return self.predict_dir() / subject / f"{scenario}.parquet"

    def validation(self) -> Path:
        """The leave-one-subject-out table (one row per subject and method);
        ``validation.json`` beside it."""
        return self.predict_dir() / "validation.csv"

    def validation_rises(self) -> Path:
        """The validation's per-rise table (one row per held-out rise and method)."""
        return self.predict_dir() / "validation_rises.csv"

    def validation_conditions(self) -> Path:
        """The validation's per-condition table (one row per condition and method)."""
        return self.predict_dir() / "validation_conditions.csv"

    def validation_motions(self) -> Path:
        """The validation's motions (the report's figures of the held-out rises)."""
        return self.predict_dir() / "validation_motions.parquet"

    def report_dir(self) -> Path:
        return self.root / "report"

    def report_complete(self) -> Path:
        """``report/complete.json``: present only when the workflow finished."""
        return self.report_dir() / REPORT_COMPLETE

    def numba_cache(self) -> Path:
        """What ``sts compile`` compiled into numba's cache (the workflow's first job)."""
        return self.root / "numba_cache.json"

    def logs(self) -> Path:
        return self.root / "logs"
