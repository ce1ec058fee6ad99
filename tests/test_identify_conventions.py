"""The estimator conventions of identify (and segment): parameters are the constructor's
signature; fit-time data go to ``fit``; library errors name parameters and data; windows
the identification cannot hold are refused before any work."""

from __future__ import annotations

import inspect
import math
import time

import numpy as np
import pytest

from uuvgen.data import Commands, Nav, Trajectory
from uuvgen.errors import InputError, ParameterError
from uuvgen.identify import DifferentialEvolution, Diga, LaavIdentifier
from uuvgen.segment import TrialSegmenter
from uuvgen.segment.gpr import SpeedChangePoints
from uuvgen.segment.optics import PlaneSegmenter

ESTIMATORS = [LaavIdentifier(), Diga(), DifferentialEvolution(), SpeedChangePoints(),
              PlaneSegmenter(threshold=0.1), TrialSegmenter()]


@pytest.mark.parametrize("est", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_parameters_are_the_constructor_signature(est):
    sig = [p for p in inspect.signature(type(est).__init__).parameters if p != "self"]
    params = est.get_params()
    assert list(params) == sig
    clone = type(est)(**params)
    assert clone.get_params() == params
    changed = clone.set_params(**{sig[0]: params[sig[0]]})
    assert changed is clone
    with pytest.raises(ParameterError) as exc:
        clone.set_params(not_a_parameter=1)
    assert exc.value.parameters == ("not_a_parameter",)


def test_fit_time_data_are_not_parameters():
    names = set(LaavIdentifier().get_params())
    assert not names & {"trial_name", "source", "progress"}
    fit = inspect.signature(LaavIdentifier.fit).parameters
    assert {"trial_name", "source", "progress"} <= set(fit)


def _trial(t: np.ndarray) -> Trajectory:
    n = len(t)
    att = np.zeros((n, 3))
    vel = np.c_[np.full(n, 2.0), np.zeros((n, 2))]
    nav = Nav(t=t, lat=np.zeros(n), lon=np.zeros(n), depth=np.full(n, 10.0), att=att,
              vel_n=vel, vel_b=vel.copy(), rate_b=np.zeros((n, 3)))
    return Trajectory(nav=nav, commands=Commands(t=t, rudder=np.zeros(n), stern=np.zeros(n),
                                                 speed=np.full(n, 2.0)))


@pytest.mark.parametrize("where", ["gap", "glitch"])
def test_a_window_with_a_huge_time_gap_is_refused_before_any_allocation(where):
    t = np.arange(0.0, 600.0, 0.1)                     # 10 Hz, 600 s
    if where == "gap":
        t[3000:] += 1e6                                # a 1e6 s gap mid-trial
    else:
        t[-1] = 1e12                                   # one glitched time stamp
    start = time.perf_counter()
    with pytest.raises(InputError) as exc:
        LaavIdentifier().fit(_trial(t), trial_name="gappy.h5")
    msg = str(exc.value)
    assert msg.startswith("gappy.h5: ") and "gap or a glitched time stamp" in msg
    assert "largest time step" in msg
    assert time.perf_counter() - start < 5.0


def test_window_errors_name_the_parameters_not_flags():
    t = np.arange(0.0, 100.0, 1.0)
    with pytest.raises(ParameterError) as exc:
        LaavIdentifier(t_from=500.0).fit(_trial(t))
    assert exc.value.parameters == ("t_from",) and "--" not in str(exc.value)
    assert "outside the trial" in str(exc.value)
    with pytest.raises(ParameterError) as exc:
        LaavIdentifier(t_from=50.0, t_to=20.0).fit(_trial(t))
    assert exc.value.parameters == ("t_from", "t_to")
    with pytest.raises(ParameterError) as exc:
        LaavIdentifier(t_to=math.nan).fit(_trial(t))
    assert exc.value.parameters == ("t_to",)
    for kw, name in (({"optimizer": "sa"}, "optimizer"), ({"channels": ("heave",)}, "channels"),
                     ({"seed": 1.5}, "seed"), ({"population": 2}, "population"),
                     ({"use_commands": "yes"}, "use_commands")):
        with pytest.raises(ParameterError) as exc:
            LaavIdentifier(**kw).fit(_trial(t))
        assert exc.value.parameters == (name,)
    renamed = exc.value.renamed({"use_commands": "--no-commands"})
    assert str(renamed).startswith("--no-commands: ")


def test_logged_fin_commands_are_clipped_to_the_priors_saturation_limit():
    from uuvgen.model.params import table2_vehicle

    t = np.arange(0.0, 100.0, 1.0)
    traj = _trial(t)
    assert traj.commands is not None
    traj.commands.rudder = np.where(t >= 50, math.radians(40.0), 0.0)
    doc = table2_vehicle().model_dump()
    limited = table2_vehicle().model_copy(update={"yaw": table2_vehicle().yaw.model_copy(
        update={"rudder_limit": math.radians(30.0)})})
    assert doc["yaw"]["rudder_limit"] is None
    from uuvgen.model.params import LaavParams

    for prior, held in ((table2_vehicle(), 40.0), (limited, 30.0)):
        ident = LaavIdentifier(prior=prior)
        cmds = ident._commands(traj.commands, t, 0.0, 99.0, 1.0, LaavParams.from_vehicle(prior),
                               [])
        assert cmds["rudder"] is not None
        assert math.degrees(cmds["rudder"][-1].value) == pytest.approx(held, rel=1e-12)
