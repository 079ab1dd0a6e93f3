"""The ground reaction a simulated motion implies, and the foot's support on the floor.

Whole-body Newton-Euler through the model core: the floor force is the total external
force minus the chair force, ``F_feet = M (a_com - g_vec) - F_chair``; its moment about
the toe joint (the K0 origin, on the floor) is the toe torque of the inverse dynamics,
``tau_toe = sum(Gamma)`` (``FourLinkModel.joint_torques``), which for a fixed foot is the
torque that holds it; the centre of pressure on the floor is ``COPx = Mz / Fy``.

Columns are named like the foot plate's in the sagittal table (``feet_Fx_N`` ...), so a
simulated and a measured reaction compare column by column.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Below this vertical floor force [fraction of body weight] the COP is not defined.
MIN_FY_FRACTION_BW = 0.05


@dataclass(frozen=True)
class GroundReaction:
    """Floor reaction on the body in K0 (both feet), one row per sample.

    Attributes
    ----------
    Fx_N, Fy_N : force, (n,) [N]
    Mz_Nm : its moment about the toe joint (K0 origin), counter-clockwise positive [N m]
    COPx_m : centre of pressure on the floor, Mz / Fy; NaN where Fy < MIN_FY_FRACTION_BW of
        body weight (n,) [m]
    """

    Fx_N: np.ndarray
    Fy_N: np.ndarray
    Mz_Nm: np.ndarray
    COPx_m: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        return {
            "feet_Fx_N": self.Fx_N,
            "feet_Fy_N": self.Fy_N,
            "feet_Mz_Nm": self.Mz_Nm,
            "feet_COPx_m": self.COPx_m,
        }


def ground_reaction(model, q, dq, ddq, chair_force: np.ndarray) -> GroundReaction:
    """The floor reaction implied by a motion of the four-link model and its chair force.

    Parameters
    ----------
    model : FourLinkModel (four-link; a fixed-foot motion is given in full coordinates
        with phi1 constant and its rates zero)
    q, dq, ddq : link angles, rates, accelerations, shape (n, 4) [rad, rad/s, rad/s^2]
    chair_force : chair reaction on the body (F_bx, F_by), shape (n, 2) [N]
    """
    full = model.without_fixed_foot() if model.fixed_foot else model
    F_chair = np.asarray(chair_force, dtype=float)
    F = full.whole_body_external_force(q, dq, ddq) - F_chair
    gamma = full.inverse_dynamics(q, dq, ddq, F_chair[:, 0], F_chair[:, 1])
    mz = full.joint_torques(gamma)[:, 3]
    weight = full.total_mass_kg * full.g_m_s2
    fy = F[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        cop = np.where(fy >= MIN_FY_FRACTION_BW * weight, mz / fy, np.nan)
    return GroundReaction(Fx_N=F[:, 0], Fy_N=fy, Mz_Nm=mz, COPx_m=cop)


def foot_support(
    model, phi1_rad: float, *, heel_behind_ankle_m: float, toes_ahead_m: float
) -> tuple[float, float]:
    """The foot's extent on the floor (heel x, toe x) in K0 [m].

    The toe end lies ``toes_ahead_m`` ahead of the toe joint (x = 0; the toes reach beyond
    the joint the model's foot pivots about); the heel end lies ``heel_behind_ankle_m``
    behind the ankle's position at foot angle ``phi1_rad`` (the foot flat at the start of
    the run).
    """
    ankle_x = float(model.l[0] * np.sin(phi1_rad))
    return ankle_x - heel_behind_ankle_m, float(toes_ahead_m)


def cop_outside_fraction(
    ground: GroundReaction,
    support: tuple[float, float],
    *,
    body_weight_N: float,
    min_load_bw: float = MIN_FY_FRACTION_BW,
) -> float:
    """Fraction of the loaded samples on which the COP leaves the support.

    A sample is loaded when the feet carry at least ``min_load_bw`` of body weight (while
    seated the chair carries most of it, and a small error of the modelled chair moment
    moves the COP of a light foot load by metres); a floor that pulls (``Fy`` below
    -MIN_FY_FRACTION_BW of body weight) counts as loaded and outside. NaN when no sample
    is loaded.
    """
    heel, toe = support
    fy, cop = ground.Fy_N, ground.COPx_m
    pulling = fy < -MIN_FY_FRACTION_BW * body_weight_N
    loaded = np.isfinite(cop) & (fy >= min_load_bw * body_weight_N)
    outside = loaded & ((cop < heel) | (cop > toe))
    n = int(np.sum(loaded | pulling))
    return float(np.sum(outside | pulling) / n) if n else float("nan")
