"""Parametric sit-to-stand motion of the four-link model (momentum-transfer rise, thesis ch. 1).

Every link angle is the seated angle plus a sum of C3 smooth steps
(septic "smootherstep" polynomials, zero first to third derivative at both
ends), so angles, rates and accelerations are analytic and the jerk is
continuous:

    phi_i(t) = phi_i,sit + sum_k A_ik S7((t - t0_ik) / (t1_ik - t0_ik))

The rise is described on a normalised time ``u = (t - t_onset) / T_rise``:

* the legs (phi1..phi3) follow one fixed path in ``u`` up to the end of the
  unloading phase, so every trial of a subject passes through the same
  seat-off configuration (the contact geometry is a property of the subject,
  and seat-off is where the stretch ratio reaches 1: lambda = 1 and eta = 1
  coincide by construction; see docs/synth.md); per-trial variation of the
  legs enters only after ``u = U_LATE`` (final standing posture);
* the trunk (phi4) starts first (flexion-momentum phase: it flexes alone
  for the first 0.21 of the rise, as measured rises do; starting trunk and
  legs together needed trunk accelerations that pushed the ankle torques
  above published ranges), flexes forward and then extends, with a per-trial
  amplitude, and ends near the vertical;
* the feet rock by less than 2 degrees (heel lift around seat-off).

Seat-off is not decreed here: :mod:`sts_pipeline.synth` finds it as the first
time the stretch ratio of the model's contact geometry reaches 1.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sts_pipeline.signal import smoothstep7

#: Thesis 5.1 initial configuration (phi2 shank/ankle, phi3 thigh/knee, phi4 HAT/hip) [rad].
THESIS_PHI2_SIT = np.deg2rad(170.4704)
THESIS_PHI3_SIT = np.deg2rad(254.7995)
THESIS_PHI4_SIT = np.deg2rad(184.6103)

#: Normalised rise time after which per-trial variation of the legs may act.
U_LATE = 0.54


@dataclass(frozen=True)
class Step:
    """One smooth step of a link angle: ``amplitude_rad`` between ``u0`` and ``u1``.

    ``u0``, ``u1`` are normalised rise times (fractions of ``rise_s`` after the onset).
    """

    link: int
    amplitude_rad: float
    u0: float
    u1: float


@dataclass(frozen=True)
class RiseParameters:
    """Timing and amplitudes of one trial.

    Attributes
    ----------
    sit_s : quiet sitting before the onset of the rise [s]
    rise_s : duration of the rise, onset to standing posture reached [s]
    stand_s : quiet standing after the rise [s]
    trunk_flexion_rad : amplitude of the forward trunk step (phi4 decreases) [rad]
    trunk_final_rad : phi4 - pi when standing [rad]
    shank_final_rad : phi2 - pi when standing [rad]
    thigh_final_rad : phi3 - pi when standing [rad]
    """

    sit_s: float
    rise_s: float
    stand_s: float
    trunk_flexion_rad: float
    trunk_final_rad: float
    shank_final_rad: float
    thigh_final_rad: float

    @property
    def duration_s(self) -> float:
        return self.sit_s + self.rise_s + self.stand_s

    def to_json_dict(self) -> dict[str, float]:
        return {k: float(v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class LegPath:
    """The subject's fixed leg path up to ``U_LATE`` (shared by all trials).

    Windows are (u0, u1) in normalised rise time (u = 0: the first, trunk
    movement). The defaults were tuned on the thesis subject: the trunk flexes
    alone for the first 0.21 (flexion-momentum phase), seat-off (lambda = 1)
    falls at u ~ 0.50 shortly before peak trunk flexion (u ~ 0.57), and the
    per-side peak torques are inside published ranges (docs/synth.md).

    Attributes
    ----------
    shank_forward_rad : forward tilt of the shank during unloading (phi2 decreases) [rad]
    shank_u : window of the forward tilt
    thigh_lift_rad : thigh rotation that lifts the hip off the seat (phi3 decreases) [rad]
    thigh_u : window of the lift
    rock_rad : heel lift of the feet around seat-off (phi1 decreases) [rad]
    rock_u : window of the heel lift; it is undone over (``late_u``, ``rock_return_u1``)
    trunk_flexion_u : window of the forward trunk step
    trunk_extension_u : window of the trunk extension step
    late_u : end of the fixed leg path; per-trial leg variation starts here
    rock_return_u1 : end of the return of the heel lift
    legs_final_u1 : end of the legs' steps to the standing posture
    """

    shank_forward_rad: float = float(np.deg2rad(12.0))
    shank_u: tuple[float, float] = (0.21, 0.57)
    thigh_lift_rad: float = float(np.deg2rad(16.0))
    thigh_u: tuple[float, float] = (0.21, 0.57)
    rock_rad: float = float(np.deg2rad(1.2))
    rock_u: tuple[float, float] = (0.36, U_LATE)
    trunk_flexion_u: tuple[float, float] = (0.0, 0.61)
    trunk_extension_u: tuple[float, float] = (U_LATE, 1.0)
    late_u: float = U_LATE
    rock_return_u1: float = 0.87
    legs_final_u1: float = 0.93


@dataclass(frozen=True)
class Trajectory:
    """Sampled link angles and their derivatives.

    Attributes
    ----------
    time_s : (n,) [s]
    q : (n, 4) link angles [rad]
    dq : (n, 4) [rad/s]
    ddq : (n, 4) [rad/s^2]
    dddq : (n, 4) [rad/s^3]
    """

    time_s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    dddq: np.ndarray


@dataclass(frozen=True)
class RiseMotion:
    """A complete sit-still / rise / stand-still motion (analytic in time).

    Build with :func:`rise_motion`; evaluate with :meth:`sample`.
    """

    q_sit: np.ndarray
    steps: tuple[Step, ...]
    late_u: float
    onset_s: float
    rise_s: float
    duration_s: float

    def sample(self, time_s) -> Trajectory:
        """Angles, rates, accelerations and jerks at ``time_s`` (any 1-D array) [s]."""
        t = np.atleast_1d(np.asarray(time_s, dtype=float))
        n = t.shape[0]
        q = np.tile(self.q_sit, (n, 1))
        dq = np.zeros((n, 4))
        ddq = np.zeros((n, 4))
        dddq = np.zeros((n, 4))
        for st in self.steps:
            t0 = self.onset_s + st.u0 * self.rise_s
            span = (st.u1 - st.u0) * self.rise_s
            s, ds, dds, ddds = smoothstep7((t - t0) / span)
            q[:, st.link] += st.amplitude_rad * s
            dq[:, st.link] += st.amplitude_rad * ds / span
            ddq[:, st.link] += st.amplitude_rad * dds / span**2
            dddq[:, st.link] += st.amplitude_rad * ddds / span**3
        return Trajectory(time_s=t, q=q, dq=dq, ddq=ddq, dddq=dddq)

    @property
    def q_stand(self) -> np.ndarray:
        """Final standing configuration [rad]."""
        q = self.q_sit.copy()
        for st in self.steps:
            q[st.link] += st.amplitude_rad
        return q


def seated_configuration(
    *,
    ankle_height_m: float,
    foot_length_m: float,
    phi2=THESIS_PHI2_SIT,
    phi3=THESIS_PHI3_SIT,
    phi4=THESIS_PHI4_SIT,
) -> np.ndarray:
    """Seated link angles, phi1 from the ankle height by thesis eq. 3.1 [rad], shape (4,)."""
    phi1 = 1.5 * np.pi - np.arcsin(ankle_height_m / foot_length_m)
    return np.array([phi1, phi2, phi3, phi4], dtype=float)


def rise_motion(
    *, q_sit: np.ndarray, params: RiseParameters, leg_path: LegPath = LegPath()
) -> RiseMotion:
    """Compose the steps of one trial (see the module docstring for the phases).

    Parameters
    ----------
    q_sit : seated link angles, (4,) [rad]
    params : per-trial timing and amplitudes
    leg_path : the subject's fixed leg path

    Returns
    -------
    RiseMotion, with the onset at ``params.sit_s``.
    """
    q_sit = np.asarray(q_sit, dtype=float)
    lp = leg_path
    flex = params.trunk_flexion_rad
    stand = np.pi + np.array([0.0, params.shank_final_rad, params.thigh_final_rad, 0.0])
    steps = [
        # Legs: fixed path up to U_LATE (identical for all trials of a subject) ...
        Step(0, -lp.rock_rad, *lp.rock_u),
        Step(1, -lp.shank_forward_rad, *lp.shank_u),
        Step(2, -lp.thigh_lift_rad, *lp.thigh_u),
        # ... per-trial variation only after U_LATE (standing posture) ...
        Step(0, +lp.rock_rad, lp.late_u, lp.rock_return_u1),
        Step(1, stand[1] - (q_sit[1] - lp.shank_forward_rad), lp.late_u, lp.legs_final_u1),
        Step(2, stand[2] - (q_sit[2] - lp.thigh_lift_rad), lp.late_u, lp.legs_final_u1),
        # ... trunk: forward flexion, then extension to the standing lean.
        Step(3, -flex, *lp.trunk_flexion_u),
        Step(3, (np.pi + params.trunk_final_rad) - (q_sit[3] - flex), *lp.trunk_extension_u),
    ]
    return RiseMotion(
        q_sit=q_sit,
        steps=tuple(steps),
        late_u=lp.late_u,
        onset_s=params.sit_s,
        rise_s=params.rise_s,
        duration_s=params.duration_s,
    )


#: Entries of a designed rise (``sts_pipeline.synth.design``; angles in degrees).
DESIGN_PARAMETERS = (
    "trunk_flexion_end_u",
    "trunk_extension_start_u",
    "legs_final_u1",
    "trunk_flexion_deg",
    "trunk_extension_end_u",
    "shank_forward_deg",
    "thigh_lift_deg",
    "legs_start_u",
    "legs_end_u",
)


#: Entries of a rise fitted to the real rises (``design.py --target real``): the designed
#: rise's plus the nominal rise duration [s] (trials draw within ``rise_spread`` of it).
FIT_PARAMETERS = (*DESIGN_PARAMETERS, "rise_s")


def designed_leg_path(base: LegPath, entry: dict[str, float]) -> LegPath:
    """``base`` with the windows and amplitudes of a designed rise (``DESIGN_PARAMETERS``)."""
    legs1 = float(entry["legs_final_u1"])
    w0, w1 = float(entry["legs_start_u"]), float(entry["legs_end_u"])
    return replace(
        base,
        trunk_flexion_u=(0.0, float(entry["trunk_flexion_end_u"])),
        trunk_extension_u=(
            float(entry["trunk_extension_start_u"]),
            float(entry["trunk_extension_end_u"]),
        ),
        legs_final_u1=legs1,
        rock_return_u1=min(legs1, 0.95),
        shank_forward_rad=float(np.deg2rad(entry["shank_forward_deg"])),
        thigh_lift_rad=float(np.deg2rad(entry["thigh_lift_deg"])),
        shank_u=(w0, w1),
        thigh_u=(w0, w1),
        rock_u=(w0 + 0.15, base.late_u),
    )
