"""Fault specs: kinds, targets, windows, heel-strike starts, options, and what the cores get."""

import math

import pytest

from brhl_ros.errors import ConfigError
from brhl_ros.loop.faults import (
    check_faults,
    event_time_s,
    fault_windows,
    command_loss_windows,
    parse_fault,
    sensor_faults,
)


def test_a_fault_spec_gives_its_window_and_its_lost_stamps():
    """A fault spec gives its window and its lost stamps."""
    f = parse_fault("command_loss:knee@0.5+0.1")
    assert (f.kind, f.target, f.start_s, f.end_s) == ("command_loss", "knee", 0.5, 0.6)
    assert command_loss_windows([f]) == ((500_000_000, 600_000_000),)


def test_the_nth_heel_strike_is_placed_from_the_start_phase():
    """The n-th heel strike of a leg is placed from the rig's start phase."""
    # From phase 0.25 at t = 0, cycle 1.2 s: the first bionic heel strike (phase 0.5) is at 0.3
    # s, the third 2.4 s later, and +50 % adds 0.6 s; the first artificial one (phase 0) at 0.9
    # s.
    assert event_time_s("bionic", 1, 0.0, 1.2, 0.25) == pytest.approx(0.3)
    assert event_time_s("bionic", 3, 50.0, 1.2, 0.25) == pytest.approx(3.3)
    assert event_time_s("artificial", 1, 0.0, 1.2, 0.25) == pytest.approx(0.9)


def test_a_heel_strike_start_resolves_to_seconds_and_keeps_its_name():
    """A heel-strike start resolves to seconds, keeps its name and reads back the same."""
    # ``bionic_hs2+25%+0.1`` on a 1.2 s cycle starts at 1.8 s; its canonical spec says so,
    # names the event, and reads back to the same stamp window.
    (f,) = check_faults(["command_loss:knee@bionic_hs2+25%+0.1"], 10.0, 1.2, 0.25)
    assert (f.start_s, f.duration_s) == (pytest.approx(1.8), 0.1)
    assert f.canonical == "command_loss:knee@1.8+0.1,at=bionic_hs2+25%"
    (g,) = check_faults([f.canonical], 10.0)
    assert fault_windows([g]) == fault_windows([f]) == (
        ("fault: command_loss knee", "knee commands lost", 1_800_000_000, 1_900_000_000),)


def test_sensor_fault_severities_are_in_a_persons_units_with_defaults():
    """Sensor fault severities are in a person's units, SI inside, with defaults."""
    # sigma=2 (deg) on the knee angle is 2 pi / 180 rad; a bias without an offset takes the
    # default 100 N on the load; stuck has no severity.
    got = sensor_faults(check_faults([
        "sensor_noise:knee_angle@0+1,sigma=2,seed=3", "sensor_bias:pylon_load@0.5+0.1",
        "sensor_stuck:knee_rate@1+0.5", "command_loss:knee@0+0.1",
    ], 2.0))
    assert [(f.kind, f.sense, f.start_ns, f.end_ns) for f in got] == [
        ("noise", "knee_angle", 0, 1_000_000_000), ("bias", "pylon_load", 500_000_000,
                                                    600_000_000),
        ("stuck", "knee_rate", 1_000_000_000, 1_500_000_000)]
    assert got[0].severity == pytest.approx(math.radians(2.0)) and got[0].seed == 3
    assert got[1].severity == 100.0 and got[2].severity == 0.0


def test_every_fault_window_is_named_for_diagnostics():
    """Each fault gives its /diagnostics name, message and stamp window."""
    got = fault_windows(check_faults(["sensor_dropout:thigh_angle@1+0.05",
                                      "command_loss:knee@0.5+0.1"], 2.0))
    assert got == (("fault: sensor_dropout thigh_angle", "no reading for the prosthesis",
                    1_000_000_000, 1_050_000_000),
                   ("fault: command_loss knee", "knee commands lost", 500_000_000, 600_000_000))


@pytest.mark.parametrize("spec, words", [
    ("loss:knee@1+0.1", "kind ('loss') must be one of command_loss"),
    ("command_loss:hip@1+0.1", "target ('hip') of command_loss must be one of knee"),
    ("command_loss:knee@1", "must be KIND:TARGET@START+DURATION_S"),
    ("command_loss:knee@x+0.1", "must be seconds or a heel strike"),
    ("command_loss:knee@1+0", "duration (0 s) must be > 0 s"),
    ("command_loss:knee@2.2+0.1", "window [2.2, 2.3] s must end within the run (0 .. 2.28 s)"),
    ("command_delay:knee@1+0.1,periods=1.5", "periods ('1.5') must be a whole number"),
    ("valve_leak:both@1+0.1,tau=0", "tau ('0') must be > 0 s"),
    ("valve_stuck:hip@1+0.1", "target ('hip') of valve_stuck must be one of flexor"),
    ("sensor_noise:ankle@1+0.1", "target ('ankle') of sensor_noise must be one of knee_angle"),
    ("sensor_noise:knee_angle@1+0.1,offset=2", "KEY one of sigma, seed"),
    ("sensor_stuck:knee_angle@1+0.1,sigma=2", "none for sensor_stuck"),
    ("sensor_noise:knee_angle@1+0.1,sigma=-1", "sigma ('-1') must be a finite number >= 0"),
    ("sensor_bias:pylon_load@1+0.1,offset=x", "offset ('x') must be a number"),
    ("command_loss:knee@bionic_hs0+0.1", "heel strikes count from 1"),
    ("command_loss:knee@left_hs1+0.1", "must be seconds or a heel strike, LEG_hsN[+P%]"),
    ("command_loss:knee@bionic_hs1+120%+0.1", "percent (120) must be in [0, 100)"),
])
def test_a_bad_fault_spec_is_one_line_naming_it(spec, words):
    """A bad kind, target, window, option or heel-strike start is one line naming it."""
    with pytest.raises(ConfigError) as exc:
        check_faults([spec], 2.28, 1.2, 0.25)
    assert words in str(exc.value) and spec in str(exc.value) and "\n" not in str(exc.value)


def test_a_heel_strike_start_without_a_cadence_is_refused():
    """A node without the run's cadence cannot place a heel strike: it says so."""
    with pytest.raises(ConfigError, match="needs the run's cadence"):
        check_faults(["command_loss:knee@bionic_hs1+0.1"], 5.0)


def test_valve_fault_specs_give_the_drivers_faults_in_si():
    """A leak's tau in s, a supply in kPa (Pa inside), defaults without options."""
    from brhl_ros.loop.faults import valve_faults

    got = valve_faults(check_faults(["valve_leak:both@1+0.5,tau=0.2", "valve_supply:flexor@1+0.5",
                                     "valve_stuck:extensor@2+0.1"], 5.0))
    assert [(f.kind, f.valve, f.value) for f in got] == [
        ("leak", "both", 0.2), ("supply", "flexor", 4.0e5), ("stuck", "extensor", 0.0)]
