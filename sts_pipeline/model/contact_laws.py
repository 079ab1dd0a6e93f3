"""Chair-buttocks contact laws, evaluation only (thesis section 3.2.4, Tables 3.2-3.5).

* Gaussian law (thesis eq. 3.7, MATLAB ``gauss5``):
  ``F = sum_i a_i exp(-((x - b_i) / c_i)^2)`` for ``x < 1`` and 0 for ``x >= 1``,
  with ``x = lambda`` for F_by and ``x = eta`` for F_bx. The thesis prints the
  exponent as ``((-x - b_i)/c_i)^2`` without the minus sign in front: a
  typesetting error; the MATLAB form above is the one fitted.
* Kelvin-Voigt law (thesis 3.2.4.1): Mooney-Rivlin spring
  ``F_spring = mu1 (x - x^-2) + mu2 (x^-3 - 1)``, damper ``F_d = c L x'``
  (``L`` resp. ``R`` the reference length), clamped to
  ``|F_damper| <= |F_spring|``, total ``F = -F_spring + F_damper`` for x < 1,
  0 otherwise (eq. 3.4, 3.6). The thesis's case statement holds only while the
  spring force is negative (lambda above the spring's root, 0.315 for Table 3.2);
  for a positive spring force its conditions overlap and its bounds cross. The
  clamp is what it describes in words and holds for either sign.

Both laws have ``.forces(model, q, dq) -> (F_bx, F_by)`` using the ratios of
:mod:`sts_pipeline.model.contact_ratios`, and plain-array numba kernels for
simulation hot loops (``gaussian_forces_kernel``, ``kelvin_voigt_forces_kernel``).
Fitting the laws is the ``contact`` stage's job.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sts_pipeline.cache_load import cached_njit
from sts_pipeline.model.contact_geometry import ContactGeometry
from sts_pipeline.model.contact_ratios import displacement_ratio, ratio_rates, stretch_ratio
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.kernels import chair_points

#: Ratios below this are evaluated at this value (the Mooney-Rivlin spring is
#: singular at 0; a point at or below the seat surface is unphysical anyway).
MIN_RATIO = 1e-3


def gauss5(x, a, b, c) -> np.ndarray:
    """Sum of five Gaussians, zero from x = 1 on (thesis eq. 3.7, MATLAB gauss5).

    Parameters
    ----------
    x : ratio lambda or eta, any shape [-]
    a : amplitudes, (5,) [N]
    b : centres, (5,) [-]
    c : widths, (5,) [-]

    Returns
    -------
    force, same shape as ``x`` [N]
    """
    x = np.asarray(x, dtype=float)
    a, b, c = (np.asarray(v, dtype=float) for v in (a, b, c))
    z = (x[..., None] - b) / c
    f = (a * np.exp(-(z**2))).sum(-1)
    return np.where(x < 1.0, f, 0.0)


@dataclass(frozen=True, eq=False)
class Gauss5:
    """Parameters of one gauss5 law (amplitudes a [N], centres b, widths c)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray

    def __post_init__(self) -> None:
        for name in ("a", "b", "c"):
            arr = np.array(getattr(self, name), dtype=float).reshape(-1)
            if arr.shape != (5,) or not np.all(np.isfinite(arr)):
                raise ValueError(f"gauss5 parameter {name} must be 5 finite numbers")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if np.any(self.c == 0):
            raise ValueError("gauss5 widths c must be non-zero")

    def __call__(self, x) -> np.ndarray:
        return gauss5(x, self.a, self.b, self.c)

    def packed(self) -> np.ndarray:
        return np.concatenate([self.a, self.b, self.c])


def _geometry(own: ContactGeometry | None, model: FourLinkModel) -> ContactGeometry:
    geom = own if own is not None else model.contact_geometry
    if geom is None:
        raise ValueError("no contact geometry: give one to the law or to the model")
    return geom


@dataclass(frozen=True, eq=False)
class GaussianContact:
    """Gaussian chair-contact law: F_by = gauss5(lambda), F_bx = gauss5(eta) (thesis 3.2.4.2).

    Attributes
    ----------
    vertical : law of F_by over the stretch ratio lambda
    horizontal : law of F_bx over the displacement ratio eta
    geometry : reference lengths; None to use ``model.contact_geometry``
    """

    vertical: Gauss5
    horizontal: Gauss5
    geometry: ContactGeometry | None = None

    def with_geometry(self, geometry: ContactGeometry | None) -> GaussianContact:
        return GaussianContact(
            vertical=self.vertical, horizontal=self.horizontal, geometry=geometry
        )

    def forces_from_ratios(self, lam, eta) -> tuple[np.ndarray, np.ndarray]:
        """(F_bx, F_by) [N] from eta and lambda.

        The seat can only shear the body while it carries it: F_bx is zero wherever
        lambda >= 1 (after seat-off eta may fall below 1 again while standing).
        """
        return _shear_gate(lam, self.horizontal(eta)), self.vertical(lam)

    def forces(self, model: FourLinkModel, q, dq=None) -> tuple[np.ndarray, np.ndarray]:
        """Chair reaction (F_bx, F_by) on the body [N], each of the leading shape of q.

        ``dq`` is accepted for a uniform API and not used (the law is elastic).
        """
        geom = _geometry(self.geometry, model)
        return self.forces_from_ratios(
            stretch_ratio(model, q, geom), displacement_ratio(model, q, geom)
        )

    def packed(self) -> np.ndarray:
        """(30,) float64: vertical a, b, c then horizontal a, b, c (``gaussian_forces_kernel``)."""
        return np.concatenate([self.vertical.packed(), self.horizontal.packed()])

    def state_law(self, model: FourLinkModel) -> Callable[..., tuple[float, float]]:
        """``forces`` bound to ``model`` for one state at a time (ODE right-hand sides).

        Returns ``f(q, dq=None) -> (F_bx, F_by)`` [N] for q of shape (n_dof,): the chair
        points from the model core's numba kernel, lambda and eta as in
        ``stretch_ratio`` / ``displacement_ratio``, the law from ``gaussian_forces_kernel``.
        Equal to ``forces`` to rounding (tests/model/test_contact.py).
        """
        geom = _geometry(self.geometry, model)
        params, packed = np.asarray(model.params, dtype=float), self.packed()
        seat, L, x_ref, R = geom.seat_height_m, geom.L_m, geom.x_ref_m, geom.R_m

        def forces(q: np.ndarray, dq: np.ndarray | None = None) -> tuple[float, float]:
            x_px, y_py = chair_points(params, q)
            return gaussian_forces_kernel(packed, (y_py - seat) / L, (x_px - x_ref) / R)

        return forces


def _shear_gate(lam, fx) -> np.ndarray:
    """Horizontal force only while the buttocks touch the seat (lambda < 1)."""
    return np.where(np.asarray(lam, dtype=float) < 1.0, fx, 0.0)


def mooney_rivlin(x, mu1, mu2) -> np.ndarray:
    """Mooney-Rivlin spring force mu1 (x - x^-2) + mu2 (x^-3 - 1) [N] (thesis 3.2.4.1)."""
    x = np.maximum(np.asarray(x, dtype=float), MIN_RATIO)
    return mu1 * (x - x**-2) + mu2 * (x**-3 - 1.0)


def kelvin_voigt(x, dx, mu1, mu2, c, length) -> np.ndarray:
    """Kelvin-Voigt force -F_spring + clamp(F_d, |F_spring|) for x < 1, else 0 (eq. 3.4, 3.6).

    Parameters
    ----------
    x, dx : ratio (lambda or eta) [-] and its rate [1/s]
    mu1, mu2 : Mooney-Rivlin constants [N]
    c : damping constant [N s/m]
    length : reference length L or R [m]; F_d = c * length * dx
    """
    x = np.asarray(x, dtype=float)
    spring = mooney_rivlin(x, mu1, mu2)
    bound = np.abs(spring)
    damper = np.clip(c * length * np.asarray(dx, dtype=float), -bound, bound)
    return np.where(x < 1.0, -spring + damper, 0.0)


@dataclass(frozen=True)
class KelvinVoigtLaw:
    """One Kelvin-Voigt element (Tables 3.2, 3.3): mu1, mu2 [N], c [N s/m]."""

    mu1_N: float
    mu2_N: float
    c_N_s_m: float


@dataclass(frozen=True)
class KelvinVoigtContact:
    """Kelvin-Voigt chair-contact law (thesis 3.2.4.1, eq. 3.4, 3.6).

    Attributes
    ----------
    vertical : element of F_by over lambda, damper length L
    horizontal : element of F_bx over eta, damper length R
    geometry : reference lengths; None to use ``model.contact_geometry``
    """

    vertical: KelvinVoigtLaw
    horizontal: KelvinVoigtLaw
    geometry: ContactGeometry | None = None

    def with_geometry(self, geometry: ContactGeometry | None) -> KelvinVoigtContact:
        return KelvinVoigtContact(
            vertical=self.vertical, horizontal=self.horizontal, geometry=geometry
        )

    def forces_from_ratios(
        self, lam, eta, dlam, deta, geometry: ContactGeometry
    ) -> tuple[np.ndarray, np.ndarray]:
        v, h = self.vertical, self.horizontal
        fy = kelvin_voigt(lam, dlam, v.mu1_N, v.mu2_N, v.c_N_s_m, geometry.L_m)
        fx = kelvin_voigt(eta, deta, h.mu1_N, h.mu2_N, h.c_N_s_m, geometry.R_m)
        return _shear_gate(lam, fx), fy

    def forces(self, model: FourLinkModel, q, dq) -> tuple[np.ndarray, np.ndarray]:
        """Chair reaction (F_bx, F_by) on the body [N], each of the leading shape of q."""
        geom = _geometry(self.geometry, model)
        lam = stretch_ratio(model, q, geom)
        eta = displacement_ratio(model, q, geom)
        dlam, deta = ratio_rates(model, q, dq, geom)
        return self.forces_from_ratios(lam, eta, dlam, deta, geom)

    def packed(self) -> np.ndarray:
        """(6,) float64: vertical mu1, mu2, c, horizontal mu1, mu2, c."""
        v, h = self.vertical, self.horizontal
        return np.array([v.mu1_N, v.mu2_N, v.c_N_s_m, h.mu1_N, h.mu2_N, h.c_N_s_m])


# Thesis Tables 3.4 (vertical, over lambda) and 3.5 (horizontal, over eta).
THESIS_GAUSSIAN = GaussianContact(
    vertical=Gauss5(
        a=[179.6, 433.2, 5.524e12, 10.55, 9.619],
        b=[0.5201, 0.6752, 0.07867, 0.5259, 0.809],
        c=[0.07856, 0.1988, 0.08442, 0.01201, 0.06298],
    ),
    horizontal=Gauss5(
        a=[-1.265e12, -0.9263, 51.89, 11.32, 12.11],
        b=[19.4, 0.6161, 0.6589, 0.4527, 0.3976],
        c=[3.579, 0.0391, 0.2072, 0.06709, 0.04703],
    ),
)

# Thesis Tables 3.2 (vertical) and 3.3 (horizontal); the thesis's L = 0.1388 m and
# R = 0.1148 m refer to its own (unpublished) definitions of l and r.
THESIS_KELVIN_VOIGT = KelvinVoigtContact(
    vertical=KelvinVoigtLaw(mu1_N=332.6555, mu2_N=104.7953, c_N_s_m=1315.7),
    horizontal=KelvinVoigtLaw(mu1_N=23.6660, mu2_N=7.6945, c_N_s_m=88.9032),
)


# --------------------------------------------------------------------------- numba
@cached_njit  # njit(cache=True), loaded lean (sts_pipeline/cache_load.py)
def gauss5_scalar(x, p, offset):
    """gauss5 at one ratio; ``p[offset:offset+15]`` = a(5), b(5), c(5)."""
    if x >= 1.0:
        return 0.0
    f = 0.0
    for i in range(5):
        z = (x - p[offset + 5 + i]) / p[offset + 10 + i]
        f += p[offset + i] * np.exp(-z * z)
    return f


@cached_njit
def gaussian_forces_kernel(packed, lam, eta):
    """(F_bx, F_by) from ``GaussianContact.packed()`` at one state's ratios [N]."""
    fx = gauss5_scalar(eta, packed, 15) if lam < 1.0 else 0.0
    return fx, gauss5_scalar(lam, packed, 0)


@cached_njit
def kelvin_voigt_scalar(x, dx, mu1, mu2, c, length):
    """Kelvin-Voigt force at one ratio (see ``kelvin_voigt``)."""
    if x >= 1.0:
        return 0.0
    xx = max(x, MIN_RATIO)
    spring = mu1 * (xx - xx**-2) + mu2 * (xx**-3 - 1.0)
    bound = abs(spring)
    fd = min(max(c * length * dx, -bound), bound)
    return -spring + fd


@cached_njit
def kelvin_voigt_forces_kernel(packed, lam, eta, dlam, deta, L, R):
    """(F_bx, F_by) from ``KelvinVoigtContact.packed()`` at one state [N]."""
    fy = kelvin_voigt_scalar(lam, dlam, packed[0], packed[1], packed[2], L)
    fx = kelvin_voigt_scalar(eta, deta, packed[3], packed[4], packed[5], R) if lam < 1.0 else 0.0
    return fx, fy
