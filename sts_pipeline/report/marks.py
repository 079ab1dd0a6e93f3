"""Events and the analysed window on every time-series figure, and the per-trial events table.

``TimeMarks`` holds a trial's detected events (rise start, seat-off, standing, sit-down,
seat-on of every rise in its events JSON; contracts "sagittal") and the windows its runs
analysed (``report.summary.run_window``: the planned ``window_s`` of their JSONs;
``kinematics.windows.supported_window``).
``mark_events`` draws them on one matplotlib Axes: a vertical line per event, styled and
labelled per kind (the figure's single legend names each kind once), and each window as a
shaded span labelled with its ends. It is the one helper every time-series figure of
``report.figures`` calls; a bare float marks seat-off only (figures aligned at seat-off).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sts_pipeline.report.html import table_context
from sts_pipeline.report.render import render
from sts_pipeline.report.summary import run_window

#: The events of a rise in the events JSON and their names on the figures, in time order.
EVENT_KEYS: tuple[tuple[str, str], ...] = (
    ("start_s", "rise start"),
    ("seat_off_s", "seat-off"),
    ("standing_s", "standing"),
    ("sit_down_s", "sit-down"),
    ("seat_on_s", "seat-on"),
)
EVENT_STYLE: Mapping[str, Mapping[str, Any]] = {
    "rise start": {"color": "#2e8b57", "linestyle": "--"},
    "seat-off": {"color": "0.35", "linestyle": ":"},
    "standing": {"color": "#1b6ac9", "linestyle": "-."},
    "sit-down": {"color": "#d1495b", "linestyle": "-."},
    "seat-on": {"color": "#d1495b", "linestyle": ":"},
}
WINDOW_STYLE: Mapping[str, Any] = {"color": "#e69f00", "alpha": 0.12, "linewidth": 0}


@dataclass(frozen=True)
class TimeMarks:
    """What a time-series figure marks, on the trial's clock.

    Attributes
    ----------
    events : (name, time [s]) of every detected event, names from ``EVENT_KEYS``
    windows : (start, end) [s] of each distinct window the figure's runs analysed
    """

    events: tuple[tuple[str, float], ...] = ()
    windows: tuple[tuple[float, float], ...] = ()

    @classmethod
    def of(
        cls, events: Mapping[str, Any] | None, runs: Iterable[Mapping[str, Any] | None] = ()
    ) -> TimeMarks:
        """The marks of a trial's events JSON and of its runs' summary JSONs."""
        found = [(name, t) for _, name, t in rise_events(events)]
        windows = []
        for summary in runs:
            w = run_window(summary)
            start, end = w["window_start_s"], w["window_end_s"]
            if math.isfinite(start) and math.isfinite(end) and end > start:
                if (start, end) not in windows:
                    windows.append((start, end))
        return cls(events=tuple(found), windows=tuple(windows))


def _time(value: Any) -> float | None:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def rise_events(events: Mapping[str, Any] | None) -> list[tuple[int, str, float]]:
    """(rise index, event name, time [s]) of every event of every rise that was detected."""
    rises = (events or {}).get("rises")
    out = []
    for k, rise in enumerate(rises if isinstance(rises, list) else []):
        for key, name in EVENT_KEYS:
            t = _time(rise.get(key)) if isinstance(rise, Mapping) else None
            if t is not None:
                out.append((k, name, t))
    return out


def mark_events(ax, marks: TimeMarks | float | None) -> None:
    """Draw the events (vertical lines) and analysed windows (shaded spans) on ``ax``.

    The x-limits of an Axes that already holds data are kept, so the marks of other rises
    never stretch a figure of one window. A float marks seat-off only.
    """
    if marks is None:
        return
    if not isinstance(marks, TimeMarks):
        t = _time(marks)
        marks = TimeMarks(events=() if t is None else (("seat-off", t),))
    limits = ax.get_xlim() if ax.has_data() else None
    for start, end in marks.windows:
        ax.axvspan(start, end, **WINDOW_STYLE, zorder=0,
                   label=f"analysed window {start:.2f}–{end:.2f} s")  # fmt: skip
    for name, t in marks.events:
        ax.axvline(t, linewidth=0.9, label=name, **EVENT_STYLE[name])
    if limits is not None:
        ax.set_xlim(limits)


def events_table_rows(
    events: Mapping[str, Any] | None, windows: Sequence[tuple[float, float]] = ()
) -> list[list[str]]:
    """One row per rise: index (``*`` = selected), the five event times [s] ("–" where not
    detected), and, on the selected rise, the analysed window(s)."""
    rises = (events or {}).get("rises")
    selected = (events or {}).get("selected_rise", 0)
    rows = []
    for k, rise in enumerate(rises if isinstance(rises, list) else []):
        rise = rise if isinstance(rise, Mapping) else {}
        times = [_time(rise.get(key)) for key, _ in EVENT_KEYS]
        cells = ["–" if t is None else f"{t:.2f}" for t in times]
        span = ", ".join(f"{a:.2f}–{b:.2f}" for a, b in windows) if k == selected else ""
        rows.append([f"{k}{' *' if k == selected else ''}", *cells, span or "–"])
    return rows


EVENTS_TABLE_HEADERS: tuple[str, ...] = (
    "rise (* selected)",
    *(f"{name} [s]" for _, name in EVENT_KEYS),
    "analysed window [s]",
)


def trial_marks(trial: Any, runs: Iterable[Any] = ()) -> TimeMarks:
    """The marks of a report trial (``collect.TrialData``: its events JSON) and of the runs
    (``collect.Outcome``: their summary JSONs) a figure shows."""
    events = None if trial is None else trial.events
    return TimeMarks.of(events, [o.summary for o in runs if o is not None])


def events_table_html(
    events: Mapping[str, Any] | None, windows: Sequence[tuple[float, float]] = ()
) -> str:
    """The trial's events per rise (``events_table_rows``) and the runs' analysed windows
    (``templates/events_table.html``)."""
    rows = events_table_rows(events, windows)
    return render("events_table.html", **table_context(list(EVENTS_TABLE_HEADERS), rows))
