"""Attitude vocabulary: ZYX Euler angles, rotation matrices C_b^n, Hamilton quaternions.

Every conversion between uuvgen's attitude representations is written here, once (the
PSINS 3-1-2 angles of the PSINS export are in ``io/export/frames.py``). Conventions
(``uuvgen/__init__.py``):

- Euler angles ``att = (roll, pitch, heading)`` in the ZYX sequence, radians; heading is
  returned in [0, 2 pi). In scipy's terms this is the *intrinsic* sequence ``"ZYX"`` with the
  angles given in the order (heading, pitch, roll): ``Rotation.from_euler("ZYX", [h, p, r])``.
- ``dcm_nb(att)`` is C_b^n = Rz(heading) Ry(pitch) Rx(roll), shape (..., 3, 3): it takes body
  components to navigation components, ``v_n = C_b^n v_b`` (the package's ``mat_nb``).
- Quaternions are Hamilton quaternions of the same body-to-navigation rotation, scalar
  first ``(w, x, y, z)``, ``v_n = q v_b q*``; in scipy's terms ``as_quat(scalar_first=True)``.

Two kinds of functions:

- array functions (``dcm_nb``, ``euler_from_dcm``, ``quat_from_euler``, ``euler_from_quat``,
  ``quat_from_dcm``, ``dcm_from_quat``, ``apply``, ``apply_t``) take and return ndarrays with
  the representation in the last axis (or last two);
- component kernels (``dcm_nb_parts``, ``dcm_parts_from_quat``, ``quat_mul``,
  ``quat_from_rotvec``) take and return the components as separate numbers or arrays in
  nested tuples. They are what the hot paths use (the synthesis evaluates C_b^n as nine
  component arrays without building (N, 3, 3) stacks; the strapdown INS runs on Python
  floats), and the array functions are built on them, so each formula exists once.

``quat_from_dcm`` is scipy's ``Rotation.from_matrix`` (off the hot path); the tests check
every function here against ``scipy.spatial.transform.Rotation`` over random attitudes.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

Parts = tuple[tuple[Any, Any, Any], tuple[Any, Any, Any], tuple[Any, Any, Any]]
"""A 3x3 matrix as nested tuples of components: ``c[i][j]`` (numbers or arrays)."""

TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------------------
# Component kernels
# --------------------------------------------------------------------------------------
def dcm_nb_parts(cr, sr, cp, sp, ch, sh) -> Parts:
    """C_b^n = Rz(heading) Ry(pitch) Rx(roll) as components ``c[i][j]``, from the cosines and
    sines of roll, pitch and heading (the transpose of the paper's Eq. 40)."""
    return (
        (cp * ch, sr * sp * ch - cr * sh, cr * sp * ch + sr * sh),
        (cp * sh, sr * sp * sh + cr * ch, cr * sp * sh - sr * ch),
        (-sp, sr * cp, cr * cp),
    )


def dcm_parts_from_quat(w, x, y, z) -> Parts:
    """The rotation matrix of the quaternion ``(w, x, y, z)`` as components ``c[i][j]``
    (the quaternion is taken as given: unit, not renormalised)."""
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))


def quat_mul(a, b):
    """Hamilton product ``a b`` of quaternions given as 4-sequences ``(w, x, y, z)``."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def quat_from_rotvec(x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """Unit quaternion of the rotation vector ``(x, y, z)`` (rad), Python floats (the INS's
    per-step kernel); below |phi| = 1e-8 the series 1 - |phi|^2/8, phi/2, exact to rounding."""
    a2 = x * x + y * y + z * z
    if a2 < 1e-16:
        return (1.0 - a2 / 8.0, 0.5 * x, 0.5 * y, 0.5 * z)
    a = math.sqrt(a2)
    s = math.sin(0.5 * a) / a
    return (math.cos(0.5 * a), s * x, s * y, s * z)


def _euler(c21, c22, c20, c10, c00) -> np.ndarray:
    """ZYX angles from the five matrix components they depend on; heading in [0, 2 pi)."""
    roll = np.arctan2(c21, c22)
    pitch = -np.arcsin(np.clip(c20, -1.0, 1.0))
    heading = np.mod(np.arctan2(c10, c00), TWO_PI)
    return np.stack([roll, pitch, heading], -1)


def _stack(c: Parts) -> np.ndarray:
    """(..., 3, 3) array of a component matrix."""
    return np.stack([np.stack(row, -1) for row in c], -2)


# --------------------------------------------------------------------------------------
# Array functions
# --------------------------------------------------------------------------------------
def dcm_nb(att) -> np.ndarray:
    """C_b^n (..., 3, 3) from attitudes ``att`` (..., 3) = (roll, pitch, heading), rad."""
    att = np.asarray(att, dtype=float)
    r, p, h = att[..., 0], att[..., 1], att[..., 2]
    return _stack(dcm_nb_parts(np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(h), np.sin(h)))


def euler_from_dcm(c) -> np.ndarray:
    """(roll, pitch, heading in [0, 2 pi)) (..., 3) of C_b^n (..., 3, 3); pitch in
    [-pi/2, pi/2] (at |pitch| = pi/2 roll and heading are not separable)."""
    c = np.asarray(c, dtype=float)
    return _euler(c[..., 2, 1], c[..., 2, 2], c[..., 2, 0], c[..., 1, 0], c[..., 0, 0])


def quat_from_euler(att) -> np.ndarray:
    """Unit quaternions (..., 4) ``(w, x, y, z)`` of attitudes (..., 3): q = q_z(heading)
    q_y(pitch) q_x(roll), from the half-angle cosines and sines (w >= 0 for |angles| < pi)."""
    half = 0.5 * np.asarray(att, dtype=float)
    cr, sr = np.cos(half[..., 0]), np.sin(half[..., 0])
    cp, sp = np.cos(half[..., 1]), np.sin(half[..., 1])
    ch, sh = np.cos(half[..., 2]), np.sin(half[..., 2])
    return np.stack([ch * cp * cr + sh * sp * sr, ch * cp * sr - sh * sp * cr,
                     ch * sp * cr + sh * cp * sr, sh * cp * cr - ch * sp * sr], -1)


def euler_from_quat(q) -> np.ndarray:
    """(roll, pitch, heading in [0, 2 pi)) (..., 3) of unit quaternions (..., 4) ``(w, x, y,
    z)``, through the matrix components (the quaternion is not renormalised)."""
    q = np.asarray(q, dtype=float)
    c = dcm_parts_from_quat(q[..., 0], q[..., 1], q[..., 2], q[..., 3])
    return _euler(c[2][1], c[2][2], c[2][0], c[1][0], c[0][0])


def dcm_from_quat(q) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) ``(w, x, y, z)``, normalised
    first (so any non-zero quaternion read from a file is accepted)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return _stack(dcm_parts_from_quat(q[..., 0], q[..., 1], q[..., 2], q[..., 3]))


def quat_from_dcm(c) -> np.ndarray:
    """Unit quaternions (..., 4) ``(w, x, y, z)`` with w >= 0 of rotation matrices (..., 3, 3)
    (scipy's ``Rotation.from_matrix``: a matrix not exactly orthogonal is orthogonalised
    first, then the stable largest-square-first extraction)."""
    from scipy.spatial.transform import Rotation

    c = np.asarray(c, dtype=float)
    q = Rotation.from_matrix(c.reshape(-1, 3, 3)).as_quat(scalar_first=True)
    q[q[:, 0] < 0] *= -1.0
    return q.reshape(c.shape[:-2] + (4,))


def apply(mat: np.ndarray, v) -> np.ndarray:
    """``mat @ v`` for each row of ``v`` (N, 3); ``mat`` is (3, 3) or (N, 3, 3). For a stack
    the sum runs in a fixed order, (m_i0 v_0 + m_i1 v_1) + m_i2 v_2."""
    v = np.asarray(v, dtype=float)
    if mat.ndim == 2:
        return v @ mat.T
    return mat[:, :, 0] * v[:, None, 0] + mat[:, :, 1] * v[:, None, 1] + mat[:, :, 2] * v[:, None, 2]


def apply_t(mat: np.ndarray, v) -> np.ndarray:
    """``mat.T @ v`` for each row of ``v`` (the inverse rotation), same order as ``apply``."""
    v = np.asarray(v, dtype=float)
    if mat.ndim == 2:
        return v @ mat
    return mat[:, 0, :] * v[:, None, 0] + mat[:, 1, :] * v[:, None, 1] + mat[:, 2, :] * v[:, None, 2]


def wrap_pi(x) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return np.mod(np.asarray(x) + np.pi, TWO_PI) - np.pi
