"""The rotation and geodesy vocabulary (nav/rotation.py, nav/geodesy.py) against scipy and closed forms.

scipy.spatial.transform.Rotation is the independent reference: uuvgen's ZYX Euler angles
(roll, pitch, heading) are scipy's intrinsic ``"ZYX"`` sequence with the angles in the order
(heading, pitch, roll), and uuvgen's quaternions are scipy's with ``scalar_first=True``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uuvgen.io.export import frames
from uuvgen.nav import earth, geodesy, rotation
from uuvgen.nav.kinematics import body_rates, euler_rates
from uuvgen.units import DEG, RAD2DEG

N = 1000
RTOL = 1e-12
ATOL = 1e-13


def _random_att(rng: np.random.Generator, n: int = N, max_pitch_deg: float = 85.0) -> np.ndarray:
    """Random (roll, pitch, heading) away from the pitch singularity; heading in [0, 2 pi)."""
    return np.column_stack([rng.uniform(-math.pi, math.pi, n),
                            rng.uniform(-max_pitch_deg * DEG, max_pitch_deg * DEG, n),
                            rng.uniform(0.0, 2 * math.pi, n)])


def _scipy(att: np.ndarray) -> Rotation:
    return Rotation.from_euler("ZYX", att[:, ::-1])


def _rx(a):
    return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])


def _ry(a):
    return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])


def _rz(a):
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


# --------------------------------------------------------------------------------------
# The ZYX convention, explicitly
# --------------------------------------------------------------------------------------
def test_dcm_nb_is_rz_ry_rx_of_heading_pitch_roll():
    roll, pitch, heading = 20 * DEG, -30 * DEG, 135 * DEG
    c = rotation.dcm_nb([roll, pitch, heading])
    np.testing.assert_allclose(c, _rz(heading) @ _ry(pitch) @ _rx(roll), rtol=0, atol=1e-15)
    # scipy: intrinsic Z-Y'-X'' (uppercase) with (heading, pitch, roll) ...
    np.testing.assert_allclose(c, Rotation.from_euler("ZYX", [heading, pitch, roll]).as_matrix(),
                               rtol=0, atol=1e-15)
    # ... which is the extrinsic x-y-z sequence with (roll, pitch, heading), not extrinsic z-y-x
    np.testing.assert_allclose(c, Rotation.from_euler("xyz", [roll, pitch, heading]).as_matrix(),
                               rtol=0, atol=1e-15)
    assert np.abs(c - Rotation.from_euler("zyx", [heading, pitch, roll]).as_matrix()).max() > 0.1


def test_signs_of_the_angles_in_ned_frd():
    """Heading clockwise from north, pitch positive nose up, roll positive starboard down."""
    x_b, y_b = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    np.testing.assert_allclose(rotation.dcm_nb([0, 0, 90 * DEG]) @ x_b, [0, 1, 0], atol=1e-15)  # bow east
    nose = rotation.dcm_nb([0, 30 * DEG, 0]) @ x_b
    assert nose[2] == pytest.approx(-0.5)                                   # nose up: z (down) < 0
    starboard = rotation.dcm_nb([30 * DEG, 0, 0]) @ y_b
    assert starboard[2] == pytest.approx(0.5)                               # starboard down


def test_shapes_follow_the_input():
    att = _random_att(np.random.default_rng(0), 6).reshape(2, 3, 3)
    assert rotation.dcm_nb(att).shape == (2, 3, 3, 3)
    assert rotation.dcm_nb(att[0, 0]).shape == (3, 3)
    assert rotation.quat_from_euler(att).shape == (2, 3, 4)
    assert rotation.quat_from_dcm(rotation.dcm_nb(att)).shape == (2, 3, 4)
    assert rotation.euler_from_dcm(rotation.dcm_nb(att)).shape == (2, 3, 3)


# --------------------------------------------------------------------------------------
# Random attitudes against scipy, and round trips
# --------------------------------------------------------------------------------------
def test_dcm_nb_matches_scipy_over_random_attitudes():
    att = _random_att(np.random.default_rng(1))
    np.testing.assert_allclose(rotation.dcm_nb(att), _scipy(att).as_matrix(), rtol=RTOL, atol=ATOL)


def test_euler_from_dcm_round_trip_and_scipy():
    att = _random_att(np.random.default_rng(2))
    back = rotation.euler_from_dcm(rotation.dcm_nb(att))
    np.testing.assert_allclose(back, att, rtol=RTOL, atol=ATOL)
    ref = _scipy(att).as_euler("ZYX")[:, ::-1]
    ref[:, 2] = np.mod(ref[:, 2], 2 * math.pi)
    np.testing.assert_allclose(rotation.euler_from_dcm(_scipy(att).as_matrix()), ref, rtol=RTOL, atol=ATOL)
    assert np.all((back[:, 2] >= 0) & (back[:, 2] < 2 * math.pi))


def test_quat_from_euler_matches_scipy_and_round_trips():
    att = _random_att(np.random.default_rng(3))
    q = rotation.quat_from_euler(att)
    ref = _scipy(att).as_quat(scalar_first=True)
    ref *= np.sign(ref[:, :1]) * np.sign(q[:, :1])                         # q and -q: one rotation
    np.testing.assert_allclose(q, ref, rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, rtol=1e-15)
    np.testing.assert_allclose(rotation.euler_from_quat(q), att, rtol=RTOL, atol=ATOL)


def test_quaternion_and_matrix_round_trips():
    att = _random_att(np.random.default_rng(4))
    c = rotation.dcm_nb(att)
    q = rotation.quat_from_dcm(c)
    assert np.all(q[:, 0] >= 0)
    np.testing.assert_allclose(rotation.dcm_from_quat(q), c, rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(rotation.dcm_from_quat(-3.0 * q), c, rtol=RTOL, atol=ATOL)  # normalised
    np.testing.assert_allclose(rotation.dcm_from_quat(q), Rotation.from_quat(q, scalar_first=True).as_matrix(),
                               rtol=RTOL, atol=ATOL)


def test_hamilton_product_composes_like_scipy():
    rng = np.random.default_rng(5)
    a, b = Rotation.random(N, rng), Rotation.random(N, rng)
    qa, qb = a.as_quat(scalar_first=True), b.as_quat(scalar_first=True)
    ab = np.stack(rotation.quat_mul(qa.T, qb.T), -1)
    np.testing.assert_allclose(rotation.dcm_from_quat(ab), (a * b).as_matrix(), rtol=RTOL, atol=ATOL)


@pytest.mark.parametrize("scale", [1.0, 1e-3, 1e-9, 0.0])
def test_quat_from_rotvec_matches_scipy_including_the_series(scale):
    rng = np.random.default_rng(6)
    for v in rng.normal(size=(200, 3)) * scale:
        q = rotation.quat_from_rotvec(*map(float, v))
        ref = Rotation.from_rotvec(v).as_quat(scalar_first=True)
        np.testing.assert_allclose(q, ref, rtol=RTOL, atol=1e-15 * max(scale, 1e-300))


def test_scalar_kernels_give_the_bits_of_the_array_functions():
    """One formula, two callers: the INS runs the kernels on Python floats, the exporters on
    arrays; the results are the same numbers."""
    q = Rotation.random(50, np.random.default_rng(7)).as_quat(scalar_first=True)
    arr = np.array(rotation.dcm_parts_from_quat(*q.T))          # (3, 3, 50)
    att = rotation.euler_from_quat(q)
    for i in range(len(q)):
        parts = rotation.dcm_parts_from_quat(*(float(x) for x in q[i]))
        assert np.array_equal(np.array(parts), arr[:, :, i])
        assert np.array_equal(rotation.quat_from_euler(att[i]), rotation.quat_from_euler(att)[i])


def test_apply_and_apply_t_are_the_matrix_products():
    rng = np.random.default_rng(8)
    c = rotation.dcm_nb(_random_att(rng, 100))
    v = rng.normal(size=(100, 3))
    np.testing.assert_allclose(rotation.apply(c, v), np.einsum("nij,nj->ni", c, v), rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(rotation.apply_t(c, rotation.apply(c, v)), v, rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(rotation.apply(c[0], v), v @ c[0].T, rtol=RTOL, atol=ATOL)


def test_euler_rates_invert_body_rates_and_match_the_derivative_of_the_dcm():
    """Eq. 13 both ways, and omega_nb^b from dC_b^n/dt = C_b^n [omega x] by finite differences."""
    rng = np.random.default_rng(12)
    att = _random_att(rng, 200, max_pitch_deg=80.0)
    rates = rng.normal(size=(200, 3)) * 0.1
    pqr = body_rates(att[:, 0], att[:, 1], *rates.T)
    np.testing.assert_allclose(np.column_stack(euler_rates(att[:, 0], att[:, 1], *pqr)), rates,
                               rtol=1e-10, atol=1e-14)
    h = 1e-6
    k = 7
    dc = (rotation.dcm_nb(att[k] + h * rates[k]) - rotation.dcm_nb(att[k] - h * rates[k])) / (2 * h)
    w = rotation.dcm_nb(att[k]).T @ dc
    np.testing.assert_allclose([w[2, 1], w[0, 2], w[1, 0]], np.array(pqr)[:, k], rtol=1e-7, atol=1e-9)


def test_wrap_pi():
    x = np.array([-math.pi, math.pi, 3 * math.pi / 2, -3 * math.pi / 2, 0.25])
    np.testing.assert_allclose(rotation.wrap_pi(x), [-math.pi, -math.pi, -math.pi / 2, math.pi / 2, 0.25],
                               atol=1e-15)


def test_psins_a2mat_is_scipy_zxy_and_inverts_m2att():
    """PSINS's 3-1-2 matrix: Rz(yaw) Rx(pitch) Ry(roll) for rows [pitch, roll, yaw]."""
    rng = np.random.default_rng(9)
    a = np.column_stack([rng.uniform(-1.4, 1.4, N), rng.uniform(-3, 3, N), rng.uniform(-3, 3, N)])
    c = frames.psins_dcm(a)
    k = 17
    np.testing.assert_allclose(c[k], _rz(a[k, 2]) @ _rx(a[k, 0]) @ _ry(a[k, 1]), atol=1e-15)
    np.testing.assert_allclose(frames.psins_att_from_dcm(c), a, rtol=RTOL, atol=ATOL)


def test_display_factors():
    assert DEG * RAD2DEG == pytest.approx(1.0, rel=1e-16)
    x = np.random.default_rng(10).normal(size=100)
    assert np.array_equal(x * RAD2DEG, np.degrees(x))


# --------------------------------------------------------------------------------------
# Geodesy
# --------------------------------------------------------------------------------------
def test_ecef_closed_forms_at_equator_and_pole():
    b = earth.A_M * (1 - earth.F)
    e = geodesy.geodetic_to_ecef([0.0, 0.0, math.pi / 2], [0.0, math.pi / 2, 0.3], [0.0, 10.0, -5.0])
    np.testing.assert_allclose(e.astype(float), [[earth.A_M, 0, 0], [0, earth.A_M + 10, 0], [0, 0, b - 5]],
                               rtol=1e-15, atol=1e-9)


def test_ecef_round_trip_over_random_points():
    rng = np.random.default_rng(11)
    lat, lon = rng.uniform(-1.5, 1.5, N), rng.uniform(-math.pi, math.pi, N)
    h = rng.uniform(-6000.0, 100.0, N)
    lat2, lon2, h2 = geodesy.ecef_to_geodetic(geodesy.geodetic_to_ecef(lat, lon, h))
    np.testing.assert_allclose(lat2, lat, rtol=0, atol=1e-15)
    np.testing.assert_allclose(lon2, lon, rtol=0, atol=1e-15)
    np.testing.assert_allclose(h2, h, rtol=0, atol=1e-8)


def test_ned_axes_in_ecef_are_the_geodetic_directions():
    """C_n^e's columns are the directions of increasing lat (north), lon (east), depth (down),
    and the radii of curvature are the lengths of those steps."""
    lat, lon, d = 0.6, 2.1, 1e-7
    c = geodesy.dcm_en(lat, lon)[0]
    np.testing.assert_allclose(c.T @ c, np.eye(3), atol=1e-15)
    assert np.linalg.det(c) == pytest.approx(1.0)
    p0 = geodesy.geodetic_to_ecef(lat, lon, 0.0)
    steps = [geodesy.geodetic_to_ecef(lat + d, lon, 0.0) - p0, geodesy.geodetic_to_ecef(lat, lon + d, 0.0) - p0,
             geodesy.geodetic_to_ecef(lat, lon, -1.0) - p0]
    r_m, r_n = earth.radii(np.array(lat))
    for j, (s, length) in enumerate(zip(steps, [r_m * d, r_n * math.cos(lat) * d, 1.0], strict=True)):
        s = s.astype(float)
        assert np.linalg.norm(s) == pytest.approx(length, rel=1e-6)
        np.testing.assert_allclose(s / np.linalg.norm(s), c[:, j], atol=1e-6)
