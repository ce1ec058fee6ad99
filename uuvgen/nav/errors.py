"""Measured IMU output from the error-free one: the paper's Eq. 44, term by term.

The paper (Sec. 4.1.3, Eq. 44; printed as "Equation (38)" in its text) writes the measured
specific force and angular rate as

    f~^b = f^b + eps_a + sigma_a            omega~_ib^b = omega_ib^b + eps_g + sigma_g

with eps the deterministic and sigma the random errors. uuvgen works on increments over
each IMU interval (t[k-1], t[k]] of length dt (PSINS convention), and spells eps and sigma
out per sensor and per body axis i (``uuvgen.config.imu`` lists the fields and units):

    y~[k] = (I + diag(s) + G) y[k]
            + (b + b_on + b_GM[k] + b_RW[k]) dt
            + N sqrt(dt) n[k]

where y is the angle increment dtheta (rad) for the gyro and the velocity increment dv (m/s)
for the accelerometer; rates are increments / dt.

deterministic (eps)
    s      scale-factor error (1), per axis.
    G      small-angle non-orthogonality, symmetric, zero diagonal:
           G = [[0, gz/2, gy/2], [gz/2, 0, gx/2], [gy/2, gx/2, 0]] (rad); g_x is the shortfall
           from 90 deg of the angle between the sensitive y and z axes (``misalignment_matrix``).
    b      constant bias (rad/s, m/s^2).
    b_on   turn-on bias, drawn once per seed: b_on ~ N(0, bias_repeatability^2).
random (sigma)
    white noise, N = ARW (rad/s^0.5) or VRW (m/s^1.5): n[k] ~ N(0, 1) iid, so the increment
           noise has std N sqrt(dt) and the rate noise N / sqrt(dt). This is the definition of
           a random-walk coefficient: the Allan deviation of the rate is N / sqrt(tau), so
           sigma_A(1 s) = N.
    b_GM   first-order Gauss-Markov bias, correlation time Tc, std sigma, exact discretisation
               b_GM[k] = a b_GM[k-1] + sigma sqrt(1 - a^2) w[k],   a = exp(-dt / Tc),
           started from its stationary distribution b_GM[-1] ~ N(0, sigma^2). Its Allan
           deviation (IEEE Std 952-1997 Annex C; El-Sheimy, Hou & Niu, IEEE TIM 57(1), 2008) is
               sigma_A^2(tau) = sigma^2 (2/x) [1 - (3 - 4 e^-x + e^-2x) / (2x)],   x = tau / Tc,
           which peaks at x = 1.8926 with sigma_A = 0.61736 sigma (``GM_ADEV_PEAK``). The
           specified bias instability B is read as that peak, the Allan-deviation floor as data
           sheets state it: sigma = B / 0.61736. (IEEE 952's flicker-noise B, whose floor is
           0.664 B, would give 7 % more; data sheets quote the floor itself.)
    b_RW   bias random walk, K = RRW (rad/s^1.5) or acceleration random walk (m/s^2.5):
               b_RW[k] = K sqrt(dt) sum_{j<=k} w[j],   b_RW(t0) = 0,
           with Allan deviation K sqrt(tau / 3).

Random streams. Every (sensor, term) pair has its own ``numpy.random.Generator(PCG64)``,
seeded by ``SeedSequence(seed, spawn_key=(sensor, term))`` — the same children that
``SeedSequence(seed).spawn(2)[sensor].spawn(4)[term]`` gives — with sensor 0 = gyro,
1 = accel and term 0 = white noise, 1 = turn-on bias, 2 = Gauss-Markov, 3 = bias random walk.
So the same seed gives byte-identical arrays, and changing one term's parameters leaves every
other term's noise unchanged. This numbering is part of the reproducibility contract: do not
reorder it. Each stream is drawn as one (M, 3) C-ordered sequence, whatever the block size.

Cost. The work runs in blocks of ``BLOCK_ROWS`` rows, so beyond the two (M, 3) outputs only
block-sized temporaries exist. scipy (``lfilter`` for the Gauss-Markov recursion) is imported
only when a Gauss-Markov term is present: it costs ~0.5 s of start-up.
"""

from __future__ import annotations

import math
import operator

import numpy as np

from uuvgen.config.imu import AccelErrors, GyroErrors, ImuSpec

BLOCK_ROWS = 1 << 15
"""Rows per processing block (32768 x 3 float64 = 0.75 MB per temporary)."""

GM_ADEV_PEAK = 0.6173642831444415
"""Peak of a first-order Gauss-Markov process's Allan deviation, in units of its std sigma."""

GM_ADEV_PEAK_TAU = 1.8926178354517893
"""Averaging time of that peak, in units of the correlation time Tc."""

_SENSORS = ("gyro", "accel")
_TERMS = ("white", "turn_on", "gauss_markov", "random_walk")


def gauss_markov_sigma(bias_instability: float | np.ndarray) -> float | np.ndarray:
    """Std sigma of the first-order Gauss-Markov bias whose Allan-deviation peak is B.

    sigma = B / 0.61736 (``GM_ADEV_PEAK``), the same for every correlation time. Units follow B.
    """
    return np.asarray(bias_instability, dtype=float) / GM_ADEV_PEAK


def gauss_markov_adev(tau: float | np.ndarray, sigma: float, tc: float) -> np.ndarray:
    """Allan deviation of a first-order Gauss-Markov process (std sigma, correlation time tc).

    sigma_A^2(tau) = sigma^2 (2/x) [1 - (3 - 4 e^-x + e^-2x) / (2x)], x = tau / tc
    (IEEE Std 952-1997, Annex C). Units follow sigma; tau and tc in s.
    """
    x = np.asarray(tau, dtype=float) / tc
    bracket = 1.0 - (3.0 - 4.0 * np.exp(-x) + np.exp(-2.0 * x)) / (2.0 * x)
    return sigma * np.sqrt(2.0 / x * bracket)


def misalignment_matrix(gamma) -> np.ndarray:
    """Symmetric small-angle non-orthogonality matrix G from (gamma_x, gamma_y, gamma_z) in rad.

    G = [[0, gz/2, gy/2], [gz/2, 0, gx/2], [gy/2, gx/2, 0]]. Row i of I + G is the sensitive
    axis of sensor i in the body frame, so the angle between the y and z axes is
    90 deg - gamma_x to first order (likewise z-x and gamma_y, x-y and gamma_z).
    """
    gx, gy, gz = (0.5 * float(g) for g in gamma)
    return np.array([[0.0, gz, gy], [gz, 0.0, gx], [gy, gx, 0.0]])


def error_matrix(sensor: GyroErrors | AccelErrors) -> np.ndarray:
    """E = diag(s) + G: the deterministic part of y~ = (I + E) y (dimensionless, 3x3)."""
    return np.diag(np.asarray(sensor.scale_factor, dtype=float)) + misalignment_matrix(
        sensor.misalignment
    )


def _generators(seed: int, sensor_index: int) -> dict[str, np.random.Generator]:
    return {
        term: np.random.Generator(
            np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(sensor_index, j)))
        )
        for j, term in enumerate(_TERMS)
    }


def _corrupt(
    true: np.ndarray,
    dt: float,
    sensor: GyroErrors | AccelErrors,
    rngs: dict[str, np.random.Generator],
    block_rows: int,
) -> np.ndarray:
    """One sensor's measured increments (M, 3) from its true increments, in blocks."""
    out = np.empty_like(true)
    if sensor.is_ideal:
        out[...] = true
        return out
    m = true.shape[0]

    mat = error_matrix(sensor).T if sensor.has_deterministic_matrix else None

    # Constant part of the bias: b + b_on (turn-on draw only if it is specified).
    bias = np.asarray(sensor.bias, dtype=float)
    repeat = np.asarray(sensor.bias_repeatability, dtype=float)
    if np.any(repeat > 0):
        bias = bias + repeat * rngs["turn_on"].standard_normal(3)
    const = bias * dt if np.any(bias != 0) else None

    white_sd = np.asarray(sensor.white_noise, dtype=float) * math.sqrt(dt)
    white = white_sd if np.any(white_sd > 0) else None

    gm = None
    b_instab = np.asarray(sensor.bias_instability, dtype=float)
    if np.any(b_instab > 0):
        from scipy.signal import lfilter

        sigma = gauss_markov_sigma(b_instab)
        tc = np.asarray(sensor.correlation_time, dtype=float)  # present: validated
        a = np.exp(-dt / tc)
        drive = sigma * np.sqrt(-np.expm1(-2.0 * dt / tc))  # sigma sqrt(1 - a^2)
        active = [j for j in range(3) if b_instab[j] > 0]
        # Stationary start b[-1] ~ N(0, sigma^2); lfilter's state zi = a * b[-1].
        zi = a * sigma * rngs["gauss_markov"].standard_normal(3)
        gm = (lfilter, a, drive, active, zi)

    k_rw = np.asarray(sensor.bias_random_walk, dtype=float) * math.sqrt(dt)
    rw_carry = np.zeros(3) if np.any(k_rw > 0) else None

    buf = np.empty((min(block_rows, m), 3))
    for start in range(0, m, block_rows):
        stop = min(start + block_rows, m)
        n = stop - start
        y = true[start:stop]
        o = out[start:stop]
        w = buf[:n]
        if mat is not None:
            np.matmul(y, mat, out=o)  # E y, then + y: keeps (y~ - y) exact to rounding
            o += y
        else:
            o[...] = y
        if const is not None:
            o += const
        if white is not None:
            rngs["white"].standard_normal(out=w)
            w *= white
            o += w
        if gm is not None:
            lfilter, a, drive, active, zi = gm
            rngs["gauss_markov"].standard_normal(out=w)
            for j in active:
                b, zf = lfilter([drive[j]], [1.0, -a[j]], w[:, j], zi=zi[j : j + 1])
                zi[j] = zf[0]
                o[:, j] += b * dt
        if rw_carry is not None:
            rngs["random_walk"].standard_normal(out=w)
            w *= k_rw
            np.cumsum(w, axis=0, out=w)
            w += rw_carry
            rw_carry = w[-1].copy()
            w *= dt
            o += w
    return out


def apply_imu_errors(
    dtheta_true: np.ndarray,
    dv_true: np.ndarray,
    dt: float,
    spec: ImuSpec,
    seed: int,
    *,
    block_rows: int = BLOCK_ROWS,
) -> tuple[np.ndarray, np.ndarray]:
    """(M,3) error-free angle increments (rad) and velocity increments (m/s) over intervals
    of dt seconds -> measured increments. Rates are increments / dt.

    Implements Eq. 44 (f~ = f + eps_a + sigma_a; omega~ = omega + eps_g + sigma_g) per axis,
    as the module docstring writes it out:
    y~ = (I + diag(s) + G) y + (b + b_on + b_GM + b_RW) dt + N sqrt(dt) n.

    Parameters
    ----------
    dtheta_true, dv_true : (M, 3) float arrays
        Body-frame angle increments of omega_ib^b (rad) and velocity increments of f^b (m/s),
        sample k integrating (t[k-1], t[k]].
    dt : float
        The IMU interval in s (> 0).
    spec : ImuSpec
        The error specification; ``ImuSpec.ideal()`` returns copies of the inputs.
    seed : int
        Non-negative; the same seed gives byte-identical outputs.
    block_rows : int
        Rows per processing block (memory bound); results do not depend on it beyond
        rounding of the random-walk running sum.

    Returns
    -------
    (dtheta, dv) : two new (M, 3) float64 arrays, rad and m/s.
    """
    dtheta_true = np.asarray(dtheta_true, dtype=np.float64)
    dv_true = np.asarray(dv_true, dtype=np.float64)
    if dtheta_true.ndim != 2 or dtheta_true.shape[1] != 3:
        raise ValueError(f"dtheta_true must be (M, 3), got shape {dtheta_true.shape}")
    if dv_true.shape != dtheta_true.shape:
        raise ValueError(
            f"dv_true shape {dv_true.shape} differs from dtheta_true shape {dtheta_true.shape}"
        )
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a finite number of seconds > 0, got {dt}")
    if isinstance(seed, bool):
        raise TypeError("seed must be an integer")
    seed = operator.index(seed)
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    block_rows = operator.index(block_rows)
    if block_rows < 1:
        raise ValueError(f"block_rows must be >= 1, got {block_rows}")

    if spec.is_ideal:
        return dtheta_true.copy(), dv_true.copy()
    dtheta = _corrupt(dtheta_true, dt, spec.gyro, _generators(seed, 0), block_rows)
    dv = _corrupt(dv_true, dt, spec.accel, _generators(seed, 1), block_rows)
    return dtheta, dv
