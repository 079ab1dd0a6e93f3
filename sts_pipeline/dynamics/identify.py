"""Every segment's inertial parameters and the body mass, identified from the plates.

A segment table (de Leva, Winter, thesis Table 3.1) is a population average; on real adults
the difference between the table's body and the person's, not the mechanics, is what
separates the top-down torques from the bottom-up ones (docs/model.md, "The identified
body"). The only equations that hold measured forces against the body's parameters without
the unknown joint torques are the whole body's (both sides together, every frame):

    F_feet + F_chair = sum_k m_k (a_Ck - g_vec)                              (force, x and y)
    M_feet + M_chair = sum_k [ r_Ck x m_k (a_Ck - g_vec) + J_k phi_k'' ]     (moment about K0)

With the centre of mass of link k at ``P_k + s_k u_k + p_k w_k`` (``SegmentTable.com_perp_m``)
both are linear in the four parameters of every link,

    m_k,  m_k s_k,  m_k p_k,  I_k = J_k + m_k (s_k^2 + p_k^2)   (I_k: about the lower joint),

because the products collect: ``u x a_u = w x a_w = phi''`` and ``u x a_w + w x a_u = 0``
(a_u, a_w: second time derivatives of u and w). The bottom-up hip torque against the HAT's
Newton-Euler equation is the moment balance less the legs' own equations: it adds nothing.

16 parameters from three equations a frame are not all told apart by a sit-to-stand (the
feet hardly move; the legs' masses are nearly collinear with the HAT's), so the estimate is
the maximum a posteriori one with the table as the prior mean and published between-subject
spreads as its SDs (``PRIOR``): every mass CV 10 %, every mass moment SD 3.5 % of the link
length times the mass (along and across), every central inertia J_k CV 20 % (a linearised
prior on J_k = I_k - ((m s)^2 + (m p)^2) / m at the table). The data's noise per equation kind
is estimated from the residuals (three passes), each frame counting as 2 f_c / f_s of an
independent sample (the signals are low-passed at f_c: the plain count would weigh the data,
and claim their precision, several times too high). Standard errors are the posterior SDs.

The fit is used only if the body it gives is physical (J_k > 0, ``model.bodies.check_segments``
by the caller) and the recordings moved enough to tell the HAT from the prior: the posterior
SD of at least one of the HAT's parameters at most ``MAX_POSTERIOR_RATIO`` of the prior's.
:func:`identify_subject` then uses the identified body only where it is judged better than
the table out of sample (each rise with the body identified from the others).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from sts_pipeline.dynamics.invdyn import (
    FeetReaction,
    bottom_up_torques,
    feet_reaction,
    model_point_moment,
)
from sts_pipeline.metrics import error_stats
from sts_pipeline.model.bodies import MAX_PERP_FRACTION, RHO_RANGES
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import JOINT_NAMES, phi_cols
from sts_pipeline.signal import smooth_trial

LINKS = ("foot", "shank", "thigh", "hat")
#: The identified parameters of each link, in the order of the regressor's columns.
LINK_PARAMETERS = ("mass_kg", "mass_moment_along_kg_m", "mass_moment_across_kg_m",
                   "inertia_about_lower_joint_kg_m2")  # fmt: skip
PARAMETERS = tuple(f"{link}_{p}" for link in LINKS for p in LINK_PARAMETERS)
#: Prior SDs (docs/model.md, "The identified body"): mass CV, mass-moment SD as a fraction of
#: the link length (times the mass), central-inertia CV. Pavol et al. (2002) give mass CVs of
#: 5-17 % by segment, Cheng et al. (2000) COM SDs of 1.2-3.5 % of the length for trunk and
#: legs; the radii of gyration have no published between-subject SD (a 10 % radius CV).
PRIOR = {"mass_cv": 0.10, "com_sd_per_length": 0.035, "inertia_cv": 0.20}
#: Least excitation accepted: the smallest posterior SD / prior SD of the HAT's four
#: parameters (1: the data said nothing about it) must not exceed this.
MAX_POSTERIOR_RATIO = 0.5
#: The HAT's parameters (``PARAMETERS[12:16]``).
HAT_KEYS = PARAMETERS[12:16]
MIN_FRAMES_S = 0.5  # least duration of usable frames [s]
PASSES = 3  # noise re-estimates
#: prior weight factor that holds a link at its table values (its parameters, free, left the
#: physical ranges of ``model.bodies.check_segments``)
HOLD_WEIGHT = 1e3


@dataclass(frozen=True)
class TrialSegment:
    """The frames of one rise usable for identification (feet carry all, chair force known).

    Attributes
    ----------
    label : ``"<trial>/rise<k>"``, the group left out in leave-one-out
    q, dq, ddq : (n, 4) low-passed link angles and their derivatives [rad, rad/s, rad/s^2]
    feet : the foot-plate reaction on the body (both feet)
    F_chair_N : (n, 2) the measured chair force on the body [N], zero where no plate
    dt_s : sample interval [s]
    """

    label: str
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    feet: FeetReaction
    F_chair_N: np.ndarray
    dt_s: float

    @property
    def n(self) -> int:
        return int(self.q.shape[0])


@dataclass(frozen=True)
class Identification:
    """Result of :func:`identify_body`.

    Attributes
    ----------
    success : the body is physical and the recordings excite the HAT (else ``message`` says why)
    message : what happened, in one line
    values, standard_errors : name -> value: ``PARAMETERS``, the derived per-link
        ``<link>_com_along_m`` (s), ``<link>_com_across_m`` (p), ``<link>_inertia_kg_m2`` (J
        about the COM), ``<link>_radius_of_gyration_m``, the body mass ``body_mass_kg`` and,
        for the report, the HAT's ``hat_mass_kg``, ``hat_com_along_m``, ``hat_com_across_m``,
        ``hat_inertia_kg_m2``, ``hat_inertia_about_hip_kg_m2``, ``hat_radius_of_gyration_m``,
        ``hat_mass_moment_along_kg_m``, ``hat_mass_moment_across_kg_m`` (SEs: the posterior
        SDs, where linear)
    table_values : the same quantities of the table (prior) body
    rms_residual : RMS residual per equation kind (``force_x_N``, ``force_y_N``,
        ``moment_Nm``), both sides
    n_frames, labels : frames and rises used
    posterior_ratio : posterior SD / prior SD of the HAT's four parameters (the free fit)
    held_links : links the data drove out of the physical ranges when free, held at the table
    """

    success: bool
    message: str
    values: dict[str, float]
    standard_errors: dict[str, float]
    table_values: dict[str, float]
    rms_residual: dict[str, float]
    n_frames: int
    labels: tuple[str, ...]
    posterior_ratio: dict[str, float] | None = None
    held_links: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {
            "success": self.success,
            "message": self.message,
            "values": self.values,
            "standard_errors": self.standard_errors,
            "table_values": self.table_values,
            "rms_residual": self.rms_residual,
            "n_frames": self.n_frames,
            "rises": list(self.labels),
            "posterior_ratio": self.posterior_ratio,
            "held_at_table": list(self.held_links),
            "prior": dict(PRIOR),
        }


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def regressor(model: FourLinkModel, seg: TrialSegment) -> tuple[np.ndarray, np.ndarray]:
    """Rows (3 n, 16) and right-hand side (3 n,) of the whole-body equations [N, N m].

    Row blocks: force x, force y, moment about the K0 origin (both sides). Columns:
    ``PARAMETERS`` (link by link: m, m s, m p, I about the lower joint). Only the link lengths
    and, for the chair force's points, b_x and b_y of ``model`` are used.
    """
    q, dq, ddq = seg.q, seg.dq, seg.ddq
    n = seg.n
    g_vec = np.array([0.0, -model.g_m_s2])
    P = model.joint_positions(q)[:, :4]
    rel = model.joint_accelerations(q, dq, ddq)[:, :4] - g_vec  # a_P - g, (n, 4, 2)
    u = np.stack([np.sin(q), -np.cos(q)], axis=-1)
    w = np.stack([-np.cos(q), -np.sin(q)], axis=-1)
    du = -w
    a_u = ddq[..., None] * du - (dq**2)[..., None] * u
    a_w = ddq[..., None] * u + (dq**2)[..., None] * du
    A = np.zeros((3 * n, 16))
    for k in range(4):
        c = slice(4 * k, 4 * k + 4)
        force = np.stack([rel[:, k], a_u[:, k], a_w[:, k], np.zeros((n, 2))], axis=1)  # (n,4,2)
        A[:n, c], A[n : 2 * n, c] = force[..., 0], force[..., 1]
        A[2 * n :, c] = np.stack(
            [
                _cross(P[:, k], rel[:, k]),
                _cross(P[:, k], a_u[:, k]) + _cross(u[:, k], rel[:, k]),
                _cross(P[:, k], a_w[:, k]) + _cross(w[:, k], rel[:, k]),
                ddq[:, k],
            ],
            axis=1,
        )
    F = np.stack([seg.feet.Fx_N, seg.feet.Fy_N], axis=1) + seg.F_chair_N
    chair_moment = model_point_moment(model, q, seg.F_chair_N)
    b = np.concatenate([F[:, 0], F[:, 1], seg.feet.Mz_origin_Nm + chair_moment])
    return A, b


def parameters_of(model: FourLinkModel) -> np.ndarray:
    """The 16 parameters of a body (``PARAMETERS`` order)."""
    m, s, p, J = model.m, model.s, model.p, model.J
    return np.concatenate(
        [[m[k], m[k] * s[k], m[k] * p[k], J[k] + m[k] * (s[k] ** 2 + p[k] ** 2)] for k in range(4)]
    )


def _values(theta: np.ndarray) -> dict[str, float]:
    out = {name: float(v) for name, v in zip(PARAMETERS, theta, strict=True)}
    th = theta.reshape(4, 4)
    for k, link in enumerate(LINKS):
        m, ms, mp, I = (float(v) for v in th[k])
        s, p = ms / m, mp / m
        J = I - m * (s**2 + p**2)
        out[f"{link}_com_along_m"] = s
        out[f"{link}_com_across_m"] = p
        out[f"{link}_inertia_kg_m2"] = J
        out[f"{link}_radius_of_gyration_m"] = float(np.sqrt(J / m)) if J > 0 else float("nan")
    out["body_mass_kg"] = float(th[:, 0].sum())
    # the HAT's lower joint is the hip: the report's name for its inertia there
    out["hat_inertia_about_hip_kg_m2"] = out["hat_inertia_about_lower_joint_kg_m2"]
    return out


def table_values(model: FourLinkModel) -> dict[str, float]:
    """The identified quantities of a (table) body."""
    return _values(parameters_of(model))


def _prior_rows(model: FourLinkModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Prior rows (already divided by their SDs), their right-hand side, and the prior SD of
    every parameter (for the posterior ratio: from the prior's own covariance)."""
    theta0 = parameters_of(model)
    rows = []
    for k in range(4):
        m0, s0, p0, J0, l = (float(v[k]) for v in (model.m, model.s, model.p, model.J, model.l))
        sds = (PRIOR["mass_cv"] * m0, PRIOR["com_sd_per_length"] * l * m0,
               PRIOR["com_sd_per_length"] * l * m0)  # fmt: skip
        for i, sdi in enumerate(sds):
            row = np.zeros(16)
            row[4 * k + i] = 1.0 / sdi
            rows.append(row)
        # J = I - ((ms)^2 + (mp)^2) / m, linearised at the table
        row = np.zeros(16)
        row[4 * k : 4 * k + 4] = [s0**2 + p0**2, -2 * s0, -2 * p0, 1.0]
        row /= PRIOR["inertia_cv"] * J0
        rows.append(row)
    rows_a = np.array(rows)
    sd = np.sqrt(np.diag(np.linalg.inv(rows_a.T @ rows_a)))
    return rows_a, rows_a @ theta0, sd


def identify_body(
    model: FourLinkModel,
    segments: Sequence[TrialSegment],
    *,
    cutoff_hz: float,
) -> Identification:
    """Identify every link's parameters and the body mass from the plates of ``segments``
    (module docstring): maximum a posteriori, the table ``model`` as the prior.

    Parameters
    ----------
    model : the table body (prior mean; its lengths, b_x and b_y are used)
    segments : usable frames of the subject's rises (:class:`TrialSegment`)
    cutoff_hz : the low-pass of the kinematics and plates [Hz] (the frames' weight; 0 or less:
        every frame counts as independent)

    Returns
    -------
    Identification; ``success`` False (with the table values) when there are too few frames,
    a central inertia is not positive or the recordings do not excite the HAT.
    """
    tv = table_values(model)
    labels = tuple(s.label for s in segments)
    n_frames = int(sum(s.n for s in segments))
    duration = float(sum(s.n * s.dt_s for s in segments))

    def fail(message: str, values=None, se=None, rms=None, ratio=None) -> Identification:
        return Identification(False, message, values or dict(tv), se or {}, tv, rms or {},
                              n_frames, labels, ratio)  # fmt: skip

    if duration < MIN_FRAMES_S:
        return fail(f"{duration:.2f} s of usable frames (feet on plates, chair force known); "
                    f"at least {MIN_FRAMES_S} s needed")  # fmt: skip
    blocks = [regressor(model, s) for s in segments]
    A = np.concatenate([blk[0] for blk in blocks])
    b = np.concatenate([blk[1] for blk in blocks])
    kinds = np.concatenate([np.repeat([0, 1, 2], s.n) for s in segments])
    ok = np.all(np.isfinite(A), axis=1) & np.isfinite(b)
    A, b, kinds = A[ok], b[ok], kinds[ok]
    P, pb, prior_sd = _prior_rows(model)
    f_s = 1.0 / float(np.median([s.dt_s for s in segments]))
    frac = min(1.0, 2.0 * cutoff_hz / f_s) if cutoff_hz > 0 else 1.0
    W = model.total_mass_kg * model.g_m_s2
    floor = np.array([1e-9 * W, 1e-9 * W, 1e-9 * W * float(model.l.sum())])
    held: list[str] = []  # links the data drove out of the physical ranges: held at the table
    for _ in range(len(LINKS) + 1):
        hold = np.repeat([HOLD_WEIGHT if link in held else 1.0 for link in LINKS], 4)
        theta = parameters_of(model)
        for _ in range(PASSES):
            r = A @ theta - b
            sigma = np.array([np.sqrt(np.mean(r[kinds == i] ** 2)) if np.any(kinds == i)
                              else 1.0 for i in range(3)])  # fmt: skip
            sigma = np.maximum(sigma, floor)
            weight = np.sqrt(frac) / sigma[kinds]
            Aw = np.vstack([A * weight[:, None], P * hold[:, None]])
            bw = np.concatenate([b * weight, pb * hold])
            theta = np.linalg.lstsq(Aw, bw, rcond=None)[0]
        cov = np.linalg.inv(Aw.T @ Aw)
        if not held:  # excitation: what the data, free, told about the HAT beyond the prior
            sd_free = np.sqrt(np.clip(np.diag(cov), 0.0, None))
            ratio = {name: float(sd_free[12 + i] / prior_sd[12 + i])
                     for i, name in enumerate(HAT_KEYS)}  # fmt: skip
        out_of_range = [link for link in _unphysical_links(model, theta) if link not in held]
        if not out_of_range:
            break
        held += out_of_range
    se_theta = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    values = _values(theta)
    se = {name: float(v) for name, v in zip(PARAMETERS, se_theta, strict=True)}
    se["body_mass_kg"] = float(np.sqrt(cov[0::4, 0::4].sum()))
    for link in LINKS:
        m = values[f"{link}_mass_kg"]
        se[f"{link}_com_along_m"] = se[f"{link}_mass_moment_along_kg_m"] / m
        se[f"{link}_com_across_m"] = se[f"{link}_mass_moment_across_kg_m"] / m
    se["hat_inertia_about_hip_kg_m2"] = se["hat_inertia_about_lower_joint_kg_m2"]
    r = A @ theta - b
    rms = {name: float(np.sqrt(np.mean(r[kinds == i] ** 2)))
           for i, name in enumerate(("force_x_N", "force_y_N", "moment_Nm"))}  # fmt: skip
    if not min(ratio.values()) <= MAX_POSTERIOR_RATIO:
        return fail("the recordings move too little to inform the HAT beyond the table "
                    f"(posterior / prior SD at least {min(ratio.values()):.2f} > "
                    f"{MAX_POSTERIOR_RATIO})", values, se, rms, ratio)  # fmt: skip
    bad = [
        f"{link} J {values[f'{link}_inertia_kg_m2']:.3g} kg m^2"
        for link in LINKS
        if not (values[f"{link}_inertia_kg_m2"] > 0 and values[f"{link}_mass_kg"] > 0)
    ]
    if bad:
        return fail(f"identified body not physical ({', '.join(bad)} not positive)",
                    values, se, rms, ratio)  # fmt: skip
    note = f"; held at the table (out of range when free): {', '.join(held)}" if held else ""
    if "hat" in held:
        return fail(f"the HAT the plates imply is not physical{note}", values, se, rms, ratio)
    return Identification(True, f"identified from {len(segments)} rise(s), {n_frames} frames"
                          + note, values, se, tv, rms, n_frames, labels, ratio,
                          tuple(held))  # fmt: skip


def _unphysical_links(model: FourLinkModel, theta: np.ndarray) -> list[str]:
    """Links whose identified centre of mass or radius of gyration leaves the ranges of
    ``model.bodies.check_segments`` (0 < s < l, |p| <= 0.25 l, rho / l in ``RHO_RANGES``)."""
    out = []
    for k, link in enumerate(LINKS):
        m, ms, mp, I = theta[4 * k : 4 * k + 4]
        l = float(model.l[k])
        if not m > 0:
            out.append(link)
            continue
        s, p = ms / m, mp / m
        J = I - m * (s**2 + p**2)
        lo, hi = RHO_RANGES[link]
        rho = np.sqrt(J / m) / l if J > 0 else -1.0
        if not (0 < s < l and abs(p) <= MAX_PERP_FRACTION * l and lo <= rho <= hi):
            out.append(link)
    return out


def identified_model(model: FourLinkModel, ident: Identification) -> FourLinkModel:
    """``model`` with every link's mass, centre of mass (along, across) and inertia from
    ``ident`` (lengths, b_x, b_y and the contact geometry unchanged)."""
    v = ident.values
    get = lambda key: np.array([v[f"{link}_{key}"] for link in LINKS])  # noqa: E731
    mass, inertia = get("mass_kg"), get("inertia_kg_m2")
    table = replace(
        model.segments,
        mass_kg=mass,
        com_m=get("com_along_m"),
        com_perp_m=get("com_across_m"),
        inertia_kg_m2=inertia,
        radius_of_gyration_m=np.sqrt(inertia / mass),
        body_mass_kg=float(mass.sum()),
    )
    return replace(model, segments=table)


def leave_one_out(
    model: FourLinkModel, segments: Sequence[TrialSegment], *, cutoff_hz: float
) -> dict[str, Identification]:
    """For every rise, the identification from all the other rises (label -> result)."""
    out = {}
    for i, seg in enumerate(segments):
        others = [s for j, s in enumerate(segments) if j != i]
        if others:
            out[seg.label] = identify_body(model, others, cutoff_hz=cutoff_hz)
    return out


def rise_spans(events: dict, t_end_s: float) -> list[tuple[int, float, float]]:
    """(rise index, from, to) [s] of each rise's supported stance: from its seat-off to its
    stand-to-sit onset (``sit_down_s``), else to the next rise's start or the clip's end."""
    rises = events.get("rises") or []
    out = []
    for k, r in enumerate(rises):
        so = r.get("seat_off_s")
        if so is None:
            continue
        end = r.get("sit_down_s")
        if end is None:
            nxt = rises[k + 1].get("start_s") if k + 1 < len(rises) else None
            end = nxt if nxt is not None else t_end_s
        if end > so:
            out.append((k, float(so), float(end)))
    return out


def trial_segments(
    name: str,
    time_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    signals: dict[str, np.ndarray],
    events: dict,
) -> list[TrialSegment]:
    """The identification segments of one trial: per rise, the frames from seat-off to the
    stand-to-sit onset where the foot plate (and the chair plate, if any) has data.

    ``signals``: low-passed plate columns of the sagittal table (``feet_Fx_N``, ``feet_Fy_N``,
    ``feet_Mz_Nm`` or ``feet_COPx_m``, optional ``chair_Fx_N``, ``chair_Fy_N``). Without a
    chair plate the seat is taken as unloaded after seat-off (the frames before it are not
    used). An empty list without a foot plate.
    """
    n = time_s.size
    feet, _ = feet_reaction(signals, n)
    if feet is None:
        return []
    has_chair = {"chair_Fx_N", "chair_Fy_N"} <= set(signals)
    chair = (
        np.stack([signals["chair_Fx_N"], signals["chair_Fy_N"]], axis=1)
        if has_chair
        else np.zeros((n, 2))
    )
    valid = (
        np.isfinite(feet.Fx_N)
        & np.isfinite(feet.Fy_N)
        & np.isfinite(feet.Mz_origin_Nm)
        & np.all(np.isfinite(chair), axis=1)
        & np.all(np.isfinite(q), axis=1)
        & np.all(np.isfinite(ddq), axis=1)
    )
    dt = float(np.median(np.diff(time_s))) if n > 1 else float("nan")
    out = []
    for k, lo, hi in rise_spans(events, float(time_s[-1])):
        sel = valid & (time_s >= lo) & (time_s < hi)
        if not sel.any():
            continue
        out.append(
            TrialSegment(
                label=f"{name}/rise{k}",
                q=q[sel],
                dq=dq[sel],
                ddq=ddq[sel],
                feet=FeetReaction(
                    Fx_N=feet.Fx_N[sel], Fy_N=feet.Fy_N[sel], Mz_origin_Nm=feet.Mz_origin_Nm[sel]
                ),
                F_chair_N=chair[sel],
                dt_s=dt,
            )
        )
    return out


def route_difference(model: FourLinkModel, seg: TrialSegment) -> np.ndarray:
    """Bottom-up minus top-down joint torques of ``model`` on ``seg``, (n, 4) per side [N m]."""
    Gamma = model.inverse_dynamics(seg.q, seg.dq, seg.ddq, *seg.F_chair_N.T)
    top_down = model.joint_torques_per_side(Gamma)
    bottom_up, _ = bottom_up_torques(
        model, seg.q, seg.dq, seg.ddq, feet=seg.feet, F_chair_N=seg.F_chair_N
    )
    return bottom_up - top_down


def _rms(d: np.ndarray) -> dict[str, float | None]:
    return error_stats(d, JOINT_NAMES)[1]


@dataclass(frozen=True)
class SubjectBody:
    """Result of :func:`identify_subject`.

    Attributes
    ----------
    model : the body to use: identified where ``used``, else the table body unchanged
    used : whether the identified body replaced the table
    document : the model JSON's ``identification`` block (docs/contracts.md)
    """

    model: FourLinkModel
    used: bool
    document: dict


def identify_subject(
    table: FourLinkModel, segments: Sequence[TrialSegment], *, cutoff_hz: float
) -> SubjectBody:
    """Identify the subject's body from all its rises, each rise's body from the others, and
    judge every rise out of sample: RMS(bottom-up - top-down) per joint after seat-off with
    the body identified without that rise, beside the table body's and the in-sample one's.

    The identified body is used (``used``) when the fit from all rises succeeds and, judged
    out of sample, it is better than the table: the mean over hip, knee and ankle of the
    pooled out-of-sample RMS is below the table body's. With one rise nothing can judge it,
    so the table is kept (the fit is still recorded). A rise whose leave-one-out fit fails
    has no out-of-sample figure and says so.
    """
    ident = identify_body(table, segments, cutoff_hz=cutoff_hz)
    loo = leave_one_out(table, segments, cutoff_hz=cutoff_hz) if ident.success else {}
    body = identified_model(table, ident) if ident.success else table
    rises: dict[str, dict] = {}
    pooled: dict[str, list[np.ndarray]] = {"table": [], "in_sample": [], "out_of_sample": []}
    for seg in segments:
        d_table = route_difference(table, seg)
        d_in = route_difference(body, seg)
        r = loo.get(seg.label)
        d_out = route_difference(identified_model(table, r), seg) if r and r.success else None
        pooled["table"].append(d_table)
        pooled["in_sample"].append(d_in)
        if d_out is not None:
            pooled["out_of_sample"].append(d_out)
        rises[seg.label] = {
            "n_frames": seg.n,
            "table_rms_Nm_per_side": _rms(d_table),
            "in_sample_rms_Nm_per_side": _rms(d_in) if ident.success else None,
            "out_of_sample_rms_Nm_per_side": None if d_out is None else _rms(d_out),
            "out_of_sample_body": None if r is None else {
                "success": r.success, "message": r.message, "values": r.values,
                "standard_errors": r.standard_errors, "rises": list(r.labels),
            },
        }  # fmt: skip
    summary = {k: (_rms(np.concatenate(v)) if v else None) for k, v in pooled.items()}
    used, message = ident.success, ident.message
    if used:
        used, message = _judged(summary, len(segments), len(pooled["out_of_sample"]), message)
    document = {
        **ident.to_json(),
        "message": message,
        "used": used,
        "cutoff_hz": cutoff_hz,
        "table_segments": table.segments.to_json_list(),
        "route_difference": {
            "difference": "bottom-up minus top-down, per side, after seat-off",
            "pooled_rms_Nm_per_side": summary,
            "out_of_sample_rises": len(pooled["out_of_sample"]),
            "rises": rises,
        },
    }
    return SubjectBody(model=body if used else table, used=used, document=document)


def _mean3(rms: dict | None) -> float:
    vals = [rms[j] for j in ("hip", "knee", "ankle") if rms and rms.get(j) is not None]
    return float(np.mean(vals)) if vals else float("nan")


def _judged(summary: dict, n_rises: int, n_judged: int, message: str) -> tuple[bool, str]:
    """Whether the identified body replaces the table (:func:`identify_subject`)."""
    if n_rises < 2:
        return False, (f"{message}; one rise only: the identified body cannot be judged out "
                       "of sample, the table is used")  # fmt: skip
    if n_judged < n_rises:
        return False, (f"{message}; {n_rises - n_judged} of {n_rises} leave-one-out fits "
                       "failed: the table is used")  # fmt: skip
    out, tab = _mean3(summary["out_of_sample"]), _mean3(summary["table"])
    if not out < tab:
        return False, (f"{message}; out of sample no better than the table ({out:.2f} vs "
                       f"{tab:.2f} N m, mean of hip, knee, ankle): the table is used")  # fmt: skip
    return True, (f"{message}; out of sample {out:.2f} N m against the table's {tab:.2f} "
                  "(mean RMS of hip, knee, ankle)")  # fmt: skip


#: The plate columns of a sagittal table the identification reads.
PLATE_COLUMNS = ("chair_Fx_N", "chair_Fy_N", "feet_Fx_N", "feet_Fy_N", "feet_Mz_Nm", "feet_COPx_m")


def table_segments(name: str, table, events: dict, *, cutoff_hz: float) -> list[TrialSegment]:
    """:func:`trial_segments` of a sagittal table, low-passed as ``sts invdyn`` does
    (``signal.smooth_trial`` on phi and the plate forces; the COP is not filtered)."""
    t = table["time_s"].to_numpy(float)
    q = table[phi_cols()].to_numpy(float)
    signals = {c: table[c].to_numpy(float) for c in PLATE_COLUMNS if c in table.columns}
    if not {"feet_Fx_N", "feet_Fy_N"} <= set(signals) or t.size < 4:
        return []
    cop = signals.pop("feet_COPx_m", None)
    if cutoff_hz > 0:
        q, dq, ddq, signals = smooth_trial(t, q, signals, cutoff_hz=cutoff_hz)
    else:
        dq = table[phi_cols(1)].to_numpy(float)
        ddq = table[phi_cols(2)].to_numpy(float)
    if cop is not None and "feet_Mz_Nm" not in signals:
        signals["feet_COPx_m"] = cop
    return trial_segments(name, t, q, dq, ddq, signals, events)


def trial_out_of_sample(identification: dict | None, trial: str) -> dict | None:
    """The out-of-sample route difference of one trial's rises, from the model JSON's
    ``identification`` block (:func:`identify_subject`): per rise and pooled over the trial's
    rises (RMS weighted by frames), for the body identified without each rise and for the
    table body. None where the model was not identified or judged none of the trial's rises.
    """
    if not isinstance(identification, dict) or not identification.get("used"):
        return None
    rises = (identification.get("route_difference") or {}).get("rises") or {}
    mine = {k: v for k, v in rises.items() if k.startswith(f"{trial}/")}
    if not mine:
        return None

    def pooled(key: str) -> dict[str, float | None] | None:
        rows = [(r["n_frames"], r[key]) for r in mine.values() if r.get(key)]
        if not rows:
            return None
        n = sum(k for k, _ in rows)
        out = {}
        for j in JOINT_NAMES:
            vals = [(k, v.get(j)) for k, v in rows if v.get(j) is not None]
            out[j] = (
                float(np.sqrt(sum(k * v**2 for k, v in vals) / sum(k for k, _ in vals)))
                if vals
                else None
            )
        return out if n else None

    return {
        "difference": "bottom-up minus top-down, per side, after seat-off; each rise judged "
        "with the body identified from the subject's other rises",
        "out_of_sample_rms_Nm_per_side": pooled("out_of_sample_rms_Nm_per_side"),
        "table_rms_Nm_per_side": pooled("table_rms_Nm_per_side"),
        "in_sample_rms_Nm_per_side": pooled("in_sample_rms_Nm_per_side"),
        "rises": {
            k: {
                key: v[key]
                for key in ("n_frames", "out_of_sample_rms_Nm_per_side", "table_rms_Nm_per_side")
            }
            for k, v in mine.items()
        },  # fmt: skip
    }
