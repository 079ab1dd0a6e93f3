"""Events a lab set by hand (a c3d's EVENT section, read into meta.json ``events`` by
ingest) beside the detected ones, and the switch that makes them override the detected
seat-off (``sts sagittal --seat-off-event LABEL``, config ``seat_off_event``).

Each lab event is paired with the nearest detected event of any rise (start, seat-off,
standing, stand-to-sit onset, seat-on); the difference is lab minus detected [s].
:func:`with_lab_events` gives the events document ``sts sagittal`` writes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

#: The detected events of a rise a lab event can be paired with (events JSON keys).
RISE_EVENTS = ("start_s", "seat_off_s", "standing_s", "sit_down_s", "seat_on_s")
#: A lab event replaces a rise's detected seat-off only within this distance of it [s].
LAB_SEAT_OFF_MATCH_S = 1.0


def compare_lab_events(
    lab_events: Sequence[Mapping[str, Any]], rises: Sequence[Mapping[str, Any]]
) -> list[dict[str, Any]]:
    """Each lab event (label, context, time_s) with the nearest detected event: its name
    (``seat_off`` ...), rise index, time and the difference lab - detected [s]; no pairing
    (None) for a trial without a detected event."""
    detected = [(r.get(k), i, k.removesuffix("_s")) for i, r in enumerate(rises)
                for k in RISE_EVENTS if r.get(k) is not None]  # fmt: skip
    out = []
    for ev in lab_events:
        t = float(ev["time_s"])
        row = {"label": str(ev.get("label", "")), "context": str(ev.get("context", "")),
               "time_s": t, "nearest": None}  # fmt: skip
        if detected:
            td, i, name = min(detected, key=lambda d: abs(float(d[0]) - t))
            row["nearest"] = {"event": name, "rise": i, "time_s": float(td),
                              "difference_s": t - float(td)}  # fmt: skip
        out.append(row)
    return out


def lab_seat_off(
    events: Mapping[str, Any], lab_events: Sequence[Mapping[str, Any]], label: str
) -> tuple[dict[str, Any], list[str]]:
    """The events with each rise's seat-off replaced by the lab event ``label`` nearest it
    (within ``LAB_SEAT_OFF_MATCH_S``; the detected one kept as ``seat_off_detected_s``), the
    top-level ``seat_off_s`` the selected rise's; and a warning per rise left as detected.

    Raises
    ------
    ValueError naming the labels the trial has when none is ``label``.
    """
    times = [float(e["time_s"]) for e in lab_events if str(e.get("label")) == label]
    if not times:
        found = sorted({str(e.get("label")) for e in lab_events}) or ["none"]
        raise ValueError(f"no lab event {label!r} in the trial (its events: {', '.join(found)})")
    out = dict(events)
    rises, warnings = [], []
    for i, r in enumerate(events.get("rises") or []):
        r = dict(r)
        t = min(times, key=lambda x: abs(x - float(r["seat_off_s"])))
        if abs(t - float(r["seat_off_s"])) <= LAB_SEAT_OFF_MATCH_S:
            r["seat_off_detected_s"], r["seat_off_s"] = r["seat_off_s"], t
        else:
            warnings.append(f"rise {i}: no lab event {label!r} within {LAB_SEAT_OFF_MATCH_S} s "
                            "of the detected seat-off: the detected one is kept")  # fmt: skip
        rises.append(r)
    out["rises"] = rises
    sel = events.get("selected_rise")
    if sel is not None and 0 <= int(sel) < len(rises):
        out["seat_off_s"] = rises[int(sel)]["seat_off_s"]
    out["seat_off_from_lab_event"] = label
    return out, warnings


def with_lab_events(
    events: Mapping[str, Any],
    lab_events: Sequence[Any] | None,
    label: str | None,
    *,
    warnings: Sequence[str | None] = (),
) -> dict[str, Any]:
    """The events document: ``events`` with the lab's events (meta.json ``events``; entries
    that are no mapping with a ``time_s`` skipped) beside the detected ones (``lab_events``),
    with ``label`` each rise's seat-off set by that lab event (``lab_seat_off``; ValueError
    when it cannot be), and ``warnings`` (None skipped), then those of ``lab_seat_off``,
    appended to its ``warnings``."""
    out = dict(events)
    lab = [e for e in lab_events or [] if isinstance(e, dict) and "time_s" in e]
    out["lab_events"] = compare_lab_events(lab, out["rises"])
    lab_warnings: list[str] = []
    if label is not None:
        out, lab_warnings = lab_seat_off(out, lab, label)
    for note in (*warnings, *lab_warnings):
        if note is not None:
            out["warnings"] = [*(out.get("warnings") or []), note]
    return out
