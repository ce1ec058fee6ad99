"""The exporters' frame conventions: PSINS's angles and axes, and the exports' local frame.

uuvgen's own frames (``uuvgen/__init__.py``): navigation frame n = NED, body frame b = FRD,
``C_b^n = Rz(heading) Ry(pitch) Rx(roll)`` (``uuvgen.nav.rotation``). The geometry the
formats share lives in ``uuvgen.nav``: rotations and quaternions in ``nav.rotation``, ECEF,
the ENU/FLU axes and the local tangent frame ``LocalFrame`` in ``nav.geodesy``. What is
specific to the formats is here:

- PSINS (Yan Gongmin's toolbox, ``a2mat``/``m2att``): ``att = [pitch; roll; yaw]`` with
  ``C_b^n = Rz(yaw) Rx(pitch) Ry(roll)`` (a 3-1-2 sequence), n = ENU, b = RFU
  (``T_FRD_RFU``), yaw positive counter-clockwise (north towards west) in [-pi, pi).
  ``psins_att_from_dcm`` extracts these angles from the converted matrix; for uuvgen angles
  it works out to pitch = pitch, roll = roll, yaw = -heading wrapped, which the tests check
  at non-trivial attitudes. Every conversion goes through rotation matrices, never through
  relabelled angles.
- Quaternions are Hamilton quaternions of the body-to-world rotation, stored ``(w, x, y, z)``
  (``nav.rotation``): what TUM (``qx qy qz qw``), EuRoC (``q_RS_w ...``) and ROS
  (``geometry_msgs/Quaternion``) mean by a pose's orientation.
- The local metric frame of EuRoC, TUM and ROS exports is a ``nav.geodesy.LocalFrame`` with
  its origin at the first exported sample (``local_frame_for``), recorded in the export's
  marker (``LocalFrame.describe``) and rebuilt from it on reading (``local_frame_from``).

The names of ``nav`` that the format modules use through this module are imported here
(``__all__``): one implementation each, in ``nav``.
"""

from __future__ import annotations

import numpy as np

from uuvgen.nav.geodesy import T_FRD_FLU, T_NED_ENU, LocalFrame
from uuvgen.nav.rotation import apply, apply_t, dcm_from_quat, dcm_nb, euler_from_dcm, quat_from_dcm, wrap_pi

__all__ = ["T_FRD_FLU", "T_FRD_RFU", "T_NED_ENU", "LocalFrame", "apply", "apply_t",
           "dcm_from_quat", "dcm_nb", "euler_from_dcm", "from_psins_att", "local_frame_for",
           "local_frame_from", "psins_att_from_dcm", "psins_dcm", "quat_from_dcm",
           "to_psins_att", "wrap_pi"]

T_FRD_RFU = T_NED_ENU.copy()
"""Right-forward-up components of an FRD vector (PSINS's body): x_rfu = y_frd, y_rfu = x_frd,
z_rfu = -z_frd."""


def psins_dcm(att_psins: np.ndarray) -> np.ndarray:
    """PSINS ``a2mat``: C_b^n (ENU/RFU) = Rz(yaw) Rx(pitch) Ry(roll), rows [pitch, roll, yaw]
    (N, 3) -> (N, 3, 3): scipy's intrinsic sequence "ZXY" with the angles (yaw, pitch, roll)."""
    from scipy.spatial.transform import Rotation

    a = np.atleast_2d(np.asarray(att_psins, float))
    return Rotation.from_euler("ZXY", a[:, [2, 0, 1]]).as_matrix()


def psins_att_from_dcm(c: np.ndarray) -> np.ndarray:
    """PSINS ``m2att``: [pitch, roll, yaw] (3-1-2) from C_b^n (ENU/RFU); yaw in [-pi, pi)."""
    pitch = np.arcsin(np.clip(c[:, 2, 1], -1.0, 1.0))
    roll = np.arctan2(-c[:, 2, 0], c[:, 2, 2])
    yaw = wrap_pi(np.arctan2(-c[:, 0, 1], c[:, 1, 1]))
    return np.column_stack([pitch, roll, yaw])


def to_psins_att(att: np.ndarray) -> np.ndarray:
    """uuvgen (roll, pitch, heading) -> PSINS [pitch, roll, yaw] through the matrices:
    ``C_rfu^enu = T_NED_ENU C_frd^ned T_FRD_RFU``, then the 3-1-2 angles of it."""
    c = T_NED_ENU @ dcm_nb(att) @ T_FRD_RFU
    return psins_att_from_dcm(c)


def from_psins_att(att_psins: np.ndarray) -> np.ndarray:
    """PSINS [pitch, roll, yaw] -> uuvgen (roll, pitch, heading), the inverse of the above."""
    c = T_NED_ENU @ psins_dcm(att_psins) @ T_FRD_RFU
    return euler_from_dcm(c)


def local_frame_from(origin: dict, axes: str | None = None) -> LocalFrame:
    """The frame that ``LocalFrame.describe`` described (radians kept exactly)."""
    return LocalFrame(float(origin["origin_lat_rad"]), float(origin["origin_lon_rad"]),
                      float(origin["origin_depth_m"]), axes or origin["axes"])


def local_frame_for(nav, axes: str) -> LocalFrame:
    """The local frame of a trajectory's exports: origin at its first (exported) sample."""
    return LocalFrame(float(nav.lat[0]), float(nav.lon[0]), float(nav.depth[0]), axes)
