"""Synthetic subjects and the per-trial random draws of ``sts synth``.

Two cohorts of the same subject (the thesis's: 1.59 m, 48 kg, Table 3.1):

* ``thesis`` (default): five trials, seated 1.5-2.5 s, rise 2.1-2.7 s (first
  trunk movement to standing), standing 1.5-2.5 s, facing lab -Y (Vicon's
  usual walkway direction);
* ``ci``: two short trials (0.8 s seated, 2.4 s rise, 0.8 s standing, 4 s),
  facing lab +X so that the pipeline's facing detection is exercised.

The true chair-contact law is a gauss5 law (thesis eq. 3.7) shaped like
Tables 3.4 and 3.5 but smooth and bounded on the whole real line, and zero
(to 1e-4 N) at the ratio 1 where gauss5 cuts it (docs/synth.md gives the
fitted target shapes).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import numpy as np

from sts_pipeline.synth.body import THESIS_PROPORTIONS, lengths_from_height
from sts_pipeline.synth.motion import LegPath, RiseParameters, designed_leg_path
from sts_pipeline.synth_settings import MOTIONS

#: True vertical law F_by(lambda) [N]: a gauss5 fit (rms 0.1 N) to
#: 0.89 BW cos(pi/2 (lambda - 0.58) / 0.42) for lambda > 0.58 (0.89 BW below): seated
#: (lambda = 0.52) 0.89 body weight, and F_by -> 0 at lambda = 1 with a finite slope, so
#: seat-off (lambda = 1) is also where the force vanishes (docs/synth.md).
TRUE_VERTICAL_LAW: dict[str, list[float]] = {
    "a_N": [819.96, -572.328, 3.48529, 407.539, -332.762],
    "b": [0.271372, 0.284484, 0.623487, 0.609053, 1.29812],
    "c": [0.163403, 0.147251, 0.0633585, 0.35337, 0.294995],
}
#: True horizontal law F_bx(eta) [N]: ~6.4 N seated (eta = 0.5; thesis 3.2.3: COP shift
#: 0.007 m at 0.45 m seat height), peak ~23 N (5 % BW) near eta = 0.8, < 1e-4 N at eta = 1.
TRUE_HORIZONTAL_LAW: dict[str, list[float]] = {
    "a_N": [6.74207, 5.99633, 15.9047, 16.0016, 12.7992],
    "b": [0.362979, 0.591455, 0.700458, 0.786284, 0.85],
    "c": [0.167637, 0.107512, 0.0788269, 0.056241, 0.0394737],
}

#: Body mass the true laws above were made for (the thesis subject) [kg].
THESIS_MASS_KG = 48.0

#: Plug-in Gait raw markers written for every trial (arms crossed: no arm markers).
RAW_MARKERS: tuple[str, ...] = (
    "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK", "LSHO", "RSHO",
    "LASI", "RASI", "LPSI", "RPSI", "LTHI", "RTHI", "LKNE", "RKNE", "LTIB", "RTIB",
    "LANK", "RANK", "LHEE", "RHEE", "LTOE", "RTOE",
)  # fmt: skip
#: Plug-in Gait virtual outputs (joint centres and the head origin).
VIRTUAL_POINTS: tuple[str, ...] = ("LHJC", "RHJC", "LKJC", "RKJC", "LAJC", "RAJC", "HEDO")


@dataclass(frozen=True)
class NoiseLevels:
    """Measurement effects (docs/synth.md).

    Attributes
    ----------
    marker_noise_m : white noise per marker coordinate, standard deviation [m]
    sta_amplitude_m : soft-tissue artefact: motion-correlated displacement, per
        coordinate at most this (uniform draw per point, side and axis) [m]
    sta_drift_m : slow sinusoidal part of the artefact, amplitude [m]
    plate_force_noise_N : white noise per force channel, standard deviation [N]
    plate_moment_noise_Nm : white noise per moment channel, standard deviation [N m]
    plate_force_offset_N : residual offset per force channel after zeroing, at most [N]
    plate_moment_offset_Nm : residual offset per moment channel, at most [N m]
    marker_gaps : gaps per trial in unneeded skin markers, and as many short fillable
        ones in the knee joint centres (``markers.add_recording_faults``)
    dropout_marker : a marker lost in the second half of every trial (None: none)
    """

    marker_noise_m: float = 0.0005
    sta_amplitude_m: float = 0.004
    sta_drift_m: float = 0.001
    plate_force_noise_N: float = 1.5
    plate_moment_noise_Nm: float = 0.3
    plate_force_offset_N: float = 2.0
    plate_moment_offset_Nm: float = 0.5
    marker_gaps: int = 0
    dropout_marker: str | None = None


@dataclass(frozen=True)
class SubjectSpec:
    """A synthetic subject, its lab set-up and the ranges of its trial-to-trial variation.

    Lengths [m], masses [kg], angles [rad], durations [s]. Ranges are (low, high)
    of uniform draws. ``anthropometry`` names the true body's source
    (:mod:`sts_pipeline.synth.body`); ``body_seed`` seeds the person's draw around the
    source's means (``dumas_2007``; None: the means), fixed per subject so that the body
    does not change with ``--seed``. With ``ankle_height_m`` None (the thesis subject)
    the ankle height is solved from the seat and the thesis's seated angles; else the
    seated shank angle is solved from it (``sts_pipeline.synth._seated_pose``).
    ``seat_off_u``: the thigh lift is solved so that seat-off falls at this fraction of
    the rise (None: ``leg_path.thigh_lift_rad`` as given). ``plate_per_foot``: each foot
    on its own plate (2 right, 3 left) beside the chair plate 1. ``chair_plate``: ``floor``
    (the chair stands on plate 1 behind the foot plate, the thesis's set-up) or ``seat``
    (an instrumented seat: plate 1 is the seat's top, docs/synth.md "The seat and the
    chair plate").
    """

    name: str
    height_m: float = 1.59
    mass_kg: float = 48.0
    sex: str = "female"
    age_group: str = "young adult"
    anthropometry: str = "thesis"
    body_seed: int | None = None
    lengths_m: tuple[float, float, float, float] = (0.17, 0.3717, 0.3771, 0.7742)
    ankle_height_m: float | None = None
    seat_off_u: float | None = None
    plate_per_foot: bool = False
    chair_plate: str = "floor"
    b_x_m: float = 0.3156
    b_y_m: float = 0.0403
    g_m_s2: float = 9.81
    seat_height_m: float = 0.45
    stretch_length_m: float = 0.1388
    eta_seated: float = 0.5
    head_offset_m: float = 0.1536
    facing_lab: tuple[float, float, float] = (0.0, -1.0, 0.0)
    origin_lab_m: tuple[float, float, float] = (0.25, 0.9, 0.0)
    marker_rate_hz: float = 100.0
    analog_rate_hz: float = 1000.0
    default_trials: int = 5
    sit_s: tuple[float, float] = (1.5, 2.5)
    rise_s: tuple[float, float] = (2.1, 2.7)
    stand_s: tuple[float, float] = (1.5, 2.5)
    trunk_flexion_rad: tuple[float, float] = (float(np.deg2rad(39.0)), float(np.deg2rad(50.0)))
    trunk_final_rad: tuple[float, float] = (float(np.deg2rad(0.0)), float(np.deg2rad(2.0)))
    shank_final_rad: tuple[float, float] = (float(np.deg2rad(-5.0)), float(np.deg2rad(-3.0)))
    thigh_final_rad: tuple[float, float] = (float(np.deg2rad(-1.0)), float(np.deg2rad(1.0)))
    leg_path: LegPath = field(default_factory=LegPath)
    noise: NoiseLevels = field(default_factory=NoiseLevels)
    vertical_law: dict = field(default_factory=lambda: dict(TRUE_VERTICAL_LAW))
    horizontal_law: dict = field(default_factory=lambda: dict(TRUE_HORIZONTAL_LAW))

    def to_json_dict(self) -> dict:
        d = asdict(self)
        d["leg_path"] = {
            k: (list(v) if isinstance(v, tuple) else v) for k, v in d["leg_path"].items()
        }
        return d


#: The older adult's leg path: the trunk flexes alone for 0.30 of a longer rise (a longer
#: flexion-momentum phase), seat-off later in the rise (docs/synth.md, "Cohort").
OLDER_LEG_PATH = LegPath(
    shank_u=(0.30, 0.66),
    thigh_u=(0.30, 0.66),
    rock_u=(0.45, 0.62),
    trunk_flexion_u=(0.0, 0.68),
    trunk_extension_u=(0.62, 1.0),
    late_u=0.62,
)


def adult(
    name: str,
    *,
    sex: str,
    height_m: float,
    mass_kg: float,
    seat_height_m: float,
    shank_scale: float = 1.0,
    thigh_scale: float = 1.0,
    older: bool = False,
    body_seed: int,
    **options,
) -> SubjectSpec:
    """A Dumas (2007) adult scaled from the thesis subject's proportions (docs/synth.md).

    ``older``: the slow, strength-limited riser (longer rise and flexion-momentum phase,
    more trunk flexion). ``body_seed``: the person's draw of segment parameters
    (:func:`sts_pipeline.synth.dumas.draw_body`). ``options``: any other
    :class:`SubjectSpec` field.
    """
    lengths, a = lengths_from_height(height_m, shank_scale=shank_scale, thigh_scale=thigh_scale)
    p = THESIS_PROPORTIONS
    timing = (
        {
            "rise_s": (3.3, 4.0),
            "trunk_flexion_rad": (float(np.deg2rad(50.0)), float(np.deg2rad(58.0))),
            "leg_path": OLDER_LEG_PATH,
            "seat_off_u": 0.57,
            "age_group": "older adult",
        }
        if older
        else {"seat_off_u": 0.50}
    )
    scale = mass_kg / THESIS_MASS_KG  # the chair law carries the same share of body weight
    laws = {
        key: {**law, "a_N": [scale * v for v in law["a_N"]]}
        for key, law in (
            ("vertical_law", TRUE_VERTICAL_LAW),
            ("horizontal_law", TRUE_HORIZONTAL_LAW),
        )
    }
    return SubjectSpec(
        name=name,
        sex=sex,
        height_m=height_m,
        mass_kg=mass_kg,
        anthropometry="dumas_2007",
        body_seed=int(body_seed),
        lengths_m=tuple(float(v) for v in lengths),
        ankle_height_m=a,
        b_x_m=p["b_x"] * lengths[2],
        b_y_m=p["b_y"] * lengths[2],
        head_offset_m=p["head_offset"] * height_m,
        seat_height_m=seat_height_m,
        **{"noise": NoiseLevels(marker_gaps=2), **timing, **laws, **options},
    )


SUBJECTS: dict[str, SubjectSpec] = {
    "thesis": SubjectSpec(name="thesis", rise_s=(2.3, 2.8)),
    "ci": SubjectSpec(
        name="ci",
        facing_lab=(1.0, 0.0, 0.0),
        origin_lab_m=(-0.4, 0.3, 0.0),
        default_trials=2,
        sit_s=(0.8, 0.8),
        rise_s=(2.4, 2.4),
        stand_s=(0.8, 0.8),
    ),
    "f153": adult(
        "f153", body_seed=153, sex="female", height_m=1.53, mass_kg=46.0, seat_height_m=0.42,
        shank_scale=0.98, rise_s=(2.0, 2.6), default_trials=4,
        facing_lab=(1.0, 0.0, 0.0), origin_lab_m=(-0.3, 0.5, 0.0),
    ),
    "m178": adult(
        "m178", body_seed=178, sex="male", height_m=1.78, mass_kg=77.0, seat_height_m=0.46,
        thigh_scale=1.02, rise_s=(1.9, 2.4), default_trials=4, chair_plate="seat",
        noise=NoiseLevels(marker_gaps=2, dropout_marker="RBAK"),
    ),
    "f170": adult(
        "f170", body_seed=170, sex="female", height_m=1.70, mass_kg=68.0, seat_height_m=0.47,
        shank_scale=1.02, thigh_scale=0.98, rise_s=(2.1, 2.6), default_trials=3,
        facing_lab=(-1.0, 0.0, 0.0), origin_lab_m=(0.6, -0.2, 0.0), plate_per_foot=True,
        chair_plate="seat",
    ),
    "m193": adult(
        "m193", body_seed=193, sex="male", height_m=1.93, mass_kg=108.0, seat_height_m=0.50,
        rise_s=(2.2, 2.8), default_trials=3, chair_plate="seat",
    ),
    "o168": adult(
        "o168", body_seed=168, sex="male", height_m=1.68, mass_kg=81.0, seat_height_m=0.44,
        older=True, default_trials=3, facing_lab=(0.0, 1.0, 0.0), origin_lab_m=(0.1, -0.8, 0.0),
        chair_plate="seat",
    ),
}  # fmt: skip


#: Designed rises (``python -m sts_pipeline.synth.design NAME``, docs/synth.md, "Motion
#: design"): the leg path and trunk timing that keep every trial's feet COP on the foot.
DESIGNED: dict[str, dict[str, float]] = {
    "thesis": {
        "trunk_flexion_end_u": 0.6426,
        "trunk_extension_start_u": 0.5514,
        "legs_final_u1": 0.9831,
        "trunk_flexion_deg": 30.0,
        "trunk_extension_end_u": 0.9978,
        "shank_forward_deg": 8.1069,
        "thigh_lift_deg": 21.6735,
        "legs_start_u": 0.2551,
        "legs_end_u": 0.72,
    },
    "f153": {  # re-designed for the Dumas body with a 25 mm margin (docs/synth.md)
        "trunk_flexion_end_u": 0.654,
        "trunk_extension_start_u": 0.5947,
        "legs_final_u1": 0.9729,
        "trunk_flexion_deg": 34.6735,
        "trunk_extension_end_u": 0.9753,
        "shank_forward_deg": 6.4338,
        "thigh_lift_deg": 20.3174,
        "legs_start_u": 0.2146,
        "legs_end_u": 0.7272,
    },
    "m178": {
        "trunk_flexion_end_u": 0.665,
        "trunk_extension_start_u": 0.573,
        "legs_final_u1": 0.9947,
        "trunk_flexion_deg": 30.2134,
        "trunk_extension_end_u": 0.9991,
        "shank_forward_deg": 6.2832,
        "thigh_lift_deg": 21.5736,
        "legs_start_u": 0.2183,
        "legs_end_u": 0.7267,
    },
    "f170": {
        "trunk_flexion_end_u": 0.669,
        "trunk_extension_start_u": 0.571,
        "legs_final_u1": 0.996,
        "trunk_flexion_deg": 31.0,
        "trunk_extension_end_u": 1.0,
        "shank_forward_deg": 6.255,
        "thigh_lift_deg": 21.415,
        "legs_start_u": 0.218,
        "legs_end_u": 0.726,
    },
    "m193": {
        "trunk_flexion_end_u": 0.669,
        "trunk_extension_start_u": 0.571,
        "legs_final_u1": 0.996,
        "trunk_flexion_deg": 31.0,
        "trunk_extension_end_u": 1.0,
        "shank_forward_deg": 6.255,
        "thigh_lift_deg": 21.534,
        "legs_start_u": 0.218,
        "legs_end_u": 0.726,
    },
    "o168": {
        "trunk_flexion_end_u": 0.7828,
        "trunk_extension_start_u": 0.64,
        "legs_final_u1": 0.9735,
        "trunk_flexion_deg": 40.976,
        "trunk_extension_end_u": 0.9996,
        "shank_forward_deg": 8.607,
        "thigh_lift_deg": 20.9117,
        "legs_start_u": 0.3379,
        "legs_end_u": 0.7296,
    },
}
DESIGNED["ci"] = DESIGNED["thesis"]  # the same body and seat
#: Half-width of the trunk-flexion draw around the designed amplitude [deg].
FLEXION_HALF_RANGE_DEG = 3.0


def _designed(spec: SubjectSpec) -> SubjectSpec:
    entry = DESIGNED.get(spec.name)
    return spec if entry is None else _with_design(spec, entry)


def _with_design(spec: SubjectSpec, entry: dict) -> SubjectSpec:
    """``spec`` with a stored design's leg path and trunk flexion (``DESIGNED``, ``FITTED``)."""
    flex = float(entry["trunk_flexion_deg"])
    return replace(
        spec,
        leg_path=designed_leg_path(spec.leg_path, entry),
        trunk_flexion_rad=(
            float(np.deg2rad(flex - FLEXION_HALF_RANGE_DEG)),
            float(np.deg2rad(flex + FLEXION_HALF_RANGE_DEG)),
        ),
        seat_off_u=None,
    )


#: The subjects' specifications before any design (``design.py`` starts from them).
BASE_SUBJECTS = SUBJECTS
SUBJECTS = {name: _designed(spec) for name, spec in BASE_SUBJECTS.items()}

#: Rises fitted to the real rises (``python -m sts_pipeline.synth.design NAME --target real``,
#: docs/synth.md, "Motion design"): the designed rise's parameters fitted to the real rises'
#: phase durations, peak trunk flexion and link-angle curves (``real_rises.json``, the
#: condition ``FITTED_TARGET``) under the same physics constraints, plus the range of the
#: trials' rise durations [s] (the nominal one within the real rises' spread). A subject
#: not here keeps its designed rise with ``--motion real`` (docs/synth.md names why).
FITTED: dict[str, dict[str, float]] = {
    # f170: --start 0.8307,0.6223,0.9999,22.0613,0.9766,4.5492,21.1152,0.203,0.7607,1.4212
    # --maxiter 2500 (its fit from FIT_START; cost 299.2, 4338 evaluations)
    "f170": {
        "trunk_flexion_end_u": 0.7355,
        "trunk_extension_start_u": 0.6102,
        "legs_final_u1": 0.9987,
        "trunk_flexion_deg": 23.9722,
        "trunk_extension_end_u": 0.98,
        "shank_forward_deg": 4.4052,
        "thigh_lift_deg": 22.2423,
        "legs_start_u": 0.1785,
        "legs_end_u": 0.8,
        "rise_lo_s": 1.5418,
        "rise_hi_s": 1.9026,
    },
    # f153: --start 0.8223,0.6164,0.9737,25.4485,0.9437,5.8491,21.9666,0.2656,0.7139,1.4126
    # --maxiter 2500 (its fit from FIT_START; cost 249.8, 3918 evaluations)
    "f153": {
        "trunk_flexion_end_u": 0.8695,
        "trunk_extension_start_u": 0.581,
        "legs_final_u1": 0.9999,
        "trunk_flexion_deg": 36.3103,
        "trunk_extension_end_u": 0.9982,
        "shank_forward_deg": 5.5948,
        "thigh_lift_deg": 20.8169,
        "legs_start_u": 0.266,
        "legs_end_u": 0.7036,
        "rise_lo_s": 1.501,
        "rise_hi_s": 1.8522,
    },
    # m193: --start 0.866,0.5969,0.9948,20.4284,0.9866,4.1007,22.7123,0.2179,0.7657,1.3962
    # --maxiter 2500 (its fit from FIT_START; cost 349.7, 4228 evaluations)
    "m193": {
        "trunk_flexion_end_u": 0.854,
        "trunk_extension_start_u": 0.5879,
        "legs_final_u1": 1.0,
        "trunk_flexion_deg": 21.7817,
        "trunk_extension_end_u": 0.9904,
        "shank_forward_deg": 3.9204,
        "thigh_lift_deg": 22.543,
        "legs_start_u": 0.1883,
        "legs_end_u": 0.7909,
        "rise_lo_s": 1.5894,
        "rise_hi_s": 1.9612,
    },
}
#: The real condition each subject's rise is fitted to (default ``normal``): the slow,
#: strength-limited older riser to the real rises asked for with weak legs.
FITTED_TARGET: dict[str, str] = {"o168": "weak_legs"}


def fitted_rise_range(rise_s: float, spread: float) -> tuple[float, float]:
    """Trials' rise durations: ``rise_s`` (1 -+ ``spread``) [s]."""
    return float(rise_s * (1.0 - spread)), float(rise_s * (1.0 + spread))


def _fitted(spec: SubjectSpec) -> SubjectSpec:
    entry = FITTED.get(spec.name)
    if entry is None:
        return _designed(spec)
    fitted = _with_design(spec, entry)
    return replace(fitted, rise_s=(float(entry["rise_lo_s"]), float(entry["rise_hi_s"])))


#: The subjects with ``--motion real``: fitted where ``FITTED`` has them, else designed.
FITTED_SUBJECTS = {name: _fitted(spec) for name, spec in BASE_SUBJECTS.items()}


def subject_specs(motion: str = "designed") -> dict[str, SubjectSpec]:
    """The built-in subjects with the designed (default) or the fitted (``real``) rises."""
    if motion not in MOTIONS:
        raise ValueError(f"motion must be one of {', '.join(MOTIONS)}, got {motion!r}")
    return SUBJECTS if motion == "designed" else FITTED_SUBJECTS


def draw_trial(spec: SubjectSpec, rng: np.random.Generator) -> RiseParameters:
    """Draw one trial's timing and amplitudes (uniform within the subject's ranges)."""

    def u(bounds: tuple[float, float]) -> float:
        lo, hi = bounds
        return float(lo if hi == lo else rng.uniform(lo, hi))

    return RiseParameters(
        sit_s=u(spec.sit_s),
        rise_s=u(spec.rise_s),
        stand_s=u(spec.stand_s),
        trunk_flexion_rad=u(spec.trunk_flexion_rad),
        trunk_final_rad=u(spec.trunk_final_rad),
        shank_final_rad=u(spec.shank_final_rad),
        thigh_final_rad=u(spec.thigh_final_rad),
    )


def with_duration(params: RiseParameters, duration_s: float) -> RiseParameters:
    """Rescale the quiet phases so that the trial lasts ``duration_s`` [s].

    The seated/standing ratio of the draw is kept; the rise is unchanged.
    """
    quiet = duration_s - params.rise_s
    share = params.sit_s / (params.sit_s + params.stand_s)
    return replace(params, sit_s=quiet * share, stand_s=quiet * (1.0 - share))


def trial_generators(seed: int, n_trials: int) -> list[np.random.Generator]:
    """One independent generator per trial, from ``numpy.random.SeedSequence(seed)``.

    Trial k's draws do not depend on how many trials are generated.
    """
    children = np.random.SeedSequence(int(seed)).spawn(int(n_trials))
    return [np.random.default_rng(c) for c in children]
