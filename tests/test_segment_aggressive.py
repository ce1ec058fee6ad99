"""Plane segmentation of short, aggressive manoeuvres (issue 11, part 5): a steady turn
held for under 20 s with its response's overshoot at one end, and a dive held too briefly
for the pitch to settle, must each stay a segment of their own at 10 Hz."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.segment_synth import make_trial

from uuvgen.segment import HORIZONTAL_LABELS, VERTICAL_LABELS, PlaneSegmenter
from uuvgen.segment.optics import heading_rate, pitch_feature

# a quick, lightly damped vehicle (the REMUS trials: yaw settles within a few seconds,
# with an overshoot)
LIVELY = {"speed": (1.2, 0.8), "yaw": (0.45, 1.5), "pitch": (0.5, 1.2)}
YAW_T, PITCH_T = math.radians(0.02), math.radians(0.03)


def _segments_of(mission, plane, seed=3):
    s = make_trial(mission, rate_hz=10.0, dynamics=LIVELY, seed=seed, att_noise_deg=0.01,
                   with_rates=True)
    nav = s.trajectory.nav
    dt = 0.1
    if plane == "horizontal":
        from uuvgen.data import euler_rates

        feat = heading_rate(dt, nav.att, nav.rate_b)
        assert np.allclose(euler_rates(nav.att, nav.rate_b)[2], s.yaw_rate_true, atol=1e-2)
        m = PlaneSegmenter(threshold=YAW_T, labels=HORIZONTAL_LABELS).fit(nav.t, feat)
    else:
        feat = pitch_feature(dt, nav.att)
        m = PlaneSegmenter(threshold=PITCH_T, labels=VERTICAL_LABELS).fit(nav.t, feat)
    starts = nav.t[np.r_[0, m.breakpoints_[:-1]]]
    return s.starts, starts, m.labels_


def _label_at(starts, labels, t):
    return labels[int(np.searchsorted(starts, t, side="right")) - 1]


@pytest.mark.parametrize("hold_s", [14.0, 18.0, 22.0])
def test_a_short_steady_turn_between_a_straight_and_an_opposite_turn_is_kept(hold_s):
    # straight, a hard port turn for hold_s, a hard starboard turn, straight: the
    # overshoot at the port turn's start and the reversal at its end must not make its
    # steady part a transient (it was folded into the straight before)
    mission = [(120, 1.8, 0.0, 0), (hold_s, 1.8, -5.7, 0), (75, 1.8, 5.9, 0),
               (120, 1.8, 0.0, 0)]
    truth, starts, labels = _segments_of(mission, "horizontal")
    turn0, turn1 = truth[1], truth[2]
    assert _label_at(starts, labels, turn0 + hold_s / 2) == "turn_port"
    assert np.min(np.abs(starts - turn0)) < 2.0 and np.min(np.abs(starts - turn1)) < 2.0
    assert _label_at(starts, labels, turn1 + 30) == "turn_starboard"


@pytest.mark.parametrize("hold_s", [12.0, 16.0])
def test_a_brief_dive_between_a_climb_and_level_flight_is_kept(hold_s):
    # climb, a steep dive held for hold_s (the pitch barely settles), level: the dive's
    # level-step pieces are each shorter than a segment, together they are one
    mission = [(120, 1.8, 0, 11.4), (hold_s, 1.8, 0, -26.5), (150, 1.8, 0, 0.0)]
    truth, starts, labels = _segments_of(mission, "vertical")
    assert _label_at(starts, labels, truth[1] + hold_s / 2) == "dive"
    assert np.min(np.abs(starts - truth[1])) < 2.0 and np.min(np.abs(starts - truth[2])) < 3.0
    assert _label_at(starts, labels, truth[2] + 40) == "level"


def test_a_small_overshoot_into_the_next_level_is_no_excursion():
    # a climb that settles through an overshoot of a second-order response (zeta 0.5:
    # 16 %) is one segment after its switch, not an excursion plus a level
    mission = [(150, 1.8, 0, 0.0), (200, 1.8, 0, 8.0), (150, 1.8, 0, 0.0)]
    truth, starts, labels = _segments_of(mission, "vertical")
    assert len(starts) == 3, starts
    assert np.max(np.abs(starts[1:] - truth[1:])) < 3.0
    assert labels == ["level", "climb", "level"]


def test_a_steady_turn_after_a_reversal_is_no_overshoot_of_the_milder_turn_after_it():
    # starboard turn, reversal into a steady port turn for 78 s, a milder port turn: the
    # port turn lies between the starboard level and the milder one, within a quarter of
    # the reversal's step, yet it is flat, not a decaying overshoot: three segments
    mission = [(120, 1.5, 3.8, 0), (78, 1.5, -3.24, 0), (34, 1.5, -2.08, 0),
               (60, 1.5, 1.47, 0)]
    truth, starts, labels = _segments_of(mission, "horizontal")
    for t_switch in truth[1:]:
        assert np.min(np.abs(starts - t_switch)) < 2.0, (starts, truth)
    assert _label_at(starts, labels, truth[2] + 17) == "turn_port"


def test_a_rudder_pulse_shorter_than_a_segment_is_kept_when_it_stands_out():
    # a 5-s hard port pulse between a starboard turn and a straight: shorter than the
    # shortest segment (10 s), but beyond both neighbours for longer than half of it
    mission = [(100, 1.2, 1.27, 0), (5.5, 1.2, -5.0, 0), (150, 1.2, 0.0, 0)]
    truth, starts, labels = _segments_of(mission, "horizontal")
    assert _label_at(starts, labels, truth[1] + 3.0) == "turn_port", (starts, labels)
    assert np.min(np.abs(starts - truth[1])) < 2.0 and np.min(np.abs(starts - truth[2])) < 3.0


def test_a_short_straight_at_the_window_start_is_kept():
    # the window opens 6 s before a turn: the straight before it is a segment, not the
    # turn's transient (its heading change would be spread over the turn)
    mission = [(6.0, 1.8, 0.0, 0), (80, 1.8, -3.1, 0), (100, 1.8, 0.0, 0)]
    truth, starts, labels = _segments_of(mission, "horizontal")
    assert labels[0] == "straight" and abs(starts[1] - truth[1]) < 2.0, (starts, labels)


def test_noise_makes_no_excursion():
    # level flight with attitude noise ten times the floor of the label threshold: no
    # segment appears where nothing was commanded
    mission = [(400, 1.5, 0.0, 0.0)]
    s = make_trial(mission, rate_hz=10.0, dynamics=LIVELY, seed=11, att_noise_deg=0.3)
    nav = s.trajectory.nav
    for feat, thr, labels in ((pitch_feature(0.1, nav.att), PITCH_T, VERTICAL_LABELS),
                              (heading_rate(0.1, nav.att), YAW_T, HORIZONTAL_LABELS)):
        m = PlaneSegmenter(threshold=thr, labels=labels).fit(nav.t, feat)
        assert m.labels_ == [labels[0]], (m.labels_, m.breakpoints_)
