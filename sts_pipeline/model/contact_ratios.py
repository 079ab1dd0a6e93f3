"""Chair-contact ratios: stretch ratio lambda and displacement ratio eta (thesis eq. 3.3, 3.5).

Functions of the model's state and a :class:`~sts_pipeline.model.contact_geometry.ContactGeometry`
(docs/contracts.md, "Contact geometry"):

* ``lambda = l / L`` with ``l = y(P_y) - seat_height``;
* ``eta = (x(P_x) - x_ref) / R``;

with ``P_x``, ``P_y`` the force application points on the thigh (eq. 3.2,
``FourLinkModel.chair_points``). All functions are vectorised over frames: ``q`` of
shape (n_dof,) or (n, n_dof).
"""

from __future__ import annotations

import numpy as np

from sts_pipeline.model.contact_geometry import ContactGeometry
from sts_pipeline.model.fourlink import FourLinkModel


def stretch_ratio(model: FourLinkModel, q, geometry: ContactGeometry) -> np.ndarray:
    """lambda = (y(P_y) - h_seat) / L (thesis eq. 3.3), shape (...) [-]."""
    _, p_y = model.chair_points(q)
    return (p_y[..., 1] - geometry.seat_height_m) / geometry.L_m


def displacement_ratio(model: FourLinkModel, q, geometry: ContactGeometry) -> np.ndarray:
    """eta = (x(P_x) - x_ref) / R (thesis eq. 3.5), shape (...) [-]."""
    p_x, _ = model.chair_points(q)
    return (p_x[..., 0] - geometry.x_ref_m) / geometry.R_m


def ratio_rates(
    model: FourLinkModel, q, dq, geometry: ContactGeometry
) -> tuple[np.ndarray, np.ndarray]:
    """Time derivatives (d lambda / dt, d eta / dt) from the chair Jacobian, each (...) [1/s]."""
    jb = model.chair_jacobian(q)
    v = np.einsum("...ij,...j->...i", jb, np.asarray(dq, dtype=float))
    return v[..., 1] / geometry.L_m, v[..., 0] / geometry.R_m
