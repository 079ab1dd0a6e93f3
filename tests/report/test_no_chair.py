"""A report without a chair plate (as config/real.yaml runs): no empty figure, no sentence
about a modelled chair force, and the verdicts in the table and the summary."""

from __future__ import annotations

import json
import re
import shutil

import matplotlib.figure
import numpy as np
import pandas as pd
import pytest
from report_fixture import SEAT_OFF_S, write_results_tree

from sts_pipeline.report.build import build_report


def _empty_axes(fig: matplotlib.figure.Figure) -> list[str]:
    """The visible axes of a figure that show no finite data (reference lines such as the
    seat-off marker, drawn in axes coordinates, do not count)."""
    empty = []
    for ax in fig.axes:
        if not ax.get_visible() or not ax.axison:
            continue
        has = any(
            np.isfinite(np.asarray(line.get_ydata(), dtype=float)).any()
            and line.get_transform() == ax.transData
            for line in ax.lines
        )
        has = has or bool(ax.collections) or bool(ax.images) or bool(ax.patches)
        if not has:
            empty.append(ax.get_ylabel() or ax.get_title() or "?")
    return empty


def _without_chair_plate(results):
    """Turn subject ci of the fixture tree into a recording without a chair plate: what the
    sagittal, contact and invdyn stages write then (docs/contracts.md)."""
    shutil.rmtree(results / "contact" / "ci")
    for sag in (results / "sagittal" / "ci").glob("*.parquet"):
        table = pd.read_parquet(sag)
        table.drop(columns=[c for c in table.columns if c.startswith("chair_")]).to_parquet(sag)
        events = sag.with_name(sag.stem + ".events.json")
        data = json.loads(events.read_text())
        data["chair_plate"] = None
        data["seat_off_method"] = "kinematic"
        events.write_text(json.dumps(data))
    for inv in (results / "invdyn" / "ci").glob("*.parquet"):
        table = pd.read_parquet(inv)
        t = table["time_s"].to_numpy()
        after = np.where(t >= SEAT_OFF_S, 0.0, np.nan)
        table["Fbx_model_N"] = table["Fby_model_N"] = after
        for c in table.columns:
            if "measured" in c or c.startswith("e1_"):
                table[c] = np.nan
        table.to_parquet(inv)
        js = inv.with_suffix(".json")
        data = json.loads(js.read_text())
        data["forces_available"] = {
            "chair_measured": False,
            "chair_model": "zero_after_seat_off",
            "feet": True,
        }
        data["residual_window"] = "after seat-off only (no chair plate; chair force taken as 0)"
        js.write_text(json.dumps(data))
    for sim in (results / "simulate" / "ci").rglob("*.parquet"):
        table = pd.read_parquet(sim)
        for c in ("chair_Fbx_N", "chair_Fby_N"):
            if c in table.columns:
                table[c] = 0.0
        table.to_parquet(sim)


@pytest.fixture(scope="module")
def no_chair(tmp_path_factory):
    root = tmp_path_factory.mktemp("nochair")
    write_results_tree(root)
    results = root / "results"
    _without_chair_plate(results)
    empty: dict[str, list[str]] = {}
    original = matplotlib.figure.Figure.savefig

    def checked(fig, path, *args, **kwargs):
        bad = _empty_axes(fig)
        if bad:
            empty[str(path)] = bad
        return original(fig, path, *args, **kwargs)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(matplotlib.figure.Figure, "savefig", checked)
        summary, failed = build_report(
            results=results, out=results / "report", skipped_files=[root / "skipped.json"]
        )
    page = (results / "report" / "index.html").read_text()
    return {"page": page, "summary": summary, "failed": failed, "empty": empty, "root": root}


def test_no_empty_figure(no_chair):
    assert not no_chair["failed"]
    assert no_chair["empty"] == {}
    srcs = re.findall(r'<img src="([^"]+)"', no_chair["page"])
    assert not [s for s in srcs if s.endswith("_chair_forces.png") and "/ci_" in s]


def test_no_sentence_about_a_modelled_chair_force(no_chair):
    text = re.sub(r"<[^>]+>", " ", no_chair["page"])
    text = re.sub(r"\s+", " ", text).lower()
    for phrase in ("modelled (gaussian)", "gaussian) chair", "measured and modelled",
                   "with the measured and the modelled"):  # fmt: skip
        assert phrase not in text, phrase
    assert "no chair plate: the chair force is not measured" in text
    assert "taken as zero after seat-off" in text
    assert "whole-body residual rms" in text and "a few % of body weight is good" in text


def test_the_report_shows_each_runs_verdict(no_chair):
    runs = no_chair["summary"][no_chair["summary"]["status"] == "ok"]
    assert set(runs["verdict"]) <= {"plausible", "implausible", "failed", ""}
    assert '<th class="">verdict</th>' in no_chair["page"]


def test_the_report_is_byte_stable(no_chair, tmp_path):
    """The same inputs give the same bytes (no clock stamp)."""
    results = no_chair["root"] / "results"
    out = tmp_path / "again"
    build_report(results=results, out=out, skipped_files=[no_chair["root"] / "skipped.json"])
    assert (out / "index.html").read_bytes() == (results / "report" / "index.html").read_bytes()
    assert (out / "summary.csv").read_bytes() == (results / "report" / "summary.csv").read_bytes()
