"""The workflow config ``sts init`` writes: YAML whose every inferred value carries a comment
naming its source and uncertainty, and whose header lists what the user must confirm.

:func:`config_document` builds the config as data (validated against the workflow's schema
by the stage); :func:`config_text` renders it with the comments.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from sts_pipeline.labsetup.folder import trial_entry
from sts_pipeline.labsetup.survey import SubjectSurvey, TrialSurvey

#: The order of a subject's keys in the config.
SUBJECT_KEYS = ("height_m", "mass_kg", "foot_length_m", "chair_height_m", "head_offset_m",
                "b_x_m", "b_y_m", "marker_set", "chair_plate", "feet_plate")  # fmt: skip


def _subject(s: SubjectSurvey, folder: Path) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key in SUBJECT_KEYS:
        v = s.values.get(key)
        if v is not None and v.value is not None:
            out[key] = v.value
    if s.files.static is not None:
        out["static"] = trial_entry(s.files.static, folder)
    out["trials"] = {t.name: trial_entry(t.files, folder) for t in s.trials}
    out["simulate_trials"] = [s.trials[0].name]
    return out


def config_document(
    surveys: Sequence[SubjectSurvey], *, raw_dir: str, results_dir: str
) -> dict[str, Any]:
    """The config as data: raw_dir, results_dir, the subjects, the prediction off when
    the study has fewer than two subjects (the template needs a cohort)."""
    folder = Path(raw_dir)
    return {
        "raw_dir": raw_dir,
        "results_dir": results_dir,
        "subjects": {s.files.name: _subject(s, folder) for s in surveys},
        "predict": {"enabled": False},
    }


def _scalar(value: Any) -> str:
    return (
        yaml.safe_dump(value, default_flow_style=True, width=10_000).strip().removesuffix("\n...")
    )


def _rises_line(t: TrialSurvey) -> str:
    n = len(t.rises)
    done = sum(bool(r.get("complete")) for r in t.rises)
    offs = ", ".join(f"{r['seat_off_s']:.2f}" for r in t.rises)
    return (
        f"    #   {t.name}: {t.duration_s:.1f} s, {n} rise(s), {done} complete; seat-off "
        f"({t.seat_off_method}) at {offs} s"
    )


def _lab_events_lines(trials: Sequence[TrialSurvey]) -> list[str]:
    """Comments listing the events the lab set by hand, and the switch that uses them."""
    rows = [f"    #   {t.name}: " + ", ".join(f"{e.get('label')} {float(e['time_s']):.2f} s"
                                              for e in t.lab_events)
            for t in trials if t.lab_events]  # fmt: skip
    if not rows:
        return []
    return ["    # the lab's own events (c3d EVENT; the report shows them beside the detected "
            "ones; seat_off_event: LABEL makes that label set the seat-off):", *rows]  # fmt: skip


def config_text(surveys: Sequence[SubjectSurvey], document: dict[str, Any], *, header: str) -> str:
    """The YAML text of ``document`` with the survey's comments."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    lines += [f"raw_dir: {_scalar(document['raw_dir'])}",
              f"results_dir: {_scalar(document['results_dir'])}", "", "subjects:"]  # fmt: skip
    for s in surveys:
        cfg = document["subjects"][s.files.name]
        lines.append(f"  {_scalar(s.files.name)}:   # named by {s.files.name_source}")
        for key, value in cfg.items():
            if key in ("trials", "static", "simulate_trials"):
                continue
            v = s.values[key]
            tag = "CONFIRM: " if v.confirm else ""
            lines.append(f"    {key}: {_scalar(value)}   # {tag}{v.source}")
        if "static" in cfg:
            lines.append(f"    static: {_scalar(cfg['static'])}   # static trial (file name)")
        lines.append("    trials:")
        for name, entry in cfg["trials"].items():
            lines.append(f"      {_scalar(name)}: {_scalar(entry)}")
        first = _scalar(cfg["simulate_trials"])
        lines.append(f"    simulate_trials: {first}   # the first trial only (simulations are "
                     "the slow part); list more, or [] for none")  # fmt: skip
        lines.append("    # rises seen (sts sagittal's detection with these values):")
        lines += [_rises_line(t) for t in s.trials]
        lines += _lab_events_lines(s.trials)
        for note in s.skipped:
            lines.append(f"    # NOT USED: {note}")
        for extra in s.files.extra_statics:
            lines.append(f"    # another static trial, not used: {extra.markers.name}")
    lines += ["", "# The prediction (sts template) needs a cohort of two or more subjects: turn it",
              "# on (and add people and scenarios, docs/predict.md) once the study has them.",
              "predict:", "  enabled: false", ""]  # fmt: skip
    text = "\n".join(lines)
    if yaml.safe_load(text) != document:  # the comments must not change the data
        raise AssertionError("the rendered config differs from its document")
    return text
