"""Least-squares rigid-body fit of a marker cluster (Kabsch/Söderkvist-Wedin).

Carries points defined in a static (calibration) pose to every frame of a dynamic
trial: the rotation and translation that best map the cluster's static positions
onto its measured positions (least squares over the markers), and the residual.

References
----------
Söderkvist I, Wedin PA (1993). Determining the movements of the skeleton using
well-configured markers. J Biomech 26:1473-1477.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RigidFit:
    """Per-frame rigid transform ``x = R @ (p - ref_centroid) + centroid``.

    Attributes
    ----------
    rotation : (n, 3, 3); translation : (n, 3) the cluster centroid per frame [m]
    ref_centroid : (3,) centroid of the static cluster [m]
    rms_m : (n,) RMS distance between the fitted and the measured markers [m]
        (NaN where fewer than 3 markers are visible)
    n_markers : (n,) markers used per frame
    """

    rotation: np.ndarray
    translation: np.ndarray
    ref_centroid: np.ndarray
    rms_m: np.ndarray
    n_markers: np.ndarray

    def carry(self, point: np.ndarray) -> np.ndarray:
        """A static-pose point (3,) [m] in every frame, (n, 3) [m] (NaN where unfitted)."""
        return np.einsum("nij,j->ni", self.rotation, point - self.ref_centroid) + self.translation


def _kabsch(ref: np.ndarray, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Batched fit of ref (k, 3) onto obs (m, k, 3): rotations (m, 3, 3), centroids, rms."""
    rc = ref.mean(axis=0)
    oc = obs.mean(axis=1)
    a = ref - rc
    b = obs - oc[:, None, :]
    h = np.einsum("ki,mkj->mij", a, b)  # cross-covariance, sum_k a_k b_k^T
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.einsum("mji,mkj->mik", vt, u)))  # det(V U^T)
    diag = np.ones((obs.shape[0], 3))
    diag[:, 2] = d
    rot = np.einsum("mji,mj,mkj->mik", vt, diag, u)  # V diag U^T
    fitted = np.einsum("mij,kj->mki", rot, a) + oc[:, None, :]
    rms = np.sqrt(np.mean(np.sum((fitted - obs) ** 2, axis=-1), axis=1))
    return rot, oc, rms


def fit_rigid(ref: np.ndarray, obs: np.ndarray) -> RigidFit:
    """Best rigid transform of a marker cluster, frame by frame.

    Parameters
    ----------
    ref : static positions of the k cluster markers, shape (k, 3) [m], k >= 3
    obs : their measured positions, shape (n, k, 3) [m]; NaN rows are left out of a
        frame's fit (a frame with fewer than 3 visible markers gets NaN)

    Returns
    -------
    RigidFit
    """
    ref = np.asarray(ref, dtype=float)
    obs = np.asarray(obs, dtype=float)
    n, k = obs.shape[0], ref.shape[0]
    if k < 3:
        raise ValueError(f"a rigid fit needs at least 3 markers, got {k}")
    rot = np.full((n, 3, 3), np.nan)
    trans = np.full((n, 3), np.nan)
    rms = np.full(n, np.nan)
    visible = np.isfinite(obs).all(axis=-1)  # (n, k)
    rc = ref.mean(axis=0)
    patterns = {tuple(v) for v in visible}
    for pat in patterns:
        cols = np.flatnonzero(pat)
        if cols.size < 3:
            continue
        rows = np.flatnonzero((visible == np.array(pat)).all(axis=1))
        r, c, e = _kabsch(ref[cols], obs[np.ix_(rows, cols)])
        # re-express about the full cluster's static centroid
        rc_sub = ref[cols].mean(axis=0)
        rot[rows], rms[rows] = r, e
        trans[rows] = c + np.einsum("mij,j->mi", r, rc - rc_sub)
    return RigidFit(
        rotation=rot, translation=trans, ref_centroid=rc, rms_m=rms, n_markers=visible.sum(axis=1)
    )
