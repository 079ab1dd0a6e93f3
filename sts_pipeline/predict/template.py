"""The rise template of a cohort (issue 20; the thesis's outlook, chapter 7).

Every variable the controller tracks (head x, y relative to the toe, HAT angle phi4), the
posture variable (foot angle phi1) and, for the naive predictor, the shank and thigh
angles, time-normalised between the events (rise start -> seat-off -> standing: two
phases, u in [0, 1] each) and, for the head position, divided by a subject length (the
``scaling``: none, height or leg length l2 + l3; chosen by cross-validation in
``validation.select_scaling``), and a third phase of SETTLE_S after standing (the settling
into quiet standing). Each variable is a composite Bezier curve of three segments of
degree ``degree`` (``baseline.bezier``), fitted per rise by least squares with C1 joins and
rest at both ends (``fit_phases``); the template keeps the mean and the
between-subject standard deviation of every control point. Beside it: a model of the two
phase durations (by default the median over subjects; optionally linear in the chair height
relative to the leg length: ``DURATION_MODELS``), the seated posture (shank and trunk
angles, hip above the seat), the body proportions and the chair-contact law per N of
body weight (the subject's law nearest the cohort mean).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from sts_pipeline.baseline.bezier import BezierSegment, CompositeCurve, bernstein
from sts_pipeline.dynamics.ground import cop_outside_fraction, foot_support, ground_reaction
from sts_pipeline.io.model_files import gaussian_from_json
from sts_pipeline.model.bodies import DEFAULT_ARMS, DEFAULT_BODY
from sts_pipeline.model.contact_laws import gauss5
from sts_pipeline.predict.body import BodyRatios
from sts_pipeline.predict.rises import MeasuredRise
from sts_pipeline.predict.settings import (  # the choices and defaults: declared there
    CHAIR_FITS,
    DEFAULT_CHAIR_FIT,
    DEFAULT_DEGREE,
    DEFAULT_DURATIONS,
    DEFAULT_HEAD_PATH,
    DURATION_MODELS,
    HEAD_PATHS,
    SCALINGS,
)
from sts_pipeline.predict.timing import TimingModel, fit_timing
from sts_pipeline.verdict import VerdictLimits

log = logging.getLogger(__name__)

#: template variables: head position (divided by the scale length), link angles [rad]
VARIABLES = ("head_x", "head_y", "phi1", "phi2", "phi3", "phi4")
POSITION_VARIABLES = ("head_x", "head_y")
SAMPLES_PER_PHASE = 60
#: a duration slope is fitted only when the cohort's chair/leg ratios spread this much
MIN_FEATURE_SPREAD = 0.02
TEMPLATE_KIND = "sts_rise_template"
#: the settling phase after standing that the template also describes [s]
SETTLE_S = 0.5


def scale_length(scaling: str, *, height_m: float, leg_length_m: float) -> float:
    """The length the head position is divided by [m] (1 for ``none``)."""
    if scaling == "none":
        return 1.0
    if scaling == "height":
        return float(height_m)
    if scaling == "leg":
        return float(leg_length_m)
    raise ValueError(f"scaling must be one of {SCALINGS}, got {scaling!r}")


def chair_feature(chair_height_m: float, leg_length_m: float) -> float:
    """The phase-duration model's input: chair height / leg length (l2 + l3) [-]."""
    return float(chair_height_m / leg_length_m)


def rise_variables(rise: MeasuredRise, scaling: str, n: int = SAMPLES_PER_PHASE) -> dict:
    """The template variables of one rise on the three phases' u grid: name -> (3, n)."""
    u = np.linspace(0.0, 1.0, n)
    d1, d2 = rise.durations_s
    settle = rise.standing_s + u * SETTLE_S
    if rise.sit_down_s is not None:  # what follows the stand-to-sit onset is the next
        settle = np.minimum(settle, max(rise.sit_down_s, rise.standing_s))  # movement: held
    times = np.stack([rise.start_s + u * d1, rise.seat_off_s + u * d2, settle])
    s = scale_length(scaling, height_m=rise.height_m, leg_length_m=rise.leg_length_m)
    out = {}
    for name in VARIABLES:
        if name in POSITION_VARIABLES:
            y = rise.head[:, POSITION_VARIABLES.index(name)] / s
        else:
            y = rise.q[:, int(name[-1]) - 1]
        out[name] = np.interp(times, rise.t, y)
    return out


def fit_phases(values: np.ndarray, degree: int, durations_s: tuple[float, float]) -> np.ndarray:
    """Control values of the three-segment Bezier curve through (3, n) samples on u in [0, 1].

    Equality-constrained least squares (KKT): the segments share their junction points (C0),
    the slopes in time agree at seat-off and standing (C1 with the rise's own phase
    durations, uniform control times per phase), and the curve starts and ends at rest
    (zero slope at the rise start and at the end of the settling phase). Returns
    (3, degree + 1).
    """
    n, k = degree, values.shape[1]
    d = (float(durations_s[0]), float(durations_s[1]), SETTLE_S)
    B = bernstein(n, np.linspace(0.0, 1.0, k))
    m = 3 * n + 1
    A = np.zeros((3 * k, m))
    for p in range(3):
        A[p * k : (p + 1) * k, p * n : p * n + n + 1] = B
    C = np.zeros((4, m))
    C[0, [0, 1]] = (-1.0, 1.0)
    for row, j, (da, db) in ((1, n, d[:2]), (2, 2 * n, d[1:])):
        C[row, [j - 1, j, j + 1]] = (-1.0 / da, 1.0 / da + 1.0 / db, -1.0 / db)
    C[3, [m - 2, m - 1]] = (-1.0, 1.0)
    kkt = np.block([[A.T @ A, C.T], [C, np.zeros((4, 4))]])
    rhs = np.concatenate([A.T @ values.reshape(-1), np.zeros(4)])
    z = np.linalg.solve(kkt, rhs)[:m]
    return np.stack([z[p * n : p * n + n + 1] for p in range(3)])


def curve(control: np.ndarray, *, start_s: float, seat_off_s: float, standing_s: float):
    """The composite curve of (3, n + 1) control values on a rise's clock (uniform control
    times per phase; the third phase settles for SETTLE_S after standing)."""
    n = control.shape[1] - 1
    spans = ((start_s, seat_off_s), (seat_off_s, standing_s), (standing_s, standing_s + SETTLE_S))
    segs = [BezierSegment(times=np.linspace(a, b, n + 1), values=control[k])
            for k, (a, b) in enumerate(spans)]  # fmt: skip
    return CompositeCurve(segments=tuple(segs))


#: the shortest phase a duration model may give [s]: below the shortest phase measured on a
#: real rise (OpenCap sts1: rise start -> seat-off 0.18 s; docs/predict.md); a model below it
#: (a negative intercept, a slope extrapolated far beyond the cohort's chairs) is refused
#: rather than clamped
MIN_PHASE_S = 0.1
#: the chair fit of a template JSON written before the option (those were fitted at the start)
LEGACY_CHAIR_FIT = "start"
#: the head path of a template JSON written before the option
LEGACY_HEAD_PATH = "template"


def _check_head_path(head_path: str) -> None:
    if head_path not in HEAD_PATHS:
        raise ValueError(f"head_path must be one of {', '.join(HEAD_PATHS)}, got {head_path!r}")


def _check_chair_fit(chair_fit: str) -> None:
    if chair_fit not in CHAIR_FITS:
        raise ValueError(f"chair_fit must be one of {', '.join(CHAIR_FITS)}, got {chair_fit!r}")


@dataclass(frozen=True, kw_only=True)
class DurationModel:
    """Phase durations d = intercept + slope x (chair height / leg length) [s], per phase.

    ``method`` (DURATION_MODELS): ``median`` the median over subjects of each subject's
    mean durations (slope 0); ``linear`` least squares over the rises; ``subject_linear``
    least squares over the subjects' means (each subject weighs once); ``theil_sen``
    the Theil-Sen line through the subjects' means (robust to one slow subject). A slope
    is fitted with at least three subjects spanning MIN_FEATURE_SPREAD, else the
    subjects' mean (``fitted_slope`` False).
    """

    intercept_s: tuple[float, float]
    slope_s: tuple[float, float]
    rmse_s: tuple[float, float]
    n: int
    fitted_slope: bool
    method: str = "linear"

    def predict(self, *, chair_height_m: float, leg_length_m: float) -> tuple[float, float]:
        """The two phase durations at this chair and leg [s].

        Raises
        ------
        ValueError : a phase shorter than MIN_PHASE_S (or not finite), naming the phase: a
            model that gives it cannot time a sit-to-stand there (it used to be clamped to
            MIN_PHASE_S silently)
        """
        f = chair_feature(chair_height_m, leg_length_m)
        out = tuple(a + b * f for a, b in zip(self.intercept_s, self.slope_s, strict=True))
        phases = ("rise start -> seat-off", "seat-off -> standing")
        for k, (d, a, b) in enumerate(zip(out, self.intercept_s, self.slope_s, strict=True)):
            if not (np.isfinite(d) and d >= MIN_PHASE_S):
                raise ValueError(
                    f"durations ({self.method}): phase {k + 1} ({phases[k]}) lasts "
                    f"{a:.4g} + {b:.4g} x {f:.3f} = {d:.3f} s at chair height / leg length "
                    f"{chair_height_m:.3f} / {leg_length_m:.3f} m; a phase must last at "
                    f"least {MIN_PHASE_S:g} s"
                )
        return out

    def to_json_dict(self) -> dict:
        return {
            "method": self.method,
            "feature": "chair_height_m / (l2 + l3)",
            "phases": ["rise start -> seat-off", "seat-off -> standing"],
            "intercept_s": list(self.intercept_s), "slope_s": list(self.slope_s),
            "rmse_s": list(self.rmse_s), "n": self.n, "fitted_slope": self.fitted_slope,
        }  # fmt: skip

    @classmethod
    def from_json_dict(cls, d: dict) -> DurationModel:
        return cls(intercept_s=tuple(d["intercept_s"]), slope_s=tuple(d["slope_s"]),
                   rmse_s=tuple(d["rmse_s"]), n=int(d["n"]),
                   fitted_slope=bool(d["fitted_slope"]),
                   method=str(d.get("method", "linear")))  # fmt: skip


def fit_durations(rises: list[MeasuredRise], method: str = DEFAULT_DURATIONS) -> DurationModel:
    """The phase-duration model of ``rises`` by ``method`` (DURATION_MODELS).

    Raises
    ------
    ValueError : unknown method
    """
    if method not in DURATION_MODELS:
        raise ValueError(f"durations must be one of {DURATION_MODELS}, got {method!r}")
    f = np.array([chair_feature(r.chair_height_m, r.leg_length_m) for r in rises])
    d = np.array([r.durations_s for r in rises])
    subj = np.array([r.subject for r in rises])
    names = list(dict.fromkeys(subj))
    f_s = np.array([f[subj == s].mean() for s in names])
    d_s = np.array([d[subj == s].mean(axis=0) for s in names])
    # a slope needs three subjects: two give a line through their means, whatever their
    # speeds owe to the chair (with the trials of one subject the feature does not vary)
    fitted = (method != "median" and len(names) >= 3
              and float(np.ptp(f)) >= MIN_FEATURE_SPREAD)  # fmt: skip
    icpt, slope, rmse = [], [], []
    for k in range(2):
        if method == "median":
            a, b = float(np.median(d_s[:, k])), 0.0
        elif not fitted:
            a, b = float(d_s[:, k].mean()), 0.0
        elif method == "linear":
            b, a = np.polyfit(f, d[:, k], 1)
        elif method == "subject_linear":
            b, a = np.polyfit(f_s, d_s[:, k], 1)
        else:
            from scipy.stats import theilslopes

            b, a, _, _ = theilslopes(d_s[:, k], f_s)
        icpt.append(float(a))
        slope.append(float(b))
        rmse.append(float(np.sqrt(np.mean((a + b * f - d[:, k]) ** 2))))
    return DurationModel(intercept_s=tuple(icpt), slope_s=tuple(slope), rmse_s=tuple(rmse),
                         n=len(rises), fitted_slope=fitted, method=method)  # fmt: skip


def cop_outside_fraction_of(rise: MeasuredRise) -> float | None:
    """Fraction of the loaded samples of a measured rise (start -> standing + SETTLE_S) with
    the floor COP its motion implies through its model and chair law off the foot (default
    ``VerdictLimits`` support): the cohort's own balance, the tolerance of a prediction's."""
    if rise.contact is None:
        return None
    lim = VerdictLimits()
    sel = (rise.t >= rise.start_s) & (rise.t <= rise.standing_s + SETTLE_S)
    law = gaussian_from_json(rise.contact)
    if law.geometry is None and rise.model.contact_geometry is None:
        return None
    q, dq, ddq = rise.q[sel], rise.dq[sel], rise.ddq[sel]
    F = np.stack(law.forces(rise.model, q, dq), axis=-1)
    g = ground_reaction(rise.model, q, dq, ddq, F)
    support = foot_support(rise.model, float(q[0, 0]), heel_behind_ankle_m=lim.heel_behind_ankle_m,
                           toes_ahead_m=lim.toes_ahead_m)  # fmt: skip
    f = cop_outside_fraction(g, support, body_weight_N=rise.model.total_mass_kg * rise.model.g_m_s2,
                             min_load_bw=lim.cop_min_load_bw)  # fmt: skip
    return None if np.isnan(f) else float(f)


def _mean_contact(rises: list[MeasuredRise]) -> dict | None:
    """The chair law per N of body weight: the subject's law nearest (RMS over its fitted
    range, both directions) to the mean over subjects of F(ratio) / (m g). A measured law
    rather than a refit of the mean: a gauss5 refit extrapolates wildly outside its range."""
    laws = [(r.contact, r.mass_kg * r.model.g_m_s2, r.subject) for r in rises if r.contact]
    if not laws:
        return None

    def curves(c, w):
        out = []
        for key in ("vertical", "horizontal"):
            lo, hi = c[key].get("fitted_range") or (0.0, 1.0)
            x = np.linspace(float(lo), min(float(hi), 0.999), 100)
            out.append(gauss5(x, np.asarray(c[key]["a_N"], float) / w, c[key]["b"], c[key]["c"]))
        return np.concatenate(out)

    all_curves = np.array([curves(c, w) for c, w, _ in laws])
    mean = all_curves.mean(axis=0)
    k = int(np.argmin(np.sqrt(np.mean((all_curves - mean) ** 2, axis=1))))
    c, w, subject = laws[k]
    out = {
        "from_subject": subject,
        "choice": "the law nearest the cohort's mean per body weight",
        "eta_seated": float((c.get("contact_geometry") or {}).get("eta_seated", 0.5)),
    }
    for key in ("vertical", "horizontal"):
        out[key] = {
            "a_per_bw": [float(v) / w for v in c[key]["a_N"]],
            "b": [float(v) for v in c[key]["b"]],
            "c": [float(v) for v in c[key]["c"]],
        }
    return out


def cohort_of(sources: tuple[dict, ...]) -> dict:
    """What a template's rises are: its subjects (rises each) and conditions (rises, subjects,
    mean rise duration [s]); sources without a condition (templates before issue 31) count
    as "normal"."""
    subjects: dict[str, int] = {}
    conditions: dict[str, dict] = {}
    for s in sources:
        subjects[s["subject"]] = subjects.get(s["subject"], 0) + 1
        c = conditions.setdefault(s.get("condition", "normal"), {"n_rises": 0, "subjects": [],
                                                                 "durations": []})  # fmt: skip
        c["n_rises"] += 1
        if s["subject"] not in c["subjects"]:
            c["subjects"].append(s["subject"])
        c["durations"].append(sum(s["durations_s"]))
    for c in conditions.values():
        c["rise_duration_s_mean"] = float(np.mean(c.pop("durations")))
    return {"n_rises": len(sources), "subjects": subjects, "conditions": conditions}


@dataclass(frozen=True, kw_only=True)
class Template:
    """A cohort's rise template (the JSON of ``sts template``).

    Attributes
    ----------
    scaling : "none" | "height" | "leg": what the head position is divided by
    degree : Bezier degree of each phase
    mean, std : control values per variable, (3, degree + 1) each (head position in scale
        lengths, angles in rad); std is the between-subject SD (0 with one subject)
    durations : DurationModel
    seated : hip height above the seat per scale length: mean, std
    body : BodyRatios
    contact : chair law per N of body weight ({"vertical", "horizontal": a_per_bw, b, c;
        "eta_seated"}), or None
    balance : the measured rises' COP off the foot (``cop_outside_fraction_of``): mean and max
        over rises, None without chair laws
    sources : the rises used (subject, trial, height, mass, chair, durations)
    scaling_selection : the cross-validation that chose ``scaling``, or None
    chair_fit : how its predictions fit the chair (``CHAIR_FITS``); templates written before
        the option are ``LEGACY_CHAIR_FIT``
    timing : the rise duration's model of the clinic's timing inputs (``timing.fit_timing``),
        or None (no trial with two rises; templates written before issue 31)
    head_path : what its predictions' head reference is made of (``HEAD_PATHS``); templates
        written before the option are ``LEGACY_HEAD_PATH``
    """

    scaling: str
    degree: int
    mean: dict[str, np.ndarray]
    std: dict[str, np.ndarray]
    durations: DurationModel
    seated: dict[str, float]
    body: BodyRatios
    contact: dict | None
    balance: dict | None
    sources: tuple[dict, ...]
    scaling_selection: dict | None = None
    chair_fit: str = DEFAULT_CHAIR_FIT
    timing: TimingModel | None = None
    head_path: str = DEFAULT_HEAD_PATH

    def __post_init__(self) -> None:
        _check_chair_fit(self.chair_fit)
        _check_head_path(self.head_path)
        if self.chair_fit == "seat_off" and "hip_above_seat_at_seat_off_mean" not in self.seated:
            raise ValueError("chair_fit seat_off needs seated.hip_above_seat_at_seat_off_mean")

    def to_json_dict(self) -> dict:
        return {
            "kind": TEMPLATE_KIND,
            "scaling": self.scaling,
            "degree": self.degree,
            "time_normalisation": "three phases, rise start -> seat-off -> standing -> "
            f"standing + {SETTLE_S} s, u in [0, 1] each",
            "variables": {
                v: {
                    "unit": "m / scale length" if v in POSITION_VARIABLES else "rad",
                    "control_mean": self.mean[v].tolist(),
                    "control_std": self.std[v].tolist(),
                }
                for v in VARIABLES
            },  # fmt: skip
            "durations": self.durations.to_json_dict(),
            "seated": dict(self.seated),
            "body": self.body.to_json_dict(),
            "contact": self.contact,
            "balance": self.balance,
            "sources": list(self.sources),
            "cohort": cohort_of(self.sources),
            "scaling_selection": self.scaling_selection,
            "chair_fit": self.chair_fit,
            "head_path": self.head_path,
            "timing": None if self.timing is None else self.timing.to_json_dict(),
        }

    @classmethod
    def from_json_dict(cls, d: dict) -> Template:
        if d.get("kind") != TEMPLATE_KIND:
            raise ValueError(f"not a rise template (kind {d.get('kind')!r})")
        var = d["variables"]
        return cls(
            scaling=str(d["scaling"]), degree=int(d["degree"]),
            mean={v: np.asarray(var[v]["control_mean"], float) for v in VARIABLES},
            std={v: np.asarray(var[v]["control_std"], float) for v in VARIABLES},
            durations=DurationModel.from_json_dict(d["durations"]),
            seated={k: float(v) for k, v in d["seated"].items()},
            body=BodyRatios.from_json_dict(d["body"]), contact=d.get("contact"),
            balance=d.get("balance"), sources=tuple(d.get("sources", ())),
            scaling_selection=d.get("scaling_selection"),
            chair_fit=str(d.get("chair_fit", LEGACY_CHAIR_FIT)),
            timing=TimingModel.from_json_dict(d["timing"]) if d.get("timing") else None,
            head_path=str(d.get("head_path", LEGACY_HEAD_PATH)),
        )  # fmt: skip


def build_template(
    rises: list[MeasuredRise],
    *,
    scaling: str = "height",
    degree: int = DEFAULT_DEGREE,
    durations: str = DEFAULT_DURATIONS,
    chair_fit: str = DEFAULT_CHAIR_FIT,
    head_path: str = DEFAULT_HEAD_PATH,
) -> Template:
    """The template of ``rises`` (one or more per subject; subjects weigh equally).

    Raises
    ------
    ValueError : no rises, unknown scaling, durations model, chair fit or head path, degree < 2
    """
    _check_chair_fit(chair_fit)
    _check_head_path(head_path)
    if not rises:
        raise ValueError("a template needs at least one rise")
    if degree < 2:
        raise ValueError(f"degree must be >= 2, got {degree}")
    scale_length(scaling, height_m=1.0, leg_length_m=1.0)
    by_subject: dict[str, list[MeasuredRise]] = {}
    for r in rises:
        by_subject.setdefault(r.subject, []).append(r)
    ctrl = {v: [] for v in VARIABLES}
    for group in by_subject.values():  # per subject: the mean of its rises' control values
        fits = [rise_variables(r, scaling) for r in group]
        for v in VARIABLES:
            ctrl[v].append(
                np.mean(
                    [
                        fit_phases(f[v], degree, r.durations_s)
                        for f, r in zip(fits, group, strict=True)
                    ],
                    axis=0,
                )
            )
    mean = {v: np.mean(ctrl[v], axis=0) for v in VARIABLES}
    std = {v: (np.std(ctrl[v], axis=0, ddof=1) if len(ctrl[v]) > 1 else np.zeros_like(mean[v]))
           for v in VARIABLES}  # fmt: skip
    seated = {}
    for key, when in (("hip_above_seat", "start_s"), ("hip_above_seat_at_seat_off", "seat_off_s")):
        above = []
        for r in rises:
            s = scale_length(scaling, height_m=r.height_m, leg_length_m=r.leg_length_m)
            hip_y = float(np.interp(getattr(r, when), r.t, r.hip[:, 1]))
            above.append((hip_y - r.chair_height_m) / s)
        seated[f"{key}_mean"] = float(np.mean(above))
        seated[f"{key}_std"] = float(np.std(above, ddof=1)) if len(above) > 1 else 0.0
    bodies = sorted({r.body for r in rises})
    if len(bodies) > 1:  # e.g. the thesis subject's Table 3.1 beside de Leva subjects
        log.info(
            "the rises' models mix bodies (%s): predicted bodies use the default %s",
            ", ".join(bodies),
            DEFAULT_BODY,
        )
        bodies = [DEFAULT_BODY]
    sexes, arms = sorted({r.sex for r in rises}), sorted({r.arms for r in rises})
    ratios = BodyRatios(
        length_per_height=tuple(float(np.mean([r.model.l[i] / r.height_m for r in rises]))
                                for i in range(4)),
        b_per_thigh=(float(np.mean([r.model.b_x_m / r.model.l[2] for r in rises])),
                     float(np.mean([r.model.b_y_m / r.model.l[2] for r in rises]))),
        body=bodies[0], sex=sexes[0] if len(sexes) == 1 else "unspecified",
        arms=arms[0] if len(arms) == 1 else DEFAULT_ARMS,
    )  # fmt: skip
    sources = tuple(
        {"subject": r.subject, "trial": r.trial, "rise": r.rise_index,
         "condition": r.condition, "height_m": r.height_m, "mass_kg": r.mass_kg,
         "chair_height_m": r.chair_height_m, "leg_length_m": r.leg_length_m,
         "durations_s": list(r.durations_s), "seat_off_rule": r.seat_off_rule}
        for r in rises
    )  # fmt: skip
    fr = [f for f in (cop_outside_fraction_of(r) for r in rises) if f is not None]
    balance = None if not fr else {
        "cop_outside_fraction_mean": float(np.mean(fr)), "cop_outside_fraction_max": max(fr),
        "n": len(fr), "support": "default VerdictLimits (heel 0.05 m behind the ankle, toes "
        "0.05 m ahead of the toe joint), loaded samples >= 0.25 body weight",
    }  # fmt: skip
    return Template(
        scaling=scaling, degree=degree, mean=mean, std=std,
        durations=fit_durations(rises, durations),
        seated=seated, body=ratios, contact=_mean_contact(rises), balance=balance,
        sources=sources, chair_fit=chair_fit, timing=fit_timing(rises), head_path=head_path,
    )  # fmt: skip
