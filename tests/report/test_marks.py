"""The events and analysed-window marks of the time-series figures (issue 29 item 2)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.patches import Polygon, Rectangle  # noqa: E402

from sts_pipeline.report import figures as rf  # noqa: E402
from sts_pipeline.report.marks import (  # noqa: E402
    TimeMarks,
    events_table_html,
    events_table_rows,
    mark_events,
)

EVENTS = {
    "selected_rise": 1,
    "rises": [
        {"start_s": 0.0, "seat_off_s": 0.31, "standing_s": 0.86, "sit_down_s": 0.97,
         "seat_on_s": 1.62},
        {"start_s": 1.6, "seat_off_s": 2.01, "standing_s": 2.55, "sit_down_s": None,
         "seat_on_s": None},
    ],
}  # fmt: skip
RUN = {"t_start_s": 2.02, "t_end_s": 2.64,
       "window_s": {"start_s": 2.0109, "end_s": 2.64, "start_reason": "seat_off_no_chair_force",
                    "chair_force": "none"}}  # fmt: skip


def _vlines(ax) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {}
    for line in ax.get_lines():
        x = line.get_xdata()
        if len(x) == 2 and x[0] == x[1] and not line.get_label().startswith("_"):
            out.setdefault(line.get_label(), []).append(float(x[0]))
    return out


def _spans(ax) -> list[tuple[str, float, float]]:
    found = []
    for patch in ax.patches:
        if isinstance(patch, Polygon | Rectangle):
            xs = [v[0] for v in patch.get_xy()] if isinstance(patch, Polygon) else [
                patch.get_x(), patch.get_x() + patch.get_width()]  # fmt: skip
            found.append((patch.get_label(), min(xs), max(xs)))
    return found


def test_marks_of_a_trial_and_its_run():
    marks = TimeMarks.of(EVENTS, [RUN, RUN, None])
    names = [n for n, _ in marks.events]
    assert names.count("seat-off") == 2 and names.count("seat-on") == 1  # null: not detected
    assert marks.windows == ((2.0109, 2.64),)  # the planned window, once


def test_mark_events_draws_every_event_and_the_window_on_the_axes():
    fig, ax = plt.subplots()
    ax.plot([1.9, 2.7], [0.0, 1.0])
    limits = ax.get_xlim()
    mark_events(ax, TimeMarks.of(EVENTS, [RUN]))
    lines = _vlines(ax)
    assert lines["rise start"] == [0.0, 1.6] and lines["seat-off"] == [0.31, 2.01]
    assert lines["standing"] == [0.86, 2.55] and lines["sit-down"] == [0.97]
    assert lines["seat-on"] == [1.62]
    (label, lo, hi), *rest = _spans(ax)
    assert not rest and (lo, hi) == (2.0109, 2.64) and label == "analysed window 2.01–2.64 s"
    assert ax.get_xlim() == limits  # other rises' marks do not stretch the axes
    mark_events(ax, None)  # nothing to mark
    assert len(ax.get_lines()) == 1 + 8
    plt.close(fig)


def test_every_time_series_figure_marks_the_events(tmp_path, monkeypatch):
    """The figures call the one helper: the invdyn figure (which ran through the sit-back
    unmarked) now has the sit-down and seat-on lines and the simulated window."""
    seen = []
    real = rf.mark_events

    def spy(ax, marks):
        real(ax, marks)
        seen.append(_vlines(ax))

    monkeypatch.setattr(rf, "mark_events", spy)
    t = [k / 100 for k in range(300)]
    inv = pd.DataFrame({"time_s": t, **{f"tau_{j}_model_Nm_per_side": [1.0] * 300
                                        for j in ("hip", "knee", "ankle", "toe")}})  # fmt: skip
    rf.invdyn_torques(inv, TimeMarks.of(EVENTS, [RUN]), tmp_path / "inv.png")
    assert len(seen) == 4 and all(s["sit-down"] == [0.97] for s in seen)
    assert (tmp_path / "inv.png").stat().st_size > 0


def test_events_table_per_rise():
    rows = events_table_rows(EVENTS, [(2.0109, 2.64)])
    assert rows[0] == ["0", "0.00", "0.31", "0.86", "0.97", "1.62", "–"]
    assert rows[1] == ["1 *", "1.60", "2.01", "2.55", "–", "–", "2.01–2.64"]
    html = events_table_html(EVENTS, [(2.0109, 2.64)])
    assert "seat-on [s]" in html and "nan" not in html.lower()
    assert "no rise events" in events_table_html(None)
    assert not math.isnan(float(rows[1][2]))


def test_summary_window_columns_and_table_cell():
    from sts_pipeline.report.html import table, window_cell
    from sts_pipeline.report.summary import SUMMARY_COLUMNS, WINDOW_COLUMNS, run_window

    assert set(WINDOW_COLUMNS) <= set(SUMMARY_COLUMNS)
    row = run_window(RUN)
    assert row == {"window_start_s": 2.0109, "window_end_s": 2.64,
                   "window_start_reason": "seat_off_no_chair_force",
                   "window_chair_force": "none"}  # fmt: skip
    # a baseline JSON from before issue 29: its chair_force text, no reason recorded
    old = run_window({"window_s": {"start_s": 0.0, "end_s": 4.0}, "chair_force": "none"})
    assert old["window_chair_force"] == "none" and old["window_start_reason"] == ""
    text = table(["window [s]"], [[window_cell({**row, "status": "ok"})]])
    assert '">2.01–2.64<br><span class="muted">from seat-off: no chair force</span></td>' in text
