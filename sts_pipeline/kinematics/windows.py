"""Which part of a trial is simulated, from its events (docs/osc.md).

``simulation_window``: the whole trial, or a window around the selected rise of a
multi-rise trial (``rise_window``), never a phase whose external forces are neither
measured nor modelled: without a chair force the window starts at seat-off and ends by the
next seat-on (``supported_window``). Pure functions of the sample times and the events'
rises (data, not paths), shared by simulate, baseline and predict; ``io.trial`` applies
them to a read trial.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

#: simulation window around the selected rise of a multi-rise trial: this much before the
#: rise start [s] ...
WINDOW_PRE_S = 0.5
#: ... and this much after standing [s] (both capped, see ``simulation_window``)
WINDOW_POST_S = 1.0
#: the sit-down onset: hip height this fraction of the rise's height gain below its peak
SIT_DOWN_DROP_FRACTION = 0.05
#: ... but at least this drop [m]
SIT_DOWN_DROP_MIN_M = 0.01


#: the chair forces a simulated window can rest on: the contact stage's Gaussian law (fitted
#: to the chair plate; ``--contact``) or none
CHAIR_FORCES: tuple[str, ...] = ("gaussian", "none")


def chair_force_of(contact: object | None) -> str:
    """The ``CHAIR_FORCES`` name of a run's chair force: a contact law given, or none."""
    return "none" if contact is None else "gaussian"


@dataclass(frozen=True, kw_only=True)
class SimulationWindow:
    """The part of a trial that is simulated (trial clock).

    Attributes
    ----------
    start_s, end_s : first and last simulated instant [s]
    mode : "whole_trial" (the single rise fits the default window 0..min(t_end, length)) or
        "selected_rise" (a window around the selected rise)
    selected_rise : index into the events' ``rises``, or None without events
    caps : what limited the window ends (e.g. "trial start", "next rise", "sit-down",
        "seat-off (no chair force)")
    reason : one line explaining the choice
    chair_force : the chair force the simulation applies, one of ``CHAIR_FORCES``
    start_reason : why the window starts where it does (``supported_window``), e.g.
        ``seat_off_no_chair_force``, ``trial_start_chair_model_gaussian``
    """

    start_s: float
    end_s: float
    mode: str
    selected_rise: int | None
    caps: tuple[str, ...]
    reason: str
    chair_force: str = "none"
    start_reason: str = ""

    def to_json_dict(self) -> dict:
        return {
            "start_s": self.start_s,
            "end_s": self.end_s,
            "mode": self.mode,
            "selected_rise": self.selected_rise,
            "caps": list(self.caps),
            "reason": self.reason,
            "chair_force": self.chair_force,
            "start_reason": self.start_reason,
        }


def simulation_window(
    *,
    time_s: np.ndarray,
    rises: list | tuple | None,
    selected: int | None,
    t_end_s: float,
    chair_force: str,
    pre_s: float = WINDOW_PRE_S,
    post_s: float = WINDOW_POST_S,
    hip_y_m: np.ndarray | None = None,
    whole: bool = False,
) -> SimulationWindow:
    """The simulated window of a trial (``rise_window``) cut to its supported phase
    (``supported_window``: without a chair force, from seat-off to the next seat-on).

    ``whole`` takes the default window 0..min(t_end, length) whatever the rises (``sts
    simulate --window whole``); the support rule still applies. The other parameters are
    ``rise_window``'s and ``supported_window``'s.
    """
    t = np.asarray(time_s, dtype=float)
    if whole:
        t0 = float(t[0])
        window = SimulationWindow(
            start_s=t0, end_s=min(t0 + float(t_end_s), float(t[-1])), mode="whole_trial",
            selected_rise=selected, caps=(), reason="--window whole: the default window",
        )  # fmt: skip
    else:
        window = rise_window(
            time_s=t, rises=rises, selected=selected, t_end_s=t_end_s, pre_s=pre_s,
            post_s=post_s, hip_y_m=hip_y_m,
        )  # fmt: skip
    has_rise = bool(rises) and selected is not None and 0 <= int(selected) < len(rises)
    rise = rises[int(selected)] if has_rise else None
    return supported_window(window, time_s=t, rise=rise, chair_force=chair_force)


def supported_window(
    window: SimulationWindow, *, time_s: np.ndarray, rise: dict | None, chair_force: str
) -> SimulationWindow:
    """The window without the phases whose external forces are neither measured nor modelled.

    With a modelled chair force the chair carries the seated body, so the window is kept
    (``start_reason`` = ``<start cap>_chair_model_<chair_force>``). Without one, a seated
    phase would be held up by the joint torques alone: the window starts at the selected
    rise's ``seat_off_s`` (``seat_off_no_chair_force``; ``<start cap>_after_seat_off`` when
    it already starts later) and ends by its ``seat_on_s`` (cap "seat-on (no chair force)").
    Without a rise or a seat-off event the window is kept and ``start_reason`` says it is
    unchecked (``no_seat_off_event_unchecked``).

    Parameters
    ----------
    window : the window of ``rise_window`` (or the default window)
    time_s : sample times of the trial, increasing, shape (k,) [s]
    rise : the selected rise of the events JSON (``seat_off_s``, ``seat_on_s``), or None
    chair_force : one of ``CHAIR_FORCES``

    Raises
    ------
    ValueError : an unknown chair force, or a supported window shorter than 5 samples
    """
    if chair_force not in CHAIR_FORCES:
        raise ValueError(f"chair force {chair_force!r} not one of {', '.join(CHAIR_FORCES)}")
    lo_cap = window.caps[0] if window.caps else "trial start"
    if chair_force != "none":
        return replace(
            window,
            chair_force=chair_force,
            start_reason=f"{_slug(lo_cap)}_chair_model_{chair_force}",
        )
    seat_off = _event_time(rise, "seat_off_s")
    if seat_off is None:
        return replace(window, chair_force="none", start_reason="no_seat_off_event_unchecked")
    start, end, caps = window.start_s, window.end_s, window.caps
    if seat_off >= start - 1e-9:
        start, reason = max(start, seat_off), "seat_off_no_chair_force"
        lo_cap = "seat-off (no chair force)"
    else:
        reason = f"{_slug(lo_cap)}_after_seat_off"
    seat_on = _event_time(rise, "seat_on_s")
    hi_cap = window.caps[1] if len(window.caps) > 1 else "default window end"
    if seat_on is not None and start < seat_on < end:
        end, hi_cap = seat_on, "seat-on (no chair force)"
    if (start, end) != (window.start_s, window.end_s):
        caps = (lo_cap, hi_cap)
    t = np.asarray(time_s, dtype=float)
    if np.count_nonzero((t >= start - 1e-9) & (t <= end + 1e-9)) < 5:
        raise ValueError(
            f"supported window {start:.3f}..{end:.3f} s (no chair force: seat-off to seat-on) "
            "holds < 5 samples"
        )
    note = (
        f"; no chair force: from seat-off {seat_off:.3f} s" if start != window.start_s else ""
    ) + (f", to seat-on {seat_on:.3f} s" if end != window.end_s else "")
    return replace(
        window, start_s=float(start), end_s=float(end), caps=caps,
        reason=window.reason + note, chair_force="none", start_reason=reason,
    )  # fmt: skip


def _event_time(rise: dict | None, key: str) -> float | None:
    """A finite event time of a rise mapping, or None."""
    value = rise.get(key) if hasattr(rise, "get") else None
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if np.isfinite(value) else None


def _slug(cap: str) -> str:
    """A window cap as a token: "pre-rise margin" -> "pre_rise_margin"."""
    return "_".join("".join(c if c.isalnum() else " " for c in cap.lower()).split())


def rise_window(
    *,
    time_s: np.ndarray,
    rises: list | tuple | None,
    selected: int | None,
    t_end_s: float,
    pre_s: float = WINDOW_PRE_S,
    post_s: float = WINDOW_POST_S,
    hip_y_m: np.ndarray | None = None,
) -> SimulationWindow:
    """The window of a trial around its selected rise: the whole trial, or the selected rise.

    The default window is the thesis's: from the first sample for ``t_end_s`` (capped by
    the trial). It is kept when the selected rise lies inside it and no other rise overlaps
    it (every single-rise trial that fits, e.g. the thesis's 0..7 s). Otherwise (several
    rises, or a rise beyond ``t_end_s``) the window is

        start = max(trial start, rise.start_s - pre_s, standing_s of the previous rise)
        end   = min(trial end, rise.standing_s + post_s, start_s of the next rise,
                    rise.sit_down_s, sit-down onset, start + t_end_s)

    A rise whose events carry a ``sit_down_s`` (the stand-to-sit onset of
    :mod:`sts_pipeline.kinematics.events`) inside the default window never gets the
    whole-trial window: a sit-back is not part of the rise.

    where the sit-down onset (only with ``hip_y_m``) is the first sample after the hip
    height's peak in [standing_s, the other caps] at which the hip has dropped by more than
    max(SIT_DOWN_DROP_FRACTION x (peak - hip height at rise start), SIT_DOWN_DROP_MIN_M).

    Parameters
    ----------
    time_s : sample times of the trial, increasing, shape (k,) [s]
    rises : the events JSON's ``rises`` (mappings with start_s, standing_s), or None
    selected : the events' ``selected_rise``
    t_end_s : longest simulated duration [s] (thesis 7 s)
    pre_s, post_s : margins before the rise start and after standing [s]
    hip_y_m : hip height on ``time_s`` (sagittal ``hip_y_m``) for the sit-down cap, or None

    Raises
    ------
    ValueError : a selected rise that does not exist, or a window shorter than 5 samples
    """
    t = np.asarray(time_s, dtype=float)
    t0, t1 = float(t[0]), float(t[-1])
    default_end = min(t0 + float(t_end_s), t1)
    if not rises or selected is None:
        return SimulationWindow(
            start_s=t0, end_s=default_end, mode="whole_trial", selected_rise=None,
            caps=(), reason="no rise events: the trial from its first sample",
        )  # fmt: skip
    if not 0 <= int(selected) < len(rises):
        raise ValueError(f"selected rise {selected} not among {len(rises)} rise(s)")
    selected = int(selected)
    spans = [(float(r["start_s"]), float(r["standing_s"])) for r in rises]
    start, standing = spans[selected]
    if not standing > start:
        raise ValueError(f"rise {selected}: start {start} s is not before standing {standing} s")
    others = [s for k, s in enumerate(spans) if k != selected]
    overlapping = [s for s in others if s[0] < default_end and s[1] > t0]
    sit_down = rises[selected].get("sit_down_s") if hasattr(rises[selected], "get") else None
    sits_back = sit_down is not None and float(sit_down) < default_end
    if start >= t0 - 1e-9 and standing <= default_end + 1e-9 and not overlapping and not sits_back:
        return SimulationWindow(
            start_s=t0, end_s=default_end, mode="whole_trial", selected_rise=selected,
            caps=(), reason="the selected rise is the only rise in the default window",
        )  # fmt: skip
    lo = {"trial start": t0, "pre-rise margin": start - pre_s}
    prev = [s[1] for s in others if s[1] <= start]
    if prev:
        lo["previous rise standing"] = max(prev)
    hi = {"trial end": t1, "post-standing margin": standing + post_s}
    if sit_down is not None:
        hi["stand-to-sit onset"] = float(sit_down)
    nxt = [s[0] for s in others if s[0] >= standing]
    if nxt:
        hi["next rise"] = min(nxt)
    if hip_y_m is not None:
        y = np.asarray(hip_y_m, dtype=float)
        sat, onset = _seated_phases(t, y, start, standing, max(lo.values()), min(hi.values()))
        if sat is not None:
            lo["previous sit-down"] = sat
        if onset is not None:
            hi["sit-down"] = onset
    w_start = max(lo.values())
    hi["t_end_s"] = w_start + float(t_end_s)
    w_end = min(hi.values())
    caps = (
        min(lo, key=lambda k: -lo[k]),
        min(hi, key=lambda k: hi[k]),
    )
    if np.count_nonzero((t >= w_start - 1e-9) & (t <= w_end + 1e-9)) < 5:
        raise ValueError(f"simulation window {w_start:.3f}..{w_end:.3f} s holds < 5 samples")
    n = len(rises)
    return SimulationWindow(
        start_s=float(w_start), end_s=float(w_end), mode="selected_rise", selected_rise=selected,
        caps=caps,
        reason=f"rise {selected} of {n}: {start:.3f}..{standing:.3f} s, window limited by "
        f"{caps[0]} and {caps[1]}",
    )  # fmt: skip


def _seated_phases(
    t: np.ndarray, y: np.ndarray, start: float, standing: float, lo: float, hi: float
) -> tuple[float | None, float | None]:
    """Hip-height caps of a rise window: end of the sit-down before it, onset of the next.

    The threshold is drop = max(SIT_DOWN_DROP_FRACTION x (peak - seated), SIT_DOWN_DROP_MIN_M)
    with ``seated`` the hip height at the rise start and ``peak`` its maximum in
    [standing, hi]. Returns (the last sample in [lo, start] with the hip above seated +
    drop, the first sample after the peak with the hip below peak - drop); None where the
    hip never crosses.
    """
    if not np.all(np.isfinite(y)):
        return None, None
    after = np.flatnonzero((t >= standing) & (t <= hi + 1e-9))
    if after.size == 0:
        return None, None
    y_seat = float(np.interp(start, t, y))
    seg = y[after]
    i_peak = int(np.argmax(seg))
    peak = float(seg[i_peak])
    drop = max(SIT_DOWN_DROP_FRACTION * (peak - y_seat), SIT_DOWN_DROP_MIN_M)
    below = np.flatnonzero(seg[i_peak:] < peak - drop)
    onset = float(t[after[i_peak + below[0]]]) if below.size else None
    before = np.flatnonzero((t >= lo - 1e-9) & (t < start) & (y > y_seat + drop))
    arrival = float(t[before[-1]]) if before.size else None
    return arrival, onset
