"""Desired task trajectory from measured link angles (thesis 4.5.1).

The measured angles come as samples of phi_i with their quintic-spline rates
and accelerations (sagittal stage). Between samples q(t) is the quintic
Hermite polynomial through (phi, dphi, ddphi) at both ends: for a quintic
spline on the sample knots this reproduces the spline exactly (a quintic is
fixed by value, slope and curvature at both ends). The task reference follows
from the subject model at the samples,

    x_des = head_pose(q),  dx_des = J_t(q) dq,  ddx_des = J_t(q) ddq + dJ_t dq,

and is again stored as a quintic Hermite piecewise polynomial, so x_des,
dx_des and ddx_des are exactly consistent (derivatives of one polynomial) and
the same coefficients feed the scipy path and the numba fast path.

Which part of a trial is simulated: ``simulation_window`` (the whole trial, or a window
around the selected rise of a multi-rise trial; docs/osc.md), never a phase whose
external forces are neither measured nor modelled: without a chair force the window starts
at seat-off and ends by the next seat-on (``supported_window``).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from scipy.interpolate import PPoly, make_interp_spline


def quintic_hermite(t: np.ndarray, y: np.ndarray, dy: np.ndarray, ddy: np.ndarray) -> PPoly:
    """Piecewise quintic through values, first and second derivatives at the knots.

    Parameters
    ----------
    t : knots, strictly increasing, shape (k,)
    y, dy, ddy : values and derivatives at the knots, shape (k,) or (k, d)

    Returns
    -------
    PPoly with coefficients of shape (6, k - 1[, d]), C2 continuous.
    """
    t = np.asarray(t, dtype=float)
    if np.any(np.diff(t) <= 0):
        raise ValueError("knots must be strictly increasing")
    y, dy, ddy = (np.asarray(a, dtype=float) for a in (y, dy, ddy))
    h = np.diff(t).reshape((-1,) + (1,) * (y.ndim - 1))
    y0, y1, v0, v1, a0, a1 = y[:-1], y[1:], dy[:-1], dy[1:], ddy[:-1], ddy[1:]
    d = y1 - y0
    c5 = (12 * d - 6 * (v0 + v1) * h + (a1 - a0) * h**2) / (2 * h**5)
    c4 = (-30 * d + (16 * v0 + 14 * v1) * h + (3 * a0 - 2 * a1) * h**2) / (2 * h**4)
    c3 = (20 * d - (12 * v0 + 8 * v1) * h - (3 * a0 - a1) * h**2) / (2 * h**3)
    c = np.stack([c5, c4, c3, a0 / 2, v0, y0])
    return PPoly(c, t, extrapolate=True)


@dataclass(frozen=True, kw_only=True)
class TaskReference:
    """Desired joint and task motion over a trial.

    Attributes
    ----------
    q : piecewise quintic of the reference link angles (n columns) [rad]
    x : piecewise quintic of the task coordinates (m columns) [m, rad]
    rows : which of head_pose (x, y, phi4) the task columns are
    t_start_s, t_end_s : validity interval [s]
    """

    q: PPoly
    x: PPoly
    rows: tuple[int, ...]
    t_start_s: float
    t_end_s: float

    def task(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x_des, dx_des, ddx_des at t."""
        if np.ndim(t) == 0:  # one instant (the ODE right-hand side): one small product
            breaks, table = self._power_table
            i = min(max(bisect.bisect_right(breaks, t) - 1, 0), len(breaks) - 2)
            s = t - breaks[i]
            s2 = s * s
            xs = np.array((s2 * s2 * s, s2 * s2, s2 * s, s2, s, 1.0)) @ table[i]
            m = xs.shape[-1] // 3
            return xs[:m], xs[m : 2 * m], xs[2 * m :]
        return self.x(t), self.x(t, 1), self.x(t, 2)

    @cached_property
    def _power_table(self) -> tuple[list[float], np.ndarray]:
        """Knots and per-interval power-basis coefficients of [x, dx, ddx], built once.

        Interval i holds x(t) = sum_k c[i, k] s^(5-k), s = t - knot_i, with the
        coefficients of the derivatives (``PPoly.derivative``) padded to degree 5:
        shape (k - 1, 6, 3 m). Outside the knots the end intervals extrapolate, as
        ``PPoly(extrapolate=True)`` does.
        """
        parts = [self.x, self.x.derivative(1), self.x.derivative(2)]
        k = self.x.c.shape[0]
        c = np.concatenate(
            [np.concatenate([np.zeros((k - p.c.shape[0],) + p.c.shape[1:]), p.c]) for p in parts],
            axis=-1,
        )
        return [float(v) for v in self.x.x], np.ascontiguousarray(c.transpose(1, 0, 2))

    def joints(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q_ref, dq_ref, ddq_ref at t."""
        return self.q(t), self.q(t, 1), self.q(t, 2)


def joint_samples(
    time_s: np.ndarray,
    phi: np.ndarray,
    dphi: np.ndarray | None = None,
    ddphi: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angles, rates and accelerations at the samples.

    When rates/accelerations are not given (or not finite), they come from an
    interpolating quintic spline of phi.
    """
    phi = np.asarray(phi, dtype=float)
    if (
        dphi is None
        or ddphi is None
        or not (np.all(np.isfinite(dphi)) and np.all(np.isfinite(ddphi)))
    ):
        spl = make_interp_spline(time_s, phi, k=5)
        dphi, ddphi = spl(time_s, 1), spl(time_s, 2)
    return phi, np.asarray(dphi, dtype=float), np.asarray(ddphi, dtype=float)


def build_reference(
    *,
    model,
    time_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    approach: str,
    rows: tuple[int, ...],
) -> TaskReference:
    """Task reference from joint samples through the model's kinematics (thesis 4.5.1).

    Parameters
    ----------
    model : FourLinkModel (or its fixed-foot variant; q then has its DOFs)
    time_s : sample times, shape (k,) [s]
    q, dq, ddq : link angles, rates, accelerations at the samples, shape (k, n)
    approach : "one" or "two", passed to ``model.task_jacobian``/``task_bias``
    rows : the head_pose rows of the task (x, y, phi4) -> e.g. (0, 1, 2) or (1, 2)
    """
    time_s = np.asarray(time_s, dtype=float)
    pose = np.asarray(model.head_pose(q))  # (k, 3)
    J = np.asarray(model.task_jacobian(q, approach))  # (k, m, n)
    Jd_dq = np.asarray(model.task_bias(q, dq, approach))  # (k, m)
    x = pose[:, list(rows)]
    dx = np.einsum("kmn,kn->km", J, dq)
    ddx = np.einsum("kmn,kn->km", J, ddq) + Jd_dq
    return TaskReference(
        q=quintic_hermite(time_s, q, dq, ddq),
        x=quintic_hermite(time_s, x, dx, ddx),
        rows=tuple(rows),
        t_start_s=float(time_s[0]),
        t_end_s=float(time_s[-1]),
    )


# --------------------------------------------------------------------------- simulated window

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
