"""Faults in the one-process walking loop: a command delay by rule, a stuck reading."""

from __future__ import annotations

import math

import numpy as np
import pytest

from brhl_ros.config import load_layers
from brhl_ros.loop.biped_replica import run_biped_loop
from brhl_ros.resources import share_file

P = 5_000_000
CYCLES = 0.6


@pytest.fixture(scope="module")
def free():
    """Give the damper scheme's fault-free run, the reference of the faulty ones."""
    return run_biped_loop(load_layers(share_file("config", "brhl.yaml")), CYCLES, "damper")


def _with(fault):
    config = load_layers(share_file("config", "brhl.yaml"))
    config.setdefault("plant", {})["faults"] = [fault]
    return run_biped_loop(config, CYCLES, "damper")


def test_a_command_delay_gives_the_knee_the_command_of_n_periods_earlier(free):
    """A command delay gives the knee the command of N periods earlier, deterministically."""
    # Delayed 3 periods over [0.3, 0.4) s: until the window the knee's commands are the fault-
    # free run's, at its first stamp the knee gets the command of the stamp 3 periods earlier,
    # and the run is deterministic (a second one gives the same trace).
    faulty = _with("command_delay:knee@0.3+0.1,periods=3")
    t = faulty.stamp_ns
    i = int(np.flatnonzero(t == 300_000_000)[0])
    assert np.array_equal(faulty.knee_command[:i], free.knee_command[:i])
    # a trace's row holds the command applied over the period before its state: row i + 1 is
    # the command applied at stamp i
    assert faulty.knee_command[i + 1] == free.knee_command[i + 1 - 3]
    again = _with("command_delay:knee@0.3+0.1,periods=3")
    assert np.array_equal(again.position, faulty.position)


def test_a_stuck_load_reads_one_value_through_its_window(free):
    """A stuck load reads one value through its window while the true load moves."""
    # The pylon load stuck over [0.2, 0.3) s: the sensed load is the true one at 0.2 s for all
    # 20 stamps, and the true load (the plant's) still moves.
    faulty = _with("sensor_stuck:pylon_load@0.2+0.1")
    t = faulty.stamp_ns[:-1]
    w = (t >= 200_000_000) & (t < 300_000_000)
    sensed = faulty.sensed[w, 3]
    assert w.sum() == 20 and np.all(sensed == faulty.pylon_n[:-1][w][0])
    assert np.ptp(faulty.pylon_n[:-1][w]) > 1.0
    assert not math.isnan(free.sensed[0, 3])


def _plant(faults):
    from brhl_ros.loop.plants import make_plant
    from brhl_ros.params import plant as plant_params
    from brhl_ros.params.schema import with_defaults
    from brhl_ros.rigs import Rig

    values = with_defaults(plant_params.PARAMS, {"rig": "biped", "duration_s": 1.0,
                                                 "faults": faults})
    return make_plant(Rig.BIPED, values)


def test_a_trip_delivers_its_impulse_backward_and_a_belt_step_its_speed():
    """A trip delivers its impulse backward on its foot; a belt step sets, then restores, it."""
    # 0.15 N s over [0.100, 0.120) s: the 4 periods of stamps 0.100 .. 0.115 s each carry
    # -0.15 / 0.020 = -7.5 N on the bionic foot, nothing before or after; the belt is 10 % faster
    # over [0.105, 0.110) s only.
    plant = _plant(["trip:bionic_foot@0.1+0.02", "belt_step:belt@0.105+0.005,percent=10"])
    try:
        base = plant.sim.belt_speed_m_s
        impulse, belts = 0.0, []
        for _ in range(30):
            t = plant.sim.time_ns
            plant.set_hip_torques(t, 0.0, 0.0)
            plant.set_pressures(t, 2e5, 2e5)
            plant.advance()
            for link, (fx, fz) in plant.sim.external_forces:
                assert (link, fz) == ("bionic_foot", 0.0) and 100_000_000 <= t < 120_000_000
                impulse += fx * 0.005
            belts.append(plant.sim.belt_speed_m_s / base)
    finally:
        plant.close()
    assert impulse == pytest.approx(-0.15, rel=1e-12)
    assert belts[21] == pytest.approx(1.1) and belts[20] == belts[22] == 1.0


def test_an_impulse_window_without_a_stamp_is_refused():
    """A trip shorter than a period between two stamps is refused, naming it."""
    from brhl_ros.errors import ConfigError

    with pytest.raises(ConfigError, match="holds no control period's stamp"):
        _plant(["trip:bionic_foot@0.101+0.002"])


def test_the_artificial_legs_lost_pressures_are_not_awaited_and_the_last_ones_hold():
    """Lost pressures are not awaited and the last ones hold; delayed hips come N periods late."""
    # pam commands lost over [0.05, 0.07) s: those 4 stamps are never missing, the muscles keep
    # the pressures of 0.045 s; hip torques 2 periods late over [0.1, 0.2): at 0.1 s the hips get
    # the torque sent for 0.09 s.
    plant = _plant(["command_loss:pam@0.05+0.02", "command_delay:hips@0.1+0.1,periods=2"])
    try:
        for i in range(25):
            t = plant.sim.time_ns
            plant.set_hip_torques(t, float(i), -float(i))
            plant.set_pressures(t, 1e5 + 1e3 * i, 2e5)
            if 50_000_000 <= t < 70_000_000:
                assert plant.missing_commands() == []
                assert plant.sim.pressures_pa == (1e5 + 1e3 * 9, 2e5)
            if t == 100_000_000:
                assert tuple(plant.sim.hip_torque_nm) == (18.0, -18.0)
            plant.advance()
        assert plant.slots[1].lost == 4 and plant.slots[0].delayed == 5
    finally:
        plant.close()


def test_a_belt_ramp_rises_linearly_and_holds():
    """A belt ramp rises linearly over its window and holds its speed after it."""
    # +10 % over [0.05, 0.10) s: 1.05 at 0.075 s, 1.10 from 0.10 s on, 1.00 before.
    plant = _plant(["belt_ramp:belt@0.05+0.05,percent=10"])
    try:
        base = plant.sim.belt_speed_m_s
        speeds = {}
        for _ in range(30):
            t = plant.sim.time_ns
            plant.set_hip_torques(t, 0.0, 0.0)
            plant.set_pressures(t, 2e5, 2e5)
            plant.advance()
            speeds[t] = plant.sim.belt_speed_m_s / base
    finally:
        plant.close()
    assert speeds[45_000_000] == 1.0 and speeds[75_000_000] == pytest.approx(1.05)
    assert speeds[100_000_000] == speeds[145_000_000] == pytest.approx(1.1)


def test_a_belt_ramp_keeps_the_guides_set_point_continuous():
    """Changing the belt speed every period moves the guide's set point by v t alone, no jump."""
    # set point x0 + v t: before and after a change at t it is the same, whatever the pelvis does
    plant = _plant(["belt_ramp:belt@0.02+0.05,percent=10"])
    try:
        sim = plant.sim
        for _ in range(20):
            t = sim.time_ns
            plant.set_hip_torques(t, 0.0, 0.0)
            plant.set_pressures(t, 2e5, 2e5)
            before = sim._x0 + sim.belt_speed_m_s * sim.time_s
            plant.advance()  # the period's speed is set at its start, then the physics steps
            after_change = sim._x0 + sim.belt_speed_m_s * (sim.time_s - 0.005)
            assert after_change == pytest.approx(before, abs=1e-12)
    finally:
        plant.close()
