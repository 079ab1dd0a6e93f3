"""Chair and foot force-plate signals of a synthetic trial (thesis 3.2.3-3.2.4).

* Chair reaction on the body: the true gauss5 law on the true stretch and
  displacement ratios, evaluated by :mod:`sts_pipeline.model.contact_laws`,
  and zero from seat-off on (contact exists only while lambda < 1, for both
  components; after seat-off eta falls back below 1 as the knees move back).
* Feet reaction on the body: the rest of whole-body dynamics,
  ``F_feet = M (a_com - g_vec) - F_chair``, acting on the floor at the COP
  where the moment balance about the toe joint puts it. The four-link model
  pins the foot at the toe joint (K0 origin, on the floor); the ground's
  moment about that point is the model's toe torque ``tau_toe = sum Gamma``
  (both sides), and a force on the floor at ``(x_cop, 0)`` has moment
  ``x_cop F_feet_y``, so ``x_cop = tau_toe / F_feet_y`` (thesis eq. 5.4 with
  Gamma_toe = 0: the synthetic feet have no real toe torque).
* Each plate records, in its own frame (x = lab X, y = lab -Y, z = lab -Z,
  i.e. z down as on AMTI plates), the force the body (or the chair) exerts on
  it and the moment about the transducer origin, which lies ``ORIGIN`` below
  the surface centre. ezc3d's platform extraction then returns the force on
  the plate in lab axes, the moment about the surface centre and the COP on
  the surface (tests/test_synth.py checks this round trip).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sts_pipeline.model import ContactGeometry, FourLinkModel
from sts_pipeline.model.contact_laws import Gauss5, GaussianContact
from sts_pipeline.model.contact_ratios import displacement_ratio, stretch_ratio

#: AMTI OR6-7 top plate: extent along lab X and lab Y [m].
PLATE_SIZE_M = (0.464, 0.508)
#: Transducer origin relative to the surface centre, plate frame (z down) [m]; ezc3d
#: expects the vector from the transducer to the surface centre (negative z).
PLATE_ORIGIN_M = (0.0, 0.0, -0.040)
#: Plate frame axes in lab coordinates (columns: plate x, y, z).
PLATE_AXES = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]).T


@dataclass(frozen=True)
class ChairContact:
    """True chair contact along a trial (thesis 3.2.4.2).

    Attributes
    ----------
    lam : stretch ratio lambda, (n,) [-]
    eta : displacement ratio eta, (n,) [-]
    in_contact : lambda < 1, (n,) bool
    F_bx, F_by : chair reaction on the body, K0 (x forward, y up), (n,) [N]
    """

    lam: np.ndarray
    eta: np.ndarray
    in_contact: np.ndarray
    F_bx: np.ndarray
    F_by: np.ndarray


def true_contact_law(
    vertical: dict, horizontal: dict, geometry: ContactGeometry
) -> GaussianContact:
    """The true gauss5 law as a :class:`GaussianContact` (keys ``a_N``, ``b``, ``c``)."""
    return GaussianContact(
        vertical=Gauss5(a=vertical["a_N"], b=vertical["b"], c=vertical["c"]),
        horizontal=Gauss5(a=horizontal["a_N"], b=horizontal["b"], c=horizontal["c"]),
        geometry=geometry,
    )


def chair_contact(model: FourLinkModel, q: np.ndarray, law: GaussianContact) -> ChairContact:
    """Chair reaction from the true law, zero wherever lambda >= 1 (both components)."""
    geom = law.geometry
    lam = stretch_ratio(model, q, geom)
    eta = displacement_ratio(model, q, geom)
    fx, fy = law.forces_from_ratios(lam, eta)
    contact = lam < 1.0
    return ChairContact(
        lam=lam,
        eta=eta,
        in_contact=contact,
        F_bx=np.where(contact, fx, 0.0),
        F_by=np.where(contact, fy, 0.0),
    )


@dataclass(frozen=True)
class PlanarWrench:
    """A wrench in the sagittal plane K0: force (Fx, Fy) and moment Mz about the K0 origin.

    Attributes
    ----------
    F : (n, 2) [N]
    Mz : (n,) [N m], counter-clockwise positive (about K0 z = x cross y)
    """

    F: np.ndarray
    Mz: np.ndarray


def chair_wrench(model: FourLinkModel, q: np.ndarray, contact: ChairContact) -> PlanarWrench:
    """Chair reaction on the body as a wrench about the toe origin (F_bx at P_x, F_by at P_y)."""
    p_x, p_y = model.chair_points(q)
    F = np.stack([contact.F_bx, contact.F_by], axis=-1)
    Mz = p_y[:, 0] * contact.F_by - p_x[:, 1] * contact.F_bx
    return PlanarWrench(F=F, Mz=Mz)


def feet_wrench(
    model: FourLinkModel,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    contact: ChairContact,
) -> tuple[PlanarWrench, np.ndarray]:
    """Ground reaction on the feet and the model's generalised forces.

    Returns
    -------
    wrench : F = M (a_com - g_vec) - F_chair, Mz = tau_toe (both sides) about the toe origin
    Gamma : (n, 4) generalised forces of the inverse dynamics with the chair forces [N m]
    """
    gamma = model.inverse_dynamics(q, dq, ddq, contact.F_bx, contact.F_by)
    a_com = model.com_acceleration(q, dq, ddq)
    mass = model.total_mass_kg
    g_vec = np.array([0.0, -model.g_m_s2])
    F = mass * (a_com - g_vec) - np.stack([contact.F_bx, contact.F_by], axis=-1)
    tau_toe = model.joint_torques(gamma)[:, 3]
    return PlanarWrench(F=F, Mz=tau_toe), gamma


@dataclass(frozen=True)
class LabFrame:
    """Placement of K0 in the lab (Vicon: Z up).

    Attributes
    ----------
    origin_m : lab position of the K0 origin (toe joint, floor level), (3,) [m]
    forward : lab unit vector of K0 x (the direction the subject faces), (3,)
    up : lab unit vector of K0 y, (3,)
    """

    origin_m: np.ndarray
    forward: np.ndarray
    up: np.ndarray

    @property
    def lateral(self) -> np.ndarray:
        """K0 z = forward x up: points to the subject's right."""
        return np.cross(self.forward, self.up)

    def to_lab(self, p_k0: np.ndarray) -> np.ndarray:
        """Points (..., 3) in K0 (x forward, y up, z right) [m] -> lab (..., 3) [m]."""
        R = np.stack([self.forward, self.up, self.lateral], axis=-1)
        return self.origin_m + p_k0 @ R.T

    def vectors_to_lab(self, v_k0: np.ndarray) -> np.ndarray:
        R = np.stack([self.forward, self.up, self.lateral], axis=-1)
        return v_k0 @ R.T


@dataclass(frozen=True)
class Plate:
    """One force plate: surface centre in the lab and its corners (c3d order).

    ``corners_m`` (4, 3): corner i in lab coordinates, ordered so that ezc3d's
    frame (x = c0 - c1, y = c0 - c3, z = x cross y) is ``PLATE_AXES``.
    """

    index: int
    label: str
    centre_m: np.ndarray

    @property
    def corners_m(self) -> np.ndarray:
        hx, hy = PLATE_SIZE_M[0] / 2, PLATE_SIZE_M[1] / 2
        ex, ey = PLATE_AXES[:, 0], PLATE_AXES[:, 1]
        signs = [(1, 1), (-1, 1), (-1, -1), (1, -1)]
        return np.array([self.centre_m + sx * hx * ex + sy * hy * ey for sx, sy in signs])


def plate_layout(lab: LabFrame, *, boundary_x_m: float = -0.26) -> tuple[Plate, Plate]:
    """Chair plate (1) behind and foot plate (2) in front of ``boundary_x_m`` (K0 x) [m]."""
    extent = abs(float(np.dot(lab.forward, [PLATE_SIZE_M[0], 0.0, 0.0]))) + abs(
        float(np.dot(lab.forward, [0.0, PLATE_SIZE_M[1], 0.0]))
    )
    chair_c = lab.to_lab(np.array([boundary_x_m - extent / 2, 0.0, 0.0]))
    feet_c = lab.to_lab(np.array([boundary_x_m + extent / 2, 0.0, 0.0]))
    return Plate(1, "chair", chair_c), Plate(2, "feet", feet_c)


def plate_channels(
    wrench_on_body: PlanarWrench, lab: LabFrame, plate: Plate
) -> tuple[np.ndarray, np.ndarray]:
    """Plate-frame channels of the force the body exerts on the plate.

    Parameters
    ----------
    wrench_on_body : reaction on the body about the K0 origin (chair or feet)
    lab : K0 placement
    plate : the plate that carries it

    Returns
    -------
    force_N : (n, 3) Fx, Fy, Fz in the plate frame [N]
    moment_Nm : (n, 3) Mx, My, Mz about the transducer origin, plate frame [N m]
    """
    n = wrench_on_body.F.shape[0]
    f_k0 = np.zeros((n, 3))
    f_k0[:, :2] = -wrench_on_body.F  # the body pushes on the plate
    m_k0 = np.zeros((n, 3))
    m_k0[:, 2] = -wrench_on_body.Mz  # about the K0 origin, K0 z axis
    f_lab = lab.vectors_to_lab(f_k0)
    m_o_lab = lab.vectors_to_lab(m_k0)
    # Moment about the plate's surface centre C, then about the transducer origin T.
    r_oc = lab.origin_m - plate.centre_m  # from C to the K0 origin
    m_c = m_o_lab + np.cross(r_oc, f_lab)
    origin_lab = PLATE_AXES @ np.asarray(PLATE_ORIGIN_M)  # from T to C
    m_t = m_c + np.cross(origin_lab, f_lab)
    return f_lab @ PLATE_AXES, m_t @ PLATE_AXES


def cop_on_floor(wrench_on_body: PlanarWrench) -> np.ndarray:
    """x of the centre of pressure on the floor (y = 0) in K0, (n,) [m]; NaN without load."""
    fy = wrench_on_body.F[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(fy) > 1e-6, wrench_on_body.Mz / fy, np.nan)
