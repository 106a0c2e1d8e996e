"""Valve faults on the muscles' pressures, and the driver's alarm against the valves' model."""

import math

import pytest

from brhl_ros.errors import ParameterError
from brhl_ros.loop.driver import DriverSettings, PamChain
from brhl_ros.models.valve import ValveParams
from brhl_ros.models.valve_faults import AlarmParams, ValveAlarm, ValveFault, ValveFaults

P = 5_000_000
H = 0.005


def test_a_stuck_valve_holds_the_pressure_it_had_at_the_window():
    """Stuck: the window's pressure before its first period, whatever the valve gives."""
    f = ValveFaults([ValveFault("stuck", "flexor", 2 * P, 10 * P)])
    assert f.pressure(0, 2 * P, 3.0e5, 5.0e5, H) == 3.0e5
    assert f.pressure(0, 3 * P, 3.1e5, 6.0e5, H) == 3.0e5
    assert f.pressure(1, 3 * P, 3.1e5, 6.0e5, H) == 6.0e5  # the extensor is not stuck


def test_a_leak_vents_by_its_time_constant_each_period():
    """Leak (tau 0.5 s): p exp(-h / tau) after each period, both valves under "both"."""
    f = ValveFaults([ValveFault("leak", "both", 0, 10 * P, 0.5)])
    for k in (0, 1):
        assert f.pressure(k, P, 0.0, 4.0e5, H) == pytest.approx(4.0e5 * math.exp(-H / 0.5))


def test_a_supply_drop_caps_the_set_point():
    """Supply at 4 bar: a 5 bar set point reaches the valve as 4 bar, a 3 bar one as it is."""
    f = ValveFaults([ValveFault("supply", "extensor", 0, P + 1, 4.0e5)])
    assert f.setpoint(1, P, 5.0e5) == 4.0e5 and f.setpoint(1, P, 3.0e5) == 3.0e5
    assert f.setpoint(1, 2 * P, 5.0e5) == 5.0e5 and f.setpoint(0, P, 5.0e5) == 5.0e5


def test_a_bad_valve_fault_is_refused_naming_it():
    """An unknown valve, a non-positive leak time constant and a negative supply are refused."""
    for kw, word in (({"valve": "hip"}, "valve ('hip')"), ({"kind": "leak"}, "tau_s (0.0)"),
                     ({"kind": "supply", "value": -1.0}, "supply_pa (-1.0)")):
        args = {"kind": "stuck", "valve": "flexor", "start_ns": 0, "end_ns": P, **kw}
        with pytest.raises(ParameterError, match=word.replace("(", r"\(").replace(")", r"\)")):
            ValveFault(**args)


def test_the_alarm_goes_off_after_n_periods_out_of_band_and_clears_after_n_within():
    """The alarm goes on after N periods out of band, off after N within, dated from the first."""
    # Band 20 kPa, 3 periods: on after the third period out of band, dated from the first; off
    # after the third period back within it, dated from the first of those.
    alarm = ValveAlarm(AlarmParams(band_pa=2.0e4, time_s=3 * H, period_s=H))
    out = [0, 0, 1, 1, 1, 1, 0, 0, 0, 0]
    for i, o in enumerate(out):
        alarm.check(i * P, (3.0e4 if o else 0.0, 0.0), (0.0, 0.0))
        if i == 3:
            assert alarm.active == [False, False]
        if i == 4:
            assert alarm.active == [True, False]
    assert alarm.alarms == [("flexor", 2 * P, 6 * P)] and alarm.active == [False, False]


def test_the_chain_under_a_stuck_valve_raises_the_alarm_and_is_unchanged_before_it():
    """A stuck flexor: the fault-free pressures before it, held after it, the flexor's alarm."""
    settings = DriverSettings(valve=ValveParams(), period_s=H)
    free = PamChain(settings)
    stuck = PamChain(DriverSettings(valve=ValveParams(), period_s=H, valve_faults=(
        ValveFault("stuck", "flexor", 10 * P, 40 * P),)))
    for i in range(40):
        demand = 30.0 * math.sin(2 * math.pi * i / 40)
        a, b = free.step(demand, 0.3, i * P), stuck.step(demand, 0.3, i * P)
        if i < 10:
            assert (a.flexor_pa, a.extensor_pa) == (b.flexor_pa, b.extensor_pa)
        if i == 9:
            before = b.flexor_pa
        if i == 10:
            held = b.flexor_pa
            assert held == before  # held at the pressure it had when the window began
        if i > 10:
            assert b.flexor_pa == held
    assert [v for v, *_ in stuck.alarm.alarms] == ["flexor"] and not free.alarm.alarms


def test_a_new_run_forgets_a_stuck_valves_hold():
    """After reset() a stuck valve holds the new run's pressure, as a fresh chain's does."""
    settings = DriverSettings(valve=ValveParams(), period_s=H, valve_faults=(
        ValveFault("stuck", "flexor", 10 * P, 40 * P),))
    used, fresh = PamChain(settings), PamChain(settings)
    for i in range(20):
        used.step(30.0 * math.sin(2 * math.pi * i / 40), 0.3, i * P)
    used.reset()
    for i in range(20):
        demand = -20.0 + 2.0 * i
        assert used.step(demand, 0.3, i * P) == fresh.step(demand, 0.3, i * P)
