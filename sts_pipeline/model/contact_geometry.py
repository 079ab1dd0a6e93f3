"""Chair-contact geometry as data: the reference lengths L, R, x_ref and their calibration.

The thesis gives no formula for the deformed lengths l and r; the project's one
definition (docs/contracts.md, "Contact geometry") is this module's
``ContactGeometry`` with the ratios of :mod:`sts_pipeline.model.contact_ratios`:

* force application points on the thigh (eq. 3.2): ``P_x`` at distance ``b_x``
  from the hip along link 3 (carries F_bx), ``P_y`` at distance ``b_y`` from the
  hip (carries F_by);
* ``lambda = l / L`` with ``l = y(P_y) - seat_height`` and ``L`` the mean of
  ``l`` at seat-off over the subject's trials;
* ``eta = (x(P_x) - x_ref) / R`` with ``R = (x_so - x_sit) / (1 - eta_seated)``
  and ``x_ref = x_so - R``, so that quiet sitting is ``eta = eta_seated`` and
  seat-off is ``eta = 1``.

This module imports nothing of the model core (``fourlink`` imports it for the
model's ``contact_geometry`` field); ``calibrate_geometry`` needs only a model's
``chair_points``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


class ChairPointModel(Protocol):
    """What ``calibrate_geometry`` needs of a model (``FourLinkModel`` is one)."""

    def chair_points(self, q) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class ContactGeometry:
    """Reference lengths of the chair contact (docs/contracts.md, "Contact geometry").

    Attributes
    ----------
    seat_height_m : seat surface height above the floor h_seat [m]
    L_m : l = y(P_y) - h_seat at seat-off (mean over trials) [m]
    R_m : horizontal reference length, (x_so - x_sit) / (1 - eta_seated) [m]
    x_ref_m : x(P_x) at which eta = 0, x_so - R [m]
    eta_seated : displacement ratio assigned to quiet sitting [-]
    """

    seat_height_m: float
    L_m: float
    R_m: float
    x_ref_m: float
    eta_seated: float = 0.5

    def __post_init__(self) -> None:
        if not (np.isfinite(self.L_m) and self.L_m > 0):
            raise ValueError(f"ContactGeometry.L_m must be positive, got {self.L_m}")
        if not (np.isfinite(self.R_m) and self.R_m != 0):
            raise ValueError(f"ContactGeometry.R_m must be finite and non-zero, got {self.R_m}")
        if not (0.0 <= self.eta_seated < 1.0):
            raise ValueError("ContactGeometry.eta_seated must be in [0, 1)")

    def to_json_dict(self) -> dict[str, float]:
        return {
            "seat_height_m": float(self.seat_height_m),
            "L_m": float(self.L_m),
            "R_m": float(self.R_m),
            "x_ref_m": float(self.x_ref_m),
            "eta_seated": float(self.eta_seated),
        }


def calibrate_geometry(
    model: ChairPointModel,
    q_seated,
    q_seat_off,
    seat_height_m: float,
    eta_seated: float = 0.5,
) -> ContactGeometry:
    """Reference lengths from quiet-sitting and seat-off states (docs/contracts.md).

    Parameters
    ----------
    model : the subject's model
    q_seated : quiet-sitting states, shape (n_dof,) or (k, n_dof) [rad]; averaged
    q_seat_off : seat-off states, shape (n_dof,) or (m, n_dof) [rad]; averaged
    seat_height_m : seat surface height above the floor [m]
    eta_seated : displacement ratio assigned to quiet sitting [-]

    Returns
    -------
    ContactGeometry with ``L = mean l(seat-off)``, ``R = (x_so - x_sit) / (1 - eta_seated)``,
    ``x_ref = x_so - R``.
    """
    px_sit, _ = model.chair_points(q_seated)
    px_so, py_so = model.chair_points(q_seat_off)
    x_sit = float(np.mean(px_sit.reshape(-1, 2)[:, 0]))
    x_so = float(np.mean(px_so.reshape(-1, 2)[:, 0]))
    L = float(np.mean(py_so.reshape(-1, 2)[:, 1])) - float(seat_height_m)
    R = (x_so - x_sit) / (1.0 - eta_seated)
    return ContactGeometry(
        seat_height_m=float(seat_height_m), L_m=L, R_m=R, x_ref_m=x_so - R, eta_seated=eta_seated
    )
