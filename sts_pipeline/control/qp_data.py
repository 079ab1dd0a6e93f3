"""The data both QP backends share (``control/qp.py`` cvxpy, ``control/qp_clarabel.py``):
what stays fixed over a run, the numbers of one control step and one solved level.

Below both backends, so that neither imports the other's module.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, kw_only=True)
class QpStructure:
    """What stays fixed over a run: sizes and the bound rows.

    Attributes
    ----------
    n, m : joint and task dimensions
    T_bounded : rows of ``torque_map`` of the bounded joints, shape (k_t, n)
    limits : their bounds [N m per side], shape (k_t,)
    Dh_lo, Dh_hi : ``h^2/2 D`` rows of the joint angles with a lower (an upper) bound
        (columns of the model's links), (k_lo, n) and (k_hi, n); an infinite side has no row
    cop_limits : (lo, hi) of the feet's COP x [m], or None
    """

    n: int
    m: int
    T_bounded: np.ndarray
    limits: np.ndarray
    Dh_lo: np.ndarray
    Dh_hi: np.ndarray
    cop_limits: tuple[float, float] | None = None

    @property
    def n_inequalities(self) -> int:
        """Rows of the inequality block: two per torque bound, one per angle bound, two for
        the COP."""
        k_angles = self.Dh_lo.shape[0] + self.Dh_hi.shape[0]
        return 2 * (len(self.limits) + (self.cop_limits is not None)) + k_angles


@dataclass(frozen=True, kw_only=True)
class StepData:
    """The numbers of one control step (both levels).

    Attributes
    ----------
    A : mass matrix (n, n) [kg m^2]
    bias : ``b - g - Q`` (n,) [N m], so that ``Gamma = A ddq + bias``
    J, r : task Jacobian (m, n) and the acceleration it must produce ``J ddq = r`` (m,)
    Wsec, c : level-2 objective ``||Wsec ddq - c||^2``
    lo, hi : angle bounds ``Dh_lo ddq >= lo`` (k_lo,), ``Dh_hi ddq <= hi`` (k_hi,) [rad]
    Fy_row, Fy0 : the feet's vertical force ``Fy = Fy_row @ ddq + Fy0`` [N] (COP limits only)
    cop_on : whether the COP limits apply on this step (the feet loaded)
    """

    A: np.ndarray
    bias: np.ndarray
    J: np.ndarray
    r: np.ndarray
    Wsec: np.ndarray
    c: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    Fy_row: np.ndarray | None = None
    Fy0: float = 0.0
    cop_on: bool = False


@dataclass(frozen=True)
class LevelSolution:
    """One solved QP level: cvxpy's status vocabulary, ddq, Gamma, solver iterations."""

    status: str
    ddq: np.ndarray | None
    gamma: np.ndarray | None
    iterations: int = 0
    closed_form: bool = False
