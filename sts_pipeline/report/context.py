"""What every section of the page reads: the collected results, the summary, the figure plan."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from sts_pipeline.control.registry import THESIS_POSTURE
from sts_pipeline.report.collect import Collected, Outcome, Results, SubjectData, TrialData
from sts_pipeline.report.html import FigurePlan, skip_html


@dataclass(frozen=True)
class Context:
    """The inputs of the section functions (``sections``, ``run_sections``).

    Attributes
    ----------
    collected : subjects and runs read from the results tree
    summary : the summary.csv table (``summary.build_summary``)
    plan : figure jobs, run after the sections are written
    skipped_files : the --skipped files (shown with their hashes in the provenance)
    partial : the page is built after the workflow stopped on a failed job (--partial)
    real_validation : a real cohort's validation.json (--real-validation), shown first in the
        prediction section, or None
    """

    collected: Collected
    summary: pd.DataFrame
    plan: FigurePlan
    skipped_files: Sequence[Path] = ()
    partial: bool = False
    real_validation: Path | None = None

    @property
    def results(self) -> Results:
        return self.collected.results

    @property
    def subjects(self) -> Sequence[SubjectData]:
        return self.collected.subjects

    @property
    def outcomes(self) -> Sequence[Outcome]:
        return self.collected.outcomes

    def simulated_trials(self) -> Iterator[tuple[SubjectData, str, TrialData | None]]:
        """(subject, trial name, its data) of every trial with a run, subject by subject."""
        for s in self.subjects:
            for name in s.simulate_trials:
                yield s, name, s.trials.get(name)

    def runs_of(self, key: str) -> Iterator[tuple[SubjectData, str, TrialData | None, Outcome]]:
        """(subject, trial name, its data, the run) of every trial with the run ``key``."""
        for s, name, t in self.simulated_trials():
            o = self.runs(s.name, name).get(key)
            if o is not None:
                yield s, name, t, o

    def runs(self, subject: str, trial: str) -> dict[str, Outcome]:
        """The runs of one trial by method key."""
        return {o.method.key: o for o in self.outcomes if o.subject == subject and o.trial == trial}

    def fig(self, name: str, caption: str, func: Callable[[Path], None]) -> str:
        return self.plan.add(name, caption, func)

    def status_line(self, outcome: Outcome | None, what: str) -> str:
        if outcome is None:
            return skip_html(f"{what}: no output")
        return skip_html(f"{outcome.method.label}: {outcome.status}: {outcome.reason}")

    def row(self, o: Outcome) -> Mapping[str, Any]:
        """The run's summary.csv row (empty when it has none)."""
        m = self.summary[
            (self.summary["subject"] == o.subject)
            & (self.summary["trial"] == o.trial)
            & (self.summary["variant"] == o.method.label)
        ]
        return m.iloc[0].to_dict() if len(m) else {}

    def outcome_of(self, row: Mapping[str, Any], key: str) -> Outcome | None:
        """The successful run ``key`` of the row's trial, with its table, or None."""
        o = self.runs(row["subject"], row["trial"]).get(key)
        return o if o is not None and o.status == "ok" and o.table is not None else None

    def chosen(self, subject: str, trial: str, approach: str) -> Outcome | None:
        """The thesis's posture inverse for the approach if it ran, else the most accurate."""
        runs = [
            o
            for o in self.runs(subject, trial).values()
            if o.method.family == "osc"
            and o.method.approach == approach
            and o.status == "ok"
            and o.table is not None
        ]
        if not runs:
            return None
        for o in runs:
            if o.method.posture == THESIS_POSTURE.get(approach):
                return o
        return min(runs, key=lambda o: self.row(o).get("angle_err_max_rad", math.inf))
