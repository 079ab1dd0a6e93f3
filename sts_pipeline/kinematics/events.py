"""Sit-to-stand events of one trial: rise windows, seat-off, standing, movement onset.

Pure functions of the sagittal signals on the trial clock (K0, SI units). Rises are
found from the hip height (hysteresis between a seated and a standing band); within
each rise, seat-off comes from the chair plate's vertical force on the body
(:func:`chair_seat_off`), without a chair plate but with foot plates from the seat force
they imply (:func:`plate_seat_off`), or else from the peak forward velocity of the
whole-body centre of mass (:func:`com_velocity_seat_off`, default) or the hip's vertical
velocity (:func:`kinematic_seat_off`, ``hip_velocity``); the rise starts at the onset of
trunk flexion (:func:`movement_onset`) and ends when the hip stops rising (:func:`standing_time`).
:func:`detect_rises` runs them all; docs/sagittal.md has the method.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sts_pipeline.kinematics import SagittalError
from sts_pipeline.kinematics.settings import KINEMATIC_SEAT_OFF_RULES
from sts_pipeline.model.anthropometry import winter_segments
from sts_pipeline.signal import lowpass

EVENT_FILTER_HZ = 6.0  # low-pass for event detection only (not for the angles)
KINEMATIC_SEAT_OFF_FRACTION = 0.1  # of the peak hip vertical velocity


@dataclass(frozen=True)
class Rise:
    """One sit-to-stand transition, times on the trial clock [s].

    Attributes
    ----------
    start_s : movement onset (trunk flexion) or the clip start if not observed
    seat_off_s : the buttocks leave the seat
    standing_s : the hip stops rising (None if the clip ends first)
    complete : seated phase, seat-off and standing all inside the clip
    onset_observed : the movement onset itself is in the clip (False for a seated start
        with the movement already under way: the rise is complete, but its start is the
        clip start and its rise-start -> seat-off duration is censored)
    notes : why a rise is incomplete
    sit_down_s : onset of the stand-to-sit that follows the rise (the hip starts to
        descend), None when the clip ends standing; downstream windows end here
    seat_on_s : the buttocks are back on the seat (chair force or hip descent ends),
        None without a sit-down
    """

    start_s: float
    seat_off_s: float
    standing_s: float | None
    complete: bool
    notes: tuple[str, ...] = ()
    sit_down_s: float | None = None
    seat_on_s: float | None = None
    onset_observed: bool = True

    def to_json(self) -> dict:
        return {
            "start_s": self.start_s,
            "seat_off_s": self.seat_off_s,
            "standing_s": self.standing_s,
            "complete": self.complete,
            "onset_observed": self.onset_observed,
            "sit_down_s": self.sit_down_s,
            "seat_on_s": self.seat_on_s,
            "notes": list(self.notes),
        }


@dataclass(frozen=True)
class RiseWindow:
    """Frame indices bounding one rise (from hip-height hysteresis)."""

    lo: int  # first frame to search (after the previous sit-down)
    high: int  # first frame in the "standing" band
    hi: int  # last frame before the next sit-down (or the clip end)
    sits_down: bool = False  # the hip returns to the seated band after this rise
    seated_at_lo: bool = False  # the hip is in the seated band at ``lo``
    end: int = -1  # last frame of the seated phase after the sit-down (next rise or clip end)


SMOOTH_S = 0.01  # moving-average window for the chair-force noise floor [s]
NOISE_K = 4.0  # noise-floor level in sigmas of the smoothed unloaded force
MIN_RISE_M = 0.08  # hip must rise at least this much for a rise
RISE_LOW, RISE_HIGH = 0.3, 0.7  # hysteresis bands as fractions of the hip range


def rise_windows(hip_y: np.ndarray) -> list[RiseWindow]:
    """Rises as transitions of the (smoothed) hip height from the low to the high band.

    Raises
    ------
    SagittalError if the hip height range is below ``MIN_RISE_M`` or no rise is found.
    """
    lo_lvl, hi_lvl = np.percentile(hip_y, [5, 95])
    span = hi_lvl - lo_lvl
    if span < MIN_RISE_M:
        raise SagittalError(
            f"no rise found: the hip height varies by only {span:.3f} m "
            f"(< {MIN_RISE_M} m); no kinematic seat-off"
        )
    low = hip_y < lo_lvl + RISE_LOW * span
    high = hip_y > lo_lvl + RISE_HIGH * span
    ups, downs = [], []
    state = "low" if low[0] or not high[0] else "high"
    last_low = 0 if state == "low" else None
    for i in range(len(hip_y)):
        if state == "low" and high[i]:
            ups.append((last_low, i))
            state = "high"
        elif state == "high" and low[i]:
            downs.append(i)
            state = "low"
        if low[i]:
            last_low = i
    windows = []
    for _, i_high in ups:
        prev_down = max([d for d in downs if d < i_high], default=0)
        later = [d for d in downs if d > i_high]
        next_down = min(later, default=len(hip_y) - 1)
        next_up = min([i for _, i in ups if i > i_high], default=len(hip_y) - 1)
        windows.append(
            RiseWindow(
                lo=prev_down,
                high=i_high,
                hi=next_down,
                sits_down=bool(later),
                end=next_up,
                seated_at_lo=bool(low[prev_down]),
            )
        )
    if not windows:
        raise SagittalError(
            "no rise found: the hip never rises from the seated to the standing band"
        )
    return windows


def kinematic_seat_off(
    t: np.ndarray, vy_hip: np.ndarray, w: RiseWindow, fraction: float = KINEMATIC_SEAT_OFF_FRACTION
) -> tuple[float, bool]:
    """Kinematic seat-off: the last instant before the peak hip vertical velocity at which
    it is below ``fraction`` of that peak (linear interpolation between frames).

    Returns (time [s], observed) where observed is False when the velocity is already
    above the threshold at the window start (the clip starts at or after seat-off).
    """
    seg = slice(w.lo, w.high + 1)
    i_pk = w.lo + int(np.argmax(vy_hip[seg]))
    thr = fraction * vy_hip[i_pk]
    below = np.nonzero(vy_hip[w.lo : i_pk + 1] < thr)[0]
    if below.size == 0:
        return float(t[w.lo]), False
    i = w.lo + int(below[-1])
    v0, v1 = vy_hip[i], vy_hip[i + 1]
    frac = (thr - v0) / (v1 - v0) if v1 != v0 else 0.0
    return float(t[i] + frac * (t[i + 1] - t[i])), True


def whole_body_com(joints: np.ndarray) -> np.ndarray:
    """Whole-body centre of mass from the sagittal joint centres, (n, 2) [m].

    ``joints``: K0 positions of toe, ankle, knee, hip, head, (n, 5, 2). Winter's mass
    fractions and centre-of-mass offsets (``winter_segments``, the self-consistent
    ``winter_gh`` HAT row) on the median link lengths of the trial; only the timing of its
    velocity is used (event detection), so the body mass does not enter.
    """
    j = np.asarray(joints, dtype=float)
    links = np.linalg.norm(np.diff(j, axis=1), axis=2)  # (n, 4): foot, shank, thigh, HAT
    lengths = np.nanmedian(links, axis=0)
    seg = winter_segments(height_m=1.0, mass_kg=1.0, lengths_m=lengths, hat_convention="winter_gh")
    frac = np.asarray(seg.com_m) / lengths  # from the lower joint of each link
    mass = np.asarray(seg.mass_kg)
    com = j[:, :4] + frac[None, :, None] * (j[:, 1:] - j[:, :4])
    return np.einsum("i,nij->nj", mass, com) / mass.sum()


def com_velocity_seat_off(
    t: np.ndarray, vx_com: np.ndarray, vy_hip: np.ndarray, w: RiseWindow
) -> tuple[float, bool]:
    """Kinematic seat-off: the peak forward velocity of the whole-body centre of mass
    between the window start and the peak hip vertical velocity.

    The forward momentum built up by the trunk flexion peaks at the transfer from the
    seat to the feet, about at lift-off (Schenkman et al. 1990, Phys Ther 70:638), whatever
    the seat's compliance: on a soft seat (cushion, buttock tissue) the hip rises while the
    chair still unloads, so a hip-velocity threshold finds the start of the unloading
    (0.31-0.49 s early on the demo cohort, docs/sagittal.md). Returns (time [s], observed);
    observed is False when the build-up of the forward velocity is not in the window (at
    its start the velocity is already above half its peak: the clip starts at about
    seat-off or later, e.g. the vaila clip) or there is no forward peak.
    """
    i_pk = w.lo + int(np.argmax(vy_hip[w.lo : w.high + 1]))
    seg = vx_com[w.lo : i_pk + 1]
    i = int(np.argmax(seg))
    if i == 0 or seg[i] <= 0 or seg[0] > 0.5 * seg[i]:
        return float(t[w.lo]), False
    # parabolic refinement of the sampled peak
    j = w.lo + i
    y0, y1, y2 = vx_com[j - 1], vx_com[j], vx_com[min(j + 1, len(t) - 1)]
    den = y0 - 2 * y1 + y2
    d = 0.5 * (y0 - y2) / den if den < 0 else 0.0
    return float(t[j] + float(np.clip(d, -1, 1)) * (t[min(j + 1, len(t) - 1)] - t[j])), True


def sit_down_times(
    t: np.ndarray,
    vy_hip: np.ndarray,
    w: RiseWindow,
    *,
    dphi4: np.ndarray | None = None,
    onset_fraction: float = 0.05,
    seat_on_fraction: float = KINEMATIC_SEAT_OFF_FRACTION,
) -> tuple[float, float] | None:
    """Onset and kinematic seat-on of the stand-to-sit after a rise, or None without one.

    Between the hip entering the standing band and the seated phase that follows, the
    peak descent velocity v_min of the hip is found; the onset is the last instant
    before it at which the descent is slower than ``onset_fraction`` x |v_min| (mirror
    of :func:`standing_time`), or the onset of the trunk flexion that leads it (with
    ``dphi4``: the last instant before the peak flexion rate, between the hip entering
    the standing band and the seat-on, at which the rate is below ``onset_fraction`` of
    it; mirror of :func:`movement_onset`), whichever is earlier; the seat-on is the
    first instant after the peak descent at which the descent is slower than
    ``seat_on_fraction`` x |v_min| (mirror of :func:`kinematic_seat_off`).
    """
    if not w.sits_down:
        return None
    end = w.end if w.end >= 0 else len(t) - 1
    seg = slice(w.high, end + 1)
    i_pk = w.high + int(np.argmin(vy_hip[seg]))
    v_pk = vy_hip[i_pk]
    if v_pk >= 0:
        return None
    before = np.nonzero(vy_hip[w.high : i_pk + 1] > onset_fraction * v_pk)[0]
    i_on = w.high + int(before[-1]) if before.size else w.high
    after = np.nonzero(vy_hip[i_pk : end + 1] > seat_on_fraction * v_pk)[0]
    i_seat = i_pk + int(after[0]) if after.size else end
    if dphi4 is not None and i_seat > w.high:
        rate = -dphi4[w.high : i_seat + 1]
        j_pk = int(np.argmax(rate))
        if rate[j_pk] > 0:
            calm = np.nonzero(rate[: j_pk + 1] < onset_fraction * rate[j_pk])[0]
            if calm.size:
                i_on = min(i_on, w.high + int(calm[-1]))
    return float(t[i_on]), float(t[i_seat])


def chair_seat_on(
    t_a: np.ndarray, fy_a: np.ndarray, *, t_from: float, t_to: float, level_n: float
) -> float | None:
    """First instant in [t_from, t_to] at which the chair force on the body exceeds
    ``level_n`` [N] (the buttocks back on the seat), or None."""
    sel = np.nonzero((t_a >= t_from) & (t_a <= t_to) & (fy_a > level_n))[0]
    return float(t_a[sel[0]]) if sel.size else None


def _trunk_upright_at_lo(phi4: np.ndarray, w: RiseWindow) -> bool:
    """The trunk at the window start is less than half as flexed as at its peak flexion
    (flexion measured from the standing posture, the median phi4 in the standing band)."""
    stand = float(np.median(phi4[w.high : w.hi + 1]))
    flexion = stand - phi4[w.lo : w.high + 1]
    peak = float(np.max(flexion))
    return bool(peak > 0 and flexion[0] < 0.5 * peak)


def seated_start_seat_off(
    t: np.ndarray, phi4: np.ndarray, vy_hip: np.ndarray, w: RiseWindow
) -> float:
    """Seat-off of a rise whose clip starts seated while the hip already rises.

    When the hip's vertical velocity exceeds the seat-off fraction from the clip start
    (a hip point that moves with the trunk flexion, e.g. from pelvis markers), the
    velocity gives no seat-off; the instant of peak trunk flexion (minimum phi4) before
    the peak hip velocity does: the trunk's forward lean peaks at about the buttocks'
    lift-off (Schenkman et al. 1990, Phys Ther 70:638; docs/sagittal.md).
    """
    i_pk = w.lo + int(np.argmax(vy_hip[w.lo : w.high + 1]))
    i = w.lo + int(np.argmin(phi4[w.lo : i_pk + 1]))
    return float(t[i])


def _crossing(t: np.ndarray, f: np.ndarray, i: int, level: float) -> float:
    """Time of the last downward crossing of ``level`` at or before sample i+1 (linear)."""
    idx = np.nonzero(f[: i + 1] > level)[0]
    j = int(idx[-1]) if idx.size else i
    f0, f1 = f[j], f[min(j + 1, f.size - 1)]
    if f0 == f1 or j + 1 >= t.size:
        return float(t[j])
    return float(t[j] + (f0 - level) / (f0 - f1) * (t[j + 1] - t[j]))


def _quadratic_zero(t: np.ndarray, f: np.ndarray, i: int, *, lo: float, hi: float) -> float | None:
    """Instant the unloading force reaches zero, from a quadratic fit to its tail.

    A least-squares parabola F(t) is fitted to the samples of the last descent
    from ``hi`` down to ``lo`` (up to sample i+1); seat-off is its first zero
    after the ``lo`` crossing, or its vertex when it touches down without a real
    zero (a tangential unloading), kept within 0.3 s of the crossing. None when
    there are fewer than 8 samples.
    """
    j_hi = np.nonzero(f[: i + 1] > hi)[0]
    j0 = int(j_hi[-1]) + 1 if j_hi.size else 0
    ts, fs = t[j0 : i + 2], f[j0 : i + 2]
    ok = (fs > 0.5 * lo) & (fs < hi)
    ts, fs = ts[ok], fs[ok]
    if ts.size < 8:
        return None
    t_lo = _crossing(t, f, i, lo)
    tc = ts.mean()
    c2, c1, c0 = np.polyfit(ts - tc, fs, 2)
    roots = np.roots([c2, c1, c0]) if abs(c2) > 0 else np.array([-c0 / c1])
    real = np.sort(roots[np.abs(roots.imag) < 1e-12].real) + tc
    after = real[real >= t_lo - 0.05]
    if after.size:
        t0 = float(after[0])
    elif c2 > 0:
        t0 = float(tc - c1 / (2 * c2))
    else:
        return None
    return float(np.clip(t0, t_lo, t_lo + 0.3))


@dataclass(frozen=True)
class ChairSeatOff:
    """Chair-force seat-off of one rise."""

    time_s: float
    threshold_n: float
    baseline_n: float
    seated_load_n: float


def chair_seat_off(
    t_a: np.ndarray,
    fy_a: np.ndarray,
    *,
    t_lo: float,
    t_hi: float,
    weight_n: float,
    threshold_bw: float,
) -> ChairSeatOff:
    """Seat-off from the chair's vertical force on the body, analog rate.

    The unloaded baseline b and the noise sigma (of the 10 ms moving average)
    come from 0.2-0.7 s after the first sample below ``threshold_bw`` x body
    weight. The last crossing t1 of that threshold (above b) is refined to the
    later of (a) the last instant the moving average exceeds b + 4 sigma (the
    noise floor; at least 1e-4 body weight) and (b) the zero of a parabola
    fitted to the unloading tail (``_quadratic_zero``): the buttocks' last
    contact. (a) catches slowly fading (Gaussian-like) tails, (b) extrapolates
    tangential touch-downs that sink into the noise.

    Raises
    ------
    SagittalError if the chair carries no seated load (< 10 % body weight) in the window.
    """
    sel = (t_a >= t_lo) & (t_a <= t_hi) & np.isfinite(fy_a)
    ta, fa = t_a[sel], fy_a[sel]
    if ta.size < 3:
        raise SagittalError("chair plate has no samples in the rise window")
    seated = float(np.max(fa))
    if seated < 0.1 * weight_n:
        raise SagittalError(
            f"chair plate carries no seated load before the rise (max {seated:.1f} N = "
            f"{100 * seated / weight_n:.1f} % body weight): no usable chair seat-off; "
            "wrong --chair-plate? (use --chair-plate none for kinematic seat-off)"
        )
    thr = threshold_bw * weight_n
    rate = 1.0 / np.median(np.diff(ta))
    # unloaded baseline and noise from 0.2-0.7 s after the coarse crossing
    i_max = int(np.argmax(fa))
    after = np.nonzero(fa[i_max:] < thr)[0]
    n_ma = max(1, int(round(SMOOTH_S * rate)) | 1)
    f_s = np.convolve(fa, np.ones(n_ma) / n_ma, mode="same")  # centred moving average
    baseline, noise = 0.0, None
    if after.size:
        i_c = i_max + int(after[0])
        span = slice(i_c + int(0.2 * rate), i_c + int(0.7 * rate))
        if fa[span].size > 10 * n_ma:
            baseline = float(np.median(fa[span]))
            noise = 1.4826 * float(np.median(np.abs(f_s[span] - np.median(f_s[span]))))
    above = np.nonzero(fa - baseline > thr)[0]
    i = int(above[-1])
    if i + 1 >= ta.size:
        raise SagittalError(
            "chair plate stays loaded through the rise: no usable chair seat-off "
            "(wrong --chair-plate? use --chair-plate none for kinematic seat-off)"
        )
    f = fa - baseline
    t1 = _crossing(ta, f, i, thr)
    # (a) the smoothed force reaching the noise floor (4 sigma above the baseline)
    level = max(NOISE_K * noise, 1e-4 * weight_n) if noise is not None else thr
    g = f_s - baseline
    j_end = int(np.searchsorted(ta, t1 + 0.3))
    idx = np.nonzero(g[:j_end] > level)[0]
    t_nf = _crossing(ta, g, int(idx[-1]), level) if idx.size else t1
    # (b) the zero of a parabola through the unloading tail
    t_q = _quadratic_zero(ta, f, i, lo=thr, hi=max(5 * thr, 0.25 * weight_n))
    t_so = max(t_nf, t1 if t_q is None else t_q)
    return ChairSeatOff(time_s=t_so, threshold_n=thr, baseline_n=baseline, seated_load_n=seated)


MIN_SEATED_LOAD_BW = 0.1  # the inferred seat force must carry this much before a rise
ZERO_SEARCH_S = 0.15  # the zero is searched this long after the threshold crossing [s]


@dataclass(frozen=True)
class PlateSeatOff:
    """Foot-plate seat-off of one rise (from the inferred seat force).

    Attributes
    ----------
    time_s : seat-off [s]; observed : False when the inferred seat force carries less than
        ``MIN_SEATED_LOAD_BW`` before the rise (the clip starts at or after seat-off)
    threshold_n : the threshold crossing level [N]; threshold_s : its instant [s]
    seated_load_n : the inferred seat force's peak before the crossing [N]
    reached_zero : the seat force reached zero within ``ZERO_SEARCH_S`` of the crossing
        (else seat-off is the threshold crossing)
    """

    time_s: float
    observed: bool
    threshold_n: float
    threshold_s: float
    seated_load_n: float
    reached_zero: bool


def plate_seat_off(
    t: np.ndarray,
    seat_n: np.ndarray,
    vy_hip: np.ndarray,
    w: RiseWindow,
    *,
    weight_n: float,
    threshold_bw: float,
) -> PlateSeatOff:
    """Seat-off from the foot plates: the inferred seat force falls to zero.

    ``seat_n`` is the seat's share of the body's vertical load, ``m (g + a_com,y) -
    F_feet,y``, low-passed (:func:`sts_pipeline.kinematics.body_load.inferred_seat_force`).
    From its peak between the window start and the peak hip vertical velocity (the seated
    load), the first sample below ``threshold_bw`` x body weight is found; seat-off is the
    first zero of the force after it (linear interpolation between frames), searched for
    ``ZERO_SEARCH_S``; without a zero there (the body mass is a little high, or the seat
    force lingers), the threshold crossing itself (interpolated).
    """
    i_pk = w.lo + int(np.argmax(vy_hip[w.lo : w.high + 1]))
    seg = seat_n[w.lo : i_pk + 1]
    i_max = w.lo + int(np.argmax(seg))
    seated = float(seat_n[i_max])
    thr = threshold_bw * weight_n
    if seated < MIN_SEATED_LOAD_BW * weight_n:
        return PlateSeatOff(float(t[w.lo]), False, thr, float(t[w.lo]), seated, False)
    end = min(len(t) - 1, w.hi)
    below = np.nonzero(seat_n[i_max : end + 1] < thr)[0]
    if below.size == 0:
        return PlateSeatOff(float(t[w.lo]), False, thr, float(t[w.lo]), seated, False)
    i = i_max + int(below[0])  # first sample below the threshold (seat_n[i - 1] >= thr)

    def cross(j: int, level: float) -> float:
        f0, f1 = seat_n[j - 1], seat_n[j]
        return float(t[j - 1] + (f0 - level) / (f0 - f1) * (t[j] - t[j - 1]))

    t_thr = cross(i, thr)
    i_end = int(np.searchsorted(t, t[i] + ZERO_SEARCH_S, side="right"))
    zero = np.nonzero(seat_n[i:i_end] <= 0.0)[0]
    if zero.size == 0:
        return PlateSeatOff(t_thr, True, thr, t_thr, seated, False)
    j = i + int(zero[0])
    t0 = cross(j, 0.0) if seat_n[j - 1] > 0.0 else float(t[j])
    return PlateSeatOff(t0, True, thr, t_thr, seated, True)


def standing_time(
    t: np.ndarray, vy_hip: np.ndarray, w: RiseWindow, fraction: float = 0.05
) -> float | None:
    """First instant after the peak hip vertical velocity when it falls below ``fraction``
    of the peak; None when the clip (window) ends first."""
    i_pk = w.lo + int(np.argmax(vy_hip[w.lo : w.high + 1]))
    thr = fraction * vy_hip[i_pk]
    below = np.nonzero(vy_hip[i_pk : w.hi + 1] < thr)[0]
    if below.size == 0:
        return None
    i = i_pk + int(below[0])
    v0, v1 = vy_hip[i - 1], vy_hip[i]
    frac = (v0 - thr) / (v0 - v1) if v0 != v1 else 1.0
    return float(t[i - 1] + frac * (t[i] - t[i - 1]))


def movement_onset(
    t: np.ndarray, dphi4: np.ndarray, w: RiseWindow, seat_off_s: float, fraction: float = 0.05
) -> tuple[float, bool]:
    """Rise start: onset of trunk flexion (phi4 decreasing) before seat-off.

    The last instant before the peak flexion rate (max of -dphi4 between the
    window start and seat-off) at which the rate is below ``fraction`` of it.
    Returns (time, observed); observed is False when the trunk is already
    flexing at the window start.
    """
    i_so = int(np.searchsorted(t, seat_off_s))
    i_so = max(min(i_so, len(t) - 1), w.lo + 1)
    rate = -dphi4
    i_pk = w.lo + int(np.argmax(rate[w.lo : i_so + 1]))
    thr = fraction * rate[i_pk]
    below = np.nonzero(rate[w.lo : i_pk + 1] < thr)[0]
    if below.size == 0 or rate[i_pk] <= 0:
        return float(t[w.lo]), False
    i = w.lo + int(below[-1])
    return float(t[i]), i > w.lo


@dataclass(frozen=True)
class RiseDetection:
    """Every rise of a trial and how its seat-off was found.

    Attributes
    ----------
    rises : in clip order
    method : ``"chair_force"``, ``"foot_plates"`` (the inferred seat force; a rise whose
        clip starts after seat-off falls back to the kinematic rule, noted) or ``"kinematic"``
    kinematic_rule : the kinematic rule that ran (``com_velocity`` or ``hip_velocity``),
        None with a chair force
    chair_seat_offs : the chair-force detail of each rise (empty for ``kinematic``)
    """

    rises: tuple[Rise, ...]
    method: str
    chair_seat_offs: tuple[ChairSeatOff, ...] = ()
    kinematic_rule: str | None = None
    plate_seat_offs: tuple[PlateSeatOff, ...] = ()


def detect_rises(
    t: np.ndarray,
    *,
    hip_y: np.ndarray,
    phi4: np.ndarray,
    rate_hz: float,
    chair_t_s: np.ndarray | None = None,
    chair_fy_n: np.ndarray | None = None,
    weight_n: float | None = None,
    threshold_bw: float,
    com_x: np.ndarray | None = None,
    kinematic_rule: str = "com_velocity",
    seat_force_n: np.ndarray | None = None,
) -> RiseDetection:
    """Find every rise of a trial and its start, seat-off and standing times.

    Parameters
    ----------
    t : marker-frame times, shape (n,) [s]
    hip_y : hip height in K0, shape (n,) [m]
    phi4 : HAT link angle, shape (n,) [rad]
    rate_hz : marker rate [Hz]
    chair_t_s, chair_fy_n : the chair's vertical force on the body at the analog rate
        ([s], [N]); None for the kinematic seat-off
    weight_n : body weight [N] (needed with a chair force)
    threshold_bw : chair-force seat-off threshold, fraction of body weight
    com_x : whole-body centre of mass, K0 x, shape (n,) [m] (the ``com_velocity`` rule)
    kinematic_rule : seat-off rule without a chair force (``KINEMATIC_SEAT_OFF_RULES``)
    seat_force_n : without a chair plate, the seat force inferred from the foot plates,
        marker frames, shape (n,) [N] (:func:`plate_seat_off`; needs ``weight_n``)

    Raises
    ------
    SagittalError if no rise is found, the body weight is unknown with a chair force,
    or the chair force gives no usable seat-off.
    """
    hip_y_s = lowpass(hip_y, rate_hz, EVENT_FILTER_HZ)
    vy_hip = np.gradient(hip_y_s, t)
    phi4_s = lowpass(phi4, rate_hz, EVENT_FILTER_HZ)
    dphi4_s = np.gradient(phi4_s, t)
    windows = rise_windows(hip_y_s)
    if kinematic_rule not in KINEMATIC_SEAT_OFF_RULES:
        raise ValueError(f"kinematic_rule must be one of {KINEMATIC_SEAT_OFF_RULES}")
    vx_com = None
    if com_x is not None and kinematic_rule == "com_velocity":
        vx_com = np.gradient(lowpass(np.asarray(com_x, float), rate_hz, EVENT_FILTER_HZ), t)
    chair = chair_fy_n is not None
    plates = seat_force_n is not None and not chair
    if (chair or plates) and weight_n is None:
        raise SagittalError("body mass unknown (no --body-mass-kg, none in meta.json)")
    rises: list[Rise] = []
    seat_offs: list[ChairSeatOff] = []
    plate_offs: list[PlateSeatOff] = []
    for w_ in windows:
        notes = []
        seated_start = w_.seated_at_lo and _trunk_upright_at_lo(phi4_s, w_)
        if chair:
            # search up to the hip reaching the standing band (+0.5 s margin)
            t_hi = min(t[w_.hi], t[w_.high] + 0.5)
            so = chair_seat_off(
                chair_t_s,
                chair_fy_n,
                t_lo=t[w_.lo],
                t_hi=t_hi,
                weight_n=weight_n,
                threshold_bw=threshold_bw,
            )
            so_t, so_obs = so.time_s, True
            seat_offs.append(so)
        else:
            pso = None
            if plates:
                pso = plate_seat_off(
                    t, seat_force_n, vy_hip, w_, weight_n=weight_n, threshold_bw=threshold_bw
                )
                plate_offs.append(pso)
                so_t, so_obs = pso.time_s, pso.observed
                if not pso.observed:
                    notes.append(
                        "foot plates: the inferred seat force carries no seated load before "
                        "this rise: kinematic seat-off"
                    )
                elif not pso.reached_zero:
                    notes.append(
                        "foot plates: the inferred seat force does not reach zero within "
                        f"{ZERO_SEARCH_S:g} s of the threshold: seat-off at the threshold"
                    )
            if pso is None or not pso.observed:
                if vx_com is not None:
                    so_t, so_obs = com_velocity_seat_off(t, vx_com, vy_hip, w_)
                else:
                    so_t, so_obs = kinematic_seat_off(t, vy_hip, w_)
            if not so_obs and seated_start:
                so_t = seated_start_seat_off(t, phi4_s, vy_hip, w_)
                so_obs = True
                notes.append(
                    "seated start with the hip already rising: seat-off at the peak trunk "
                    "flexion (hip velocity gives none)"
                )
        if not so_obs:
            notes.append("seat-off at or before the clip start")
        start, start_obs = movement_onset(t, dphi4_s, w_, so_t)
        onset_obs = start_obs
        if not start_obs and seated_start:
            start_obs = True  # seated at the window start: the seated phase is observed
            notes.append("the clip starts seated with the movement under way")
        if not start_obs:
            notes.append("no seated phase before the rise in the clip")
        stand = standing_time(t, vy_hip, w_)
        if stand is None:
            notes.append("the clip ends before standing")
        sit = sit_down_times(t, vy_hip, w_, dphi4=dphi4_s)
        sit_down = seat_on = None
        if sit is not None:
            sit_down, seat_on = sit
            if chair:
                so = seat_offs[-1]
                t_to = float(t[w_.end if w_.end >= 0 else len(t) - 1])
                on = chair_seat_on(
                    chair_t_s,
                    chair_fy_n,
                    t_from=sit_down,
                    t_to=t_to,
                    level_n=so.baseline_n + so.threshold_n,
                )
                seat_on = on if on is not None else seat_on
            notes.append(f"sits back down: stand-to-sit onset {sit_down:.3f} s")
        rises.append(
            Rise(
                start_s=min(start, so_t),
                seat_off_s=so_t,
                standing_s=stand,
                complete=bool(so_obs and start_obs and stand is not None),
                notes=tuple(notes),
                sit_down_s=sit_down,
                seat_on_s=seat_on,
                onset_observed=bool(onset_obs),
            )
        )
    return RiseDetection(
        rises=tuple(rises),
        method=(
            "chair_force"
            if chair
            else "foot_plates"
            if any(p.observed for p in plate_offs)
            else "kinematic"
        ),
        chair_seat_offs=tuple(seat_offs),
        kinematic_rule=(
            None if chair else "com_velocity" if vx_com is not None else "hip_velocity"
        ),
        plate_seat_offs=tuple(plate_offs),
    )


def select_rise(rises: tuple[Rise, ...], rise: str | int) -> tuple[int, str | None]:
    """The index of the rise used downstream, and a warning or None.

    ``rise`` is ``"first_complete"`` (the first complete rise whose onset is in the clip,
    else the first complete one, else rise 0 with a warning) or a 0-based index.

    Raises
    ------
    SagittalError if the index is out of range.
    """
    if rise == "first_complete":
        complete = [i for i, r in enumerate(rises) if r.complete]
        observed = [i for i in complete if rises[i].onset_observed]
        if observed or complete:
            return (observed or complete)[0], None
        return 0, "no complete rise in the clip: selected rise 0 (incomplete)"
    selected = int(rise)
    if not 0 <= selected < len(rises):
        raise SagittalError(f"--rise {selected}: the trial has {len(rises)} rise(s)")
    return selected, None


def seat_off_threshold_doc(
    detection: RiseDetection, *, threshold_bw: float, weight_n: float | None
) -> dict:
    """The events JSON's ``seat_off_threshold``: how seat-off was found, per rise."""
    if detection.method == "chair_force":
        return {
            "description": (
                "last instant the chair's vertical force on the body exceeds value x body "
                "weight above its unloaded baseline, extrapolated linearly (from 3x and 1x "
                "the threshold) down to the baseline"
            ),
            "value": threshold_bw,
            "unit": "body weight",
            "per_rise": [
                {
                    "seat_off_s": so.time_s,
                    "threshold_N": so.threshold_n,
                    "baseline_N": so.baseline_n,
                    "seated_load_N": so.seated_load_n,
                    "seated_load_bw": so.seated_load_n / weight_n,
                }
                for so in detection.chair_seat_offs
            ],
        }
    if detection.method == "foot_plates":
        return {
            "description": (
                "foot plates: the seat force inferred as m (g + a_com,y) - F_feet,y "
                f"({EVENT_FILTER_HZ:g} Hz low-pass of the centre of mass and of the plates) "
                "first falls below value x body weight after its seated peak; seat-off is "
                f"its first zero within {ZERO_SEARCH_S:g} s after that (interpolated), else "
                "the threshold crossing; a rise without a seated load on it takes the "
                f"kinematic rule ({detection.kinematic_rule})"
            ),
            "rule": "foot_plates",
            "value": threshold_bw,
            "unit": "body weight",
            "body_weight_N": weight_n,
            "per_rise": [
                {
                    "seat_off_s": so.time_s if so.observed else None,
                    "threshold_s": so.threshold_s if so.observed else None,
                    "threshold_N": so.threshold_n,
                    "seated_load_N": so.seated_load_n,
                    "seated_load_bw": so.seated_load_n / weight_n,
                    "reached_zero": so.reached_zero,
                    "observed": so.observed,
                }
                for so in detection.plate_seat_offs
            ],
        }
    if detection.kinematic_rule == "com_velocity":
        return {
            "description": (
                "kinematic (com_velocity): the peak forward velocity of the whole-body centre "
                f"of mass (Winter fractions on the joint centres, {EVENT_FILTER_HZ:g} Hz "
                "low-pass) before the peak hip vertical velocity"
            ),
            "rule": "com_velocity",
            "value": None,
            "unit": None,
        }
    return {
        "rule": "hip_velocity",
        "description": (
            "kinematic: last instant before the peak hip vertical velocity "
            f"({EVENT_FILTER_HZ:g} Hz low-pass) at which it is below value x that peak"
        ),
        "value": KINEMATIC_SEAT_OFF_FRACTION,
        "unit": "fraction of peak hip vertical velocity",
    }
