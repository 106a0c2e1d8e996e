"""The bionic knee's actuator in the plant: the MR damper's extension assist, its work account."""

import math

import pytest

from brhl_ros.errors import ParameterError
from brhl_ros.sim.biped_settings import ProstheticKneeSettings
from brhl_ros.sim.prosthetic_knee import ProstheticKnee

DT = 0.001


def _knee(kind: str, **kw) -> ProstheticKnee:
    return ProstheticKnee(ProstheticKneeSettings(kind=kind, **kw), DT, 0.2)


def test_the_mr_knee_spring_pulls_a_flexed_knee_towards_extension():
    """At 0.3 rad flexed the MR damper knee's plant torque is -k q (the damper is the solver's)."""
    knee = _knee("mr_damper", mr_assist_stiffness_nm_per_rad=2.45)
    assert knee.torque(0.3, 1.0) == pytest.approx(-2.45 * 0.3)


def test_the_mr_knee_spring_is_not_in_the_dampers_work():
    """With no brake torque the step's work is 0 whatever the spring does (passivity check)."""
    knee = _knee("mr_damper", mr_assist_stiffness_nm_per_rad=2.45)
    knee.begin_period()
    knee.torque(0.3, -1.0)
    knee.close_step(0.299, solver_torque_nm=0.0)
    assert knee.work_j == 0.0
    knee.torque(0.299, -1.0)
    knee.close_step(0.298, solver_torque_nm=0.5)  # a brake opposing the extension
    assert knee.work_j == pytest.approx(0.5 * (0.298 - 0.299))
    assert knee.power_max_w <= 0.0


def test_no_spring_when_its_stiffness_is_zero_and_none_on_the_motor():
    """A zero stiffness leaves the MR knee torque 0 away from the stop; the motor has no spring."""
    assert _knee("mr_damper", mr_assist_stiffness_nm_per_rad=0.0).torque(0.3, 0.0) == 0.0
    assert _knee("motor").torque(0.3, 0.0) == 0.0


def test_a_negative_spring_is_refused_quoting_it():
    """A negative extension-assist stiffness raises ParameterError with the value."""
    with pytest.raises(ParameterError, match=r"mr_assist_stiffness_nm_per_rad \(-1.0\)"):
        ProstheticKneeSettings(kind="mr_damper", mr_assist_stiffness_nm_per_rad=-1.0)
    with pytest.raises(ParameterError, match="nan"):
        ProstheticKneeSettings(kind="mr_damper", mr_assist_stiffness_nm_per_rad=math.nan)


def _tripped(kind: str, flexion_only: bool = True) -> ProstheticKnee:
    """Return a knee fully in its watchdog's safe state (a step ramp, a one-period timeout)."""
    from brhl_ros.models.knee_watchdog import WatchdogParams

    wd = WatchdogParams(period_s=0.005, timeout_s=0.005, ramp_s=0.0, flexion_only=flexion_only)
    knee = ProstheticKnee(ProstheticKneeSettings(kind=kind, watchdog=wd), DT, 0.2)
    assert knee.watch(False) == 1.0
    return knee


def test_the_safe_mr_damper_resists_flexion_at_b_max_and_extension_at_b_min():
    """The safe MR damper resists flexion at b_max and extension at b_min."""
    # Fully safe: a flexing knee's brake bound is b_max |w|, an extending one's b_min |w|; with
    # flexion_only off both are b_max |w|.
    knee = _tripped("mr_damper")
    s = knee.settings.mr_damper
    knee.law.step(10.0, 0.3, 0.0, 0.0, 0.2)  # the damping's lag settled at the safe command
    assert knee.brake_bound_nm(1.0) == pytest.approx(min(s.b_max_nm_s_per_rad, s.torque_limit_nm))
    assert knee.brake_bound_nm(-1.0) == pytest.approx(s.b_min_nm_s_per_rad)
    both = _tripped("mr_damper", flexion_only=False)
    both.law.step(10.0, 0.3, 0.0, 0.0, 0.2)
    assert both.brake_bound_nm(-1.0) == pytest.approx(knee.brake_bound_nm(1.0))


def test_the_safe_motor_damps_flexion_only():
    """The safe motor knee damps flexion only."""
    # Fully safe, the motor's torque is its implicit safe damping against a flexing knee and 0
    # against an extending one (away from the stop).
    knee = _tripped("motor")
    assert knee.torque(0.5, 1.0) < 0.0
    assert knee.torque(0.5, -1.0) == 0.0
    assert _tripped("motor", flexion_only=False).torque(0.5, -1.0) > 0.0
