"""The prosthesis controller's core: inputs joined by stamp, each scheme's law, restarts."""

import math

import pytest

from brhl_ros.errors import ParameterError
from brhl_ros.loop.ibl import IblCore, KneeSenses, ibl_settings
from brhl_ros.loop.lockstep import Arrival
from brhl_ros.models.gait_phase import Phase
from brhl_ros.params.ibl_controller import PARAMS
from brhl_ros.params.schema import with_defaults

P = 5_000_000
STANDING = KneeSenses(math.radians(5.0), 0.0, 0.1, math.radians(20.0))


def core(scheme, **values):
    """Return a core for ``scheme`` with the node's default parameters and ``values`` laid over."""
    return IblCore(ibl_settings(with_defaults(PARAMS, {"scheme": scheme, **values})))


def test_a_state_waits_for_the_load_of_its_stamp():
    """The impedance scheme answers the state at t only once the pylon load at t has arrived."""
    c = core("impedance")
    assert c.add_state(0, STANDING) == (Arrival.QUEUED, [])
    (answer,) = c.add_load(0, 300.0)
    assert answer.stamp_ns == 0


def test_echo_also_waits_for_the_artificial_foot_force():
    """Echo needs the artificial foot's force of the same stamp as well as the load."""
    c = core("echo")
    c.add_state(0, STANDING)
    assert c.add_load(0, 300.0) == []
    assert [a.stamp_ns for a in c.add_foot_force(0, 500.0)] == [0]


def test_impedance_command_is_the_early_stance_law():
    """In early stance the torque is k (theta_eq - theta) - b theta' with the phase's gains."""
    values = with_defaults(PARAMS, {"scheme": "impedance"})
    c = IblCore(ibl_settings(values))
    senses = KneeSenses(math.radians(12.0), 0.5, 0.2, 0.0)
    c.add_state(0, senses)
    (a,) = c.add_load(0, 50.0)
    k = values["impedance.early_stance.stiffness_nm_per_rad"]
    b = values["impedance.early_stance.damping_nm_s_per_rad"]
    eq = values["impedance.early_stance.equilibrium_rad"]
    assert a.phase.index == Phase.EARLY_STANCE
    assert a.command == pytest.approx(k * (eq - senses.knee_rad) - b * 0.5)


def test_damper_commands_the_phase_level():
    """The damper scheme's command is the damping level of its phase (N m s/rad)."""
    values = with_defaults(PARAMS, {"scheme": "damper"})
    c = IblCore(ibl_settings(values))
    c.add_state(0, STANDING)
    (a,) = c.add_load(0, 300.0)
    assert a.command == values["damper.early_stance_nm_s_per_rad"]


def test_answers_once_per_stamp_and_repeats_nothing_new():
    """Two cycles give two answers; the last state sent again is a REPEAT with no answer."""
    c = core("damper")
    for k in range(2):
        c.add_load(k * P, 300.0)
        c.add_state(k * P, STANDING)
    assert c.answered == 2
    assert c.add_state(P, STANDING) == (Arrival.REPEAT, [])


def test_time_going_back_starts_the_scheme_afresh():
    """A state stamped before the last one restarts: the echo controller's history is empty."""
    c = core("echo")
    for k in range(20):
        c.add_load(k * P, 300.0)
        c.add_foot_force(k * P, 0.0)
        c.add_state(k * P, STANDING)
    assert c.echo.delay_line.sample(0.05) is not None  # 95 ms of history
    c.add_load(0, 300.0)
    c.add_foot_force(0, 0.0)
    arrival, answers = c.add_state(0, STANDING)
    assert arrival is Arrival.RESTART and len(answers) == 1
    assert c.echo.delay_line.sample(0.05) is None  # only the new run's one sample


def test_a_level_outside_the_dampers_range_is_refused():
    """A damper level above b_max is refused by the law, quoting it."""
    with pytest.raises(ParameterError, match="swing_flexion"):
        ibl_settings(
            with_defaults(PARAMS, {"scheme": "damper", "damper.swing_flexion_nm_s_per_rad": 500.0})
        )


def test_a_change_of_scheme_switches_the_law():
    """configure() with another scheme makes the next answer that scheme's command."""
    c = core("damper")
    values = with_defaults(PARAMS, {"scheme": "impedance"})
    c.configure(ibl_settings(values))
    c.add_state(0, STANDING)
    (a,) = c.add_load(0, 50.0)
    k = values["impedance.early_stance.stiffness_nm_per_rad"]
    eq = values["impedance.early_stance.equilibrium_rad"]
    assert a.command == pytest.approx(k * (eq - STANDING.knee_rad))


def test_a_waiting_state_names_the_inputs_its_scheme_lacks():
    """Echo's state lacks load and foot force until they come; impedance needs no foot force."""
    echo = core("echo")
    echo.add_state(0, STANDING)
    w = echo.waiting("/s", "/load", "/foot")
    assert w is not None and (w.have, w.lacking) == (("/s",), ("/load", "/foot"))
    echo.add_foot_force(0, 500.0)
    w = echo.waiting("/s", "/load", "/foot")
    assert w is not None and (w.have, w.lacking) == (("/s", "/foot"), ("/load",))
    impedance = core("impedance")
    impedance.add_state(0, STANDING)
    w = impedance.waiting("/s", "/load", "/foot")
    assert w is not None and w.lacking == ("/load",)


def test_the_answer_carries_what_the_scheme_read_under_a_sensor_fault():
    """The answer carries what the scheme read, and acts on it, under a sensor bias."""
    # A 5 deg bias on the knee angle: the answer's sensed knee is the true one plus 5 deg, the
    # other readings are true, and the impedance torque is the law's at the biased angle.
    plain = core("impedance")
    biased = core("impedance", faults=["sensor_bias:knee_angle@0+1,offset=5"])
    seen = STANDING._replace(knee_rad=STANDING.knee_rad + math.radians(5.0))
    plain.add_state(0, seen)
    (want,) = plain.add_load(0, 300.0)
    biased.add_state(0, STANDING)
    (got,) = biased.add_load(0, 300.0)
    assert got.sensed == pytest.approx(
        (seen.knee_rad, STANDING.knee_velocity_rad_s, STANDING.thigh_rad, 300.0), abs=1e-15)
    assert got.command == want.command


def test_a_missing_reading_answers_nan_and_leaves_the_law_untouched():
    """A missing reading answers NaN, is counted, and leaves the law untouched."""
    # A pylon-load dropout over the second stamp answers NaN there (no command, the
    # watchdog's), counts it, and the third stamp's command is the one a core that never saw
    # the second gives.
    faulty = core("damper", faults=["sensor_dropout:pylon_load@0.004+0.002"])
    clean = core("damper")
    for c in (faulty, clean):
        c.add_state(0, STANDING)
        c.add_load(0, 300.0)
    faulty.add_state(P, STANDING)
    (lost,) = faulty.add_load(P, 300.0)
    assert math.isnan(lost.command) and math.isnan(lost.sensed[3]) and faulty.unsensed == 1
    (after,) = (faulty.add_state(2 * P, STANDING), faulty.add_load(2 * P, 300.0))[1]
    clean.add_state(2 * P, STANDING)
    (want,) = clean.add_load(2 * P, 300.0)
    assert after.command == want.command and after.phase == want.phase


def test_a_heel_strike_start_is_refused_by_the_controller_alone():
    """The controller has no cadence: a fault starting at a heel strike is refused, naming it."""
    from brhl_ros.errors import ConfigError

    with pytest.raises(ConfigError, match="bionic_hs1"):
        core("echo", faults=["sensor_noise:knee_angle@bionic_hs1+0.1"])
