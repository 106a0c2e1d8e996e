"""The bionic knee's watchdog law and the fault specs, against hand-computed steps."""

import math

import pytest

from brhl_ros.errors import ParameterError
from brhl_ros.models.knee_watchdog import (
    KneeWatchdog,
    WatchdogParams,
    blend_command,
    command_is_valid,
)


def test_four_missed_periods_trip_and_the_level_ramps_in_and_back_by_a_quarter():
    """Four missed periods trip and the level ramps in and back by a quarter."""
    # 20 ms / 5 ms = 4 periods; ramp 20 ms: L moves 0.25 per period
    wd = KneeWatchdog(WatchdogParams(period_s=0.005, timeout_s=0.02, ramp_s=0.02))
    levels = [wd.period(v) for v in (True, False, False, False, False, False, True, True, True)]
    assert levels == [0.0, 0.0, 0.0, 0.0, 0.25, 0.5, 0.25, 0.0, 0.0]
    assert (wd.trips, wd.tripped, wd.missed) == (1, False, 0)


def test_a_valid_command_before_the_timeout_resets_the_count():
    """A valid command before the timeout resets the count."""
    wd = KneeWatchdog(WatchdogParams(period_s=0.005, timeout_s=0.02))
    for v in (False, False, False, True, False, False, False):
        wd.period(v)
    assert (wd.trips, wd.level, wd.missed) == (0, 0.0, 3)


def test_a_zero_ramp_is_a_step_and_the_timeout_rounds_up_to_whole_periods():
    """A zero ramp is a step and the timeout rounds up to whole periods."""
    p = WatchdogParams(period_s=0.005, timeout_s=0.011, ramp_s=0.0)
    assert (p.timeout_periods, p.level_step) == (3, 1.0)
    wd = KneeWatchdog(p)
    assert [wd.period(False) for _ in range(3)] == [0.0, 0.0, 1.0]


def test_nan_inf_and_implausible_commands_are_no_command():
    """Nan inf and implausible commands are no command."""
    assert command_is_valid("motor", 290.0, 145.0, 2.0)
    assert not command_is_valid("motor", -290.5, 145.0, 2.0)
    assert not command_is_valid("motor", math.nan, 145.0, 2.0)
    assert not command_is_valid("mr_damper", math.inf, 40.0, 2.0)
    assert not command_is_valid("mr_damper", -0.1, 40.0, 2.0)
    assert command_is_valid("mr_damper", 80.0, 40.0, 2.0)


def test_the_blend_moves_from_the_held_command_to_the_safe_one():
    """The blend moves from the held command to the safe one."""
    assert blend_command(10.0, 40.0, 0.25) == 17.5  # 0.75 * 10 + 0.25 * 40
    assert (blend_command(10.0, 40.0, 0.0), blend_command(10.0, 40.0, 1.0)) == (10.0, 40.0)


def test_a_timeout_below_the_period_is_refused():
    """A timeout below the period is refused."""
    with pytest.raises(ParameterError, match="timeout_s"):
        WatchdogParams(period_s=0.005, timeout_s=0.001)
