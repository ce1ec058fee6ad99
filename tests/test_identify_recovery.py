"""Recovery: a trajectory made by `uuvgen generate` with a known vehicle (Table 2 moved by
up to +-40 %, a roll trim and gain speed exponents), 1 Hz, noise on the logged states.
With the commands logged every parameter comes back within 3 %; without them every
dynamic parameter does (the gains stay at the prior, and say so).

The fast tests run DIGA for 50 generations (the least-squares polish lands on the same
optimum as with Table 1's 200: checked by the slow test, which uses the defaults)."""

from __future__ import annotations

import copy

import pytest
from helpers.identify_synth import generated, noisy, relative_errors

from uuvgen.identify import LaavIdentifier

ALL = {"xi_1", "omega_n1", "K_dwz", "xi_2", "omega_n2", "xi_3", "omega_n3", "varsigma",
       "xi_4", "omega_n4", "K_ds", "xi_5", "omega_n5", "roll_trim",
       "yaw_gain_speed_exponent", "pitch_gain_speed_exponent",
       "yaw_gain_command_exponent", "pitch_gain_command_exponent"}
GAINS = {"K_dwz", "K_ds", "yaw_gain_speed_exponent", "pitch_gain_speed_exponent",
         "yaw_gain_command_exponent", "pitch_gain_command_exponent"}


@pytest.fixture(scope="module")
def trial(tmp_path_factory):
    return noisy(generated(tmp_path_factory.mktemp("recovery")))


@pytest.fixture(scope="module")
def with_commands(trial):
    return LaavIdentifier(generations=50).fit(trial)


def test_every_parameter_recovered_with_logged_commands(with_commands):
    err = relative_errors(with_commands)
    assert set(err) == ALL
    worst = max(err, key=lambda k: abs(err[k]))
    # measured: worst 1.24 % (omega_n1); yaw and gains within 0.06 %
    assert abs(err[worst]) < 0.03, {k: f"{100 * v:+.2f} %" for k, v in err.items()}
    assert with_commands.notes_ == []


def test_every_dynamic_parameter_recovered_without_commands(trial):
    blind = copy.deepcopy(trial)
    blind.commands = None
    ident = LaavIdentifier(generations=50).fit(blind)
    err = relative_errors(ident)
    assert set(err) == ALL - GAINS
    assert max(abs(v) for v in err.values()) < 0.03, {k: f"{100 * v:+.2f} %"
                                                      for k, v in err.items()}
    for key in GAINS:
        assert ident.identified_[key] == "no command logged"
    assert any("rudder" in n and "kept from the prior" in n for n in ident.notes_)
    assert ident.vehicle_["provenance"]["kept_from_prior"]["K_dwz"] == "no command logged"


def test_same_seed_same_vehicle_other_seed_within_the_reported_spread(trial, with_commands):
    again = LaavIdentifier(generations=50).fit(trial)
    assert again.vehicle_ == with_commands.vehicle_
    other = LaavIdentifier(generations=50, seed=11).fit(trial)
    for key, se in with_commands.stderr_.items():
        a, b = with_commands.params_[key], other.params_[key]
        assert abs(a - b) <= 2 * se + 1e-9 * abs(a), (key, a, b, se)


@pytest.mark.slow
@pytest.mark.parametrize("noise_seed", [7, 8, 9])
def test_recovery_with_the_table1_defaults(tmp_path, noise_seed):
    traj = noisy(generated(tmp_path), seed=noise_seed)
    for commands in (True, False):
        tr = traj if commands else copy.deepcopy(traj)
        if not commands:
            tr.commands = None
        ident = LaavIdentifier().fit(tr)
        err = relative_errors(ident)
        assert max(abs(v) for v in err.values()) < 0.03, (commands, err)
