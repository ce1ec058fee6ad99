"""The per-channel fit problems of `identify`: the vectorised transition terms against
`uuvgen.model.channel`, a unit's simulation against the state-carrying channel, the fast
population RMSE against the full residuals, and the exactly-solved linear parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uuvgen.identify.objectives import (
    ChannelProblem,
    Signal,
    channel_params,
    polish_with_onsets,
    transition,
)
from uuvgen.identify.spans import Spans
from uuvgen.model.channel import Dynamics, PiecewiseChannel, State

#: the paper's gain law (no speed scaling, linear in the command) and yaw (no zero)
PAPER_LAW = {"gain_speed_exponent": 0.0, "gain_command_exponent": 1.0, "zero": 0.0}


@pytest.mark.parametrize("zeta", [0.05, 0.4231, 0.999, 1.0, 1.0000001, 1.1098, 3.0])
def test_transition_agrees_with_the_channel_module(zeta):
    tau = np.linspace(0.0, 400.0, 801)
    for wn in (0.01, 0.1017, 1.235):
        c, s = Dynamics(zeta, wn).transition(tau)
        cv, sv = transition(np.full((3, 1), zeta), np.full((3, 1), wn), tau[None, :])
        np.testing.assert_allclose(cv, np.broadcast_to(c, cv.shape), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(sv, np.broadcast_to(s, sv.shape), rtol=1e-12, atol=1e-12)


def test_transition_mixes_regimes_elementwise():
    zeta = np.array([[0.3], [1.0], [2.0]])
    wn = np.array([[0.5], [0.2], [0.05]])
    tau = np.linspace(0, 300, 61)
    c, s = transition(zeta, wn, tau[None, :])
    for i in range(3):
        ce, se = Dynamics(float(zeta[i, 0]), float(wn[i, 0])).transition(tau)
        np.testing.assert_allclose(c[i], ce, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(s[i], se, rtol=1e-12, atol=1e-14)


def _units(starts, command=None, speed=None, turning=None, refine=None, lo=None, hi=None):
    k = len(starts)
    starts = np.asarray(starts, float)
    return Spans(start=starts, lo=starts.copy() if lo is None else np.asarray(lo, float),
                 hi=starts.copy() if hi is None else np.asarray(hi, float),
                 refine=np.zeros(k, bool) if refine is None else np.asarray(refine, bool),
                 command=np.full(k, np.nan) if command is None else np.asarray(command, float),
                 speed=np.ones(k) if speed is None else np.asarray(speed, float),
                 yaw_rate=np.zeros(k),
                 turning=np.ones(k, bool) if turning is None else np.asarray(turning, bool))


def _channel_signal(starts, targets, dyn, t, y0=0.0):
    ch = PiecewiseChannel(starts, targets, [dyn] * len(starts), State(y0, 0.0))
    y, dy, _ = ch.evaluate(t)
    return y, dy


def test_a_unit_started_from_the_true_state_is_the_channel_itself():
    """Known targets, state from the (exact) signal: the residuals vanish."""
    dyn = Dynamics(0.6926, 0.0656)
    t = np.arange(0.0, 1200.0, 1.0)
    starts = np.array([0.0, 200.0, 500.0, 900.0])
    targets = np.radians([0.0, 2.0, -1.0, 0.5])
    y, dy = _channel_signal(starts, targets, dyn, t)
    units = _units(starts, command=targets)
    prob = ChannelProblem("pitch", Signal(t, y, dy), units, t[-1], mode="fixed",
                          fixed=PAPER_LAW)
    r = prob.evaluate(np.array([[0.6926, 0.0656]]))["residuals"][0]
    assert np.max(np.abs(r)) < 2e-9
    # the wrong dynamics do not
    assert prob.rmse(np.array([[0.5, 0.08]]))[0] > 1e-4


@pytest.mark.parametrize("mode", ["free", "gain", "fixed", "roll"])
def test_fast_population_rmse_equals_the_full_residuals(mode):
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 3000.0, 1.0)
    y = 0.01 * np.sin(t / 97.0) + 1e-3 * rng.normal(size=len(t))
    starts = np.array([0.0, 300.0, 700.0, 1400.0, 2100.0, 2600.0])
    cmd = np.radians([0.0, 10.0, 0.0, -20.0, 5.0, 0.0])
    speed = np.array([2.0, 2.0, 3.0, 3.0, 4.0, 4.0])
    channel = {"free": "yaw", "gain": "pitch", "fixed": "speed", "roll": "roll"}[mode]
    turning = np.abs(cmd) > 0
    units = _units(starts, command=cmd if mode != "fixed" else speed, speed=speed,
                   turning=turning)
    units.yaw_rate = 0.02 * cmd
    fixed = {} if mode == "gain" else (PAPER_LAW
                                        if channel in ("yaw", "pitch") else {})
    prob = ChannelProblem(channel, Signal(t, y, None), units, t[-1], mode=mode, fixed=fixed,
                          u_ref=3.0)
    x = rng.random((40, len(prob.params)))
    x[:5] = 0.6 + 0.01 * rng.random((5, len(prob.params)))   # a converged corner: fast paths
    theta = prob.from_unit(x)
    fast = prob.rmse(theta)
    r = prob.evaluate(theta)["residuals"]
    full = np.sqrt(np.mean(r * r, axis=1))
    np.testing.assert_allclose(fast, full, rtol=1e-9)


def test_gain_trim_and_free_targets_are_solved_exactly():
    """With the true dynamics the solved linear parameters are the true ones."""
    dyn = Dynamics(0.4231, 1.235)
    t = np.arange(0.0, 1500.0, 1.0)
    starts = np.array([0.0, 100.0, 400.0, 800.0, 1200.0])
    rudder = np.radians([0.0, 10.0, 0.0, -30.0, 20.0])
    speed = np.array([2.5, 2.5, 4.0, 4.0, 2.5])
    k_true, n_true, u_ref = 0.021, 1.2, 3.0
    targets = k_true * (speed / u_ref) ** n_true * rudder
    y, _ = _channel_signal(starts, targets, dyn, t)
    units = _units(starts, command=rudder, speed=speed)
    gain = ChannelProblem("yaw", Signal(t, y, None), units, t[-1], mode="gain", u_ref=u_ref,
                          fixed={"gain_command_exponent": 1.0, "zero": 0.0})
    ev = gain.evaluate(np.array([[0.4231, 1.235, n_true]]))
    assert ev["linear"][0] == pytest.approx(k_true, rel=1e-6)
    free = ChannelProblem("yaw", Signal(t, y, None), units, t[-1], mode="free",
                          fixed=PAPER_LAW)
    ev = free.evaluate(np.array([[0.4231, 1.235]]))
    np.testing.assert_allclose(ev["targets"][0], targets, atol=1e-7)
    # roll: target atan(r u / g) + c u^2, c solved
    rdyn = Dynamics(0.6183, 0.0299)
    c_true = math.radians(0.15)
    r_ss = targets
    roll_t = np.arctan(r_ss * speed / 9.8) + c_true * speed**2
    phi, dphi = _channel_signal(starts, roll_t, rdyn, t)
    ru = _units(starts, command=rudder, speed=speed)
    ru.yaw_rate = r_ss
    roll = ChannelProblem("roll", Signal(t, phi, dphi), ru, t[-1], mode="roll",
                          fixed={"recovery_zeta": 0.6183, "recovery_omega_n": 0.0299})
    ev = roll.evaluate(np.array([[0.6183, 0.0299]]))
    assert ev["linear"][0] == pytest.approx(c_true, rel=1e-6)


def test_joint_onset_polish_finds_switches_between_samples():
    """Switches at non-integer times, a 1 Hz log, onsets first guessed 3 s late."""
    dyn = Dynamics(0.5, 0.9)
    t = np.arange(0.0, 900.0, 1.0)
    true_starts = np.array([0.0, 150.4, 380.7, 610.2])
    targets = np.radians([0.0, 1.0, -0.5, 0.8])
    y, _ = _channel_signal(true_starts, targets, dyn, t)
    guess = true_starts + np.r_[0.0, 3.0, 3.0, 3.0]
    units = _units(guess, refine=[False, True, True, True], lo=guess - 8, hi=guess + 8)
    prob = ChannelProblem("yaw", Signal(t, y, None), units, t[-1], mode="free",
                          fixed=PAPER_LAW)
    x0 = prob.to_unit(np.array([[0.6, 0.7]]))[0]
    prob = prob.with_starts(prob.refine_onsets(prob.from_unit(x0[None, :])))
    prob, x = polish_with_onsets(prob, x0)
    prob, x = polish_with_onsets(prob.with_starts(prob.refine_onsets(prob.from_unit(x[None]))), x)
    theta = prob.from_unit(x[None, :])[0]
    assert theta == pytest.approx([0.5, 0.9], rel=1e-3)
    np.testing.assert_allclose(prob.spans.start, true_starts, atol=0.05)


def test_parameter_bounds_are_physical():
    for ch in ("speed", "yaw", "roll", "pitch"):
        for p in channel_params(ch):
            assert p.lo < p.hi
            x = np.array([0.0, 0.5, 1.0])
            np.testing.assert_allclose(p.to_unit(p.from_unit(x)), x, atol=1e-12)
    assert channel_params("speed")[0].lo > 1.0   # surge overdamped (Eq. 7; vehicle schema)


def test_with_eq19_zero_the_fast_rmse_equals_the_residuals_and_the_true_model_fits():
    """Yaw with T3 searched: the population RMSE matches ``evaluate``; a signal made by the
    model (r = x + T3 x', settled at every switch) has zero residual at the true values."""
    dyn = Dynamics(0.6, 0.8)
    t = np.arange(0.0, 900.0, 0.5)
    starts = np.array([0.0, 150.0, 400.0, 650.0])
    targets = np.radians([0.0, 1.0, -0.5, 0.8])
    ch = PiecewiseChannel(starts, targets, [dyn] * 4, State(0.0, 0.0))
    x, dx, _ = ch.evaluate(t)
    t3 = 1.7
    r = x + t3 * dx
    units = _units(starts, command=targets)
    prob = ChannelProblem("yaw", Signal(t, r, None), units, t[-1], mode="free",
                          fixed={"gain_speed_exponent": 0.0, "gain_command_exponent": 1.0})
    assert prob.names == ["zeta", "omega_n", "zero"]
    ev = prob.evaluate(np.array([[0.6, 0.8, t3]]))
    # the first sample after a switch starts from the differentiated state: not exact
    assert np.sqrt(np.mean(ev["residuals"][0] ** 2)) < 1e-6
    np.testing.assert_allclose(ev["targets"][0], targets, atol=1e-6)
    rng = np.random.default_rng(2)
    theta = prob.from_unit(rng.random((30, 3)))
    full = np.sqrt(np.mean(prob.evaluate(theta)["residuals"] ** 2, axis=1))
    np.testing.assert_allclose(prob.rmse(theta), full, rtol=1e-9)
