"""A fault's effect against the fault-free run: deviations, strides to recover, collapse."""

import math

import numpy as np
import pytest

from brhl_ros.analysis.fault_response import fault_response, stride_follow_rad
from brhl_ros.errors import ParameterError
from brhl_ros.loop.faults import SUITE, SUITE_MOMENTS, suite_specs

T = 1.0
DT = 0.005
t = np.arange(0.0, 6.0 + DT / 2, DT)
ART = 0.5 * np.sin(2 * math.pi * t / T)
BIO = 0.5 * np.sin(2 * math.pi * (t - T / 2) / T)  # follows exactly: no follow error


def test_a_perfect_follower_has_no_stride_follow_error():
    """The bionic knee half a cycle behind the artificial one: every stride's RMS is 0."""
    got = stride_follow_rad(t, BIO, ART, 1.0, T)
    assert len(got) == 5 and max(got) < 1e-12


def test_a_step_deviation_gives_its_size_and_the_stride_it_ends_in():
    """A step deviation gives its size, its stride's follow error and the stride after it."""
    # A 0.3 rad offset of the bionic knee over [2.0, 2.5) s: deviation 0.3 rad, stride 1's
    # follow error sqrt(0.5) * 0.3 rad, more than 2 deg above the fault-free run's 0, so the
    # follow error is back within 2 deg in stride 2.
    bio = BIO + np.where((t >= 2.0) & (t < 2.5), 0.3, 0.0)
    r = fault_response(t, (bio, ART), (BIO, ART), 2.0, 2.5, T)
    assert r.bionic_knee_deviation_rad == pytest.approx(0.3)
    assert r.artificial_knee_deviation_rad == 0
    assert r.stride_follow_rad[0] == pytest.approx(0.3 * math.sqrt(0.5), rel=1e-2)
    assert r.strides_to_recover == 2 and r.strides_to_rejoin == 2 and r.collapse is None


def test_a_deviation_that_never_ends_never_recovers():
    """An offset of 0.1 rad from the fault on: not back within 2 deg in any stride of the run."""
    bio = BIO + np.where(t >= 2.0, 0.1, 0.0)
    r = fault_response(t, (bio, ART), (BIO, ART), 2.0, 2.1, T)
    assert r.strides_to_recover is None and r.strides_to_rejoin is None


def test_both_legs_thrown_off_together_recover_the_follow_error_but_not_the_knee():
    """Both legs thrown off together recover the follow error but not the knee."""
    # Both knees 0.1 rad off from 2 s on, half a cycle apart as before: the follow error is the
    # fault-free run's (recovered in stride 1), the bionic knee never rejoins its fault-free
    # run.
    off = np.where(t >= 1.5, 0.1, 0.0)
    bio = BIO + np.where(t >= 2.0, 0.1, 0.0)
    r = fault_response(t, (bio, ART + off), (BIO, ART), 2.0, 2.1, T)
    assert r.strides_to_recover == 1 and r.strides_to_rejoin is None


def test_a_collapsed_run_is_shorter_and_says_when():
    """A faulty run that ended at 3.0 s: its deviation over what it ran, its collapse's time."""
    n = int(round(3.0 / DT)) + 1
    r = fault_response(t, (BIO[:n], ART[:n]), (BIO, ART), 2.0, 2.1, T, collapse="fell")
    assert r.collapse == "fell" and r.collapse_s == pytest.approx(3.0)
    assert r.as_dict()["collapsed"] is True and len(r.stride_follow_rad) == 1


def test_mismatched_series_and_a_late_fault_are_refused():
    """A faulty run longer than the stamps, or a fault after its end, is refused naming it."""
    with pytest.raises(ParameterError, match="must match"):
        fault_response(t[:10], (BIO, ART), (BIO[:10], ART[:10]), 0.0, 0.1, T)
    with pytest.raises(ParameterError, match="after the faulty run's end"):
        fault_response(t, (BIO[:10], ART[:10]), (BIO, ART), 2.0, 2.1, T)


def test_the_suite_is_every_kind_on_every_target_at_two_moments():
    """The suite is every kind on every target at a stance and a swing moment."""
    # 25 faults (the knee's command lost or late, the pressures' lost, a trip, a push, a belt step,
    # 3 valve faults, 4 kinds on 4 senses) at a stance and a swing moment of the chosen heel
    # strike; --kind keeps one kind.
    pairs = suite_specs(3)
    assert len(pairs) == len(SUITE) * len(SUITE_MOMENTS) == 50
    assert pairs[0] == ("stance", "command_loss:knee@bionic_hs3+10%+0.1")
    assert pairs[1] == ("swing", "command_loss:knee@bionic_hs3+75%+0.1")
    assert {s.split("@")[0] for _, s in suite_specs(2, ["sensor_stuck"])} == {
        "sensor_stuck:knee_angle", "sensor_stuck:knee_rate", "sensor_stuck:thigh_angle",
        "sensor_stuck:pylon_load"}


def test_a_kind_the_suite_cannot_run_is_refused():
    """--kind node_freeze: refused in one line, pointing to a realtime brhl run."""
    from brhl_ros.errors import ConfigError

    with pytest.raises(ConfigError, match="'node_freeze'.* is not in the suite.*--mode realtime"):
        suite_specs(3, ["node_freeze"])


def test_the_guide_force_change_is_the_means_before_and_after_the_first_stride():
    """The guide's mean force, in weights, over three strides before and from a stride after."""
    from brhl_ros.analysis.fault_response import guide_force_change

    force = np.where(t >= 2.0, 50.0, -10.0)  # N, on a 500 N weight
    before, during = guide_force_change(t, force, 500.0, 2.0, 5.0, T)
    assert (before, during) == (pytest.approx(-0.02), pytest.approx(0.1))
