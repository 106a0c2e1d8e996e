"""Parameters of the ``pam_driver`` node (pure: no rclpy) and the valve model they build."""

from __future__ import annotations

from ..models.valve import VALVE_MODES, ValveParams
from .rig import RIG_PARAM
from .schema import ParamSpec

_DEFAULT_VALVE = ValveParams()

PARAMS = (
    RIG_PARAM,
    ParamSpec(
        "valves",
        "default",
        "valve model: ideal (no dynamics) or default (dead time + lag)",
        choices=VALVE_MODES,
    ),
    ParamSpec("dead_time_s", _DEFAULT_VALVE.dead_time_s, "valve dead time", "s", min=0.0, max=0.5),
    ParamSpec(
        "tau_inflate_s",
        _DEFAULT_VALVE.tau_inflate_s,
        "pressure time constant while filling",
        "s",
        min=1e-4,
        max=5.0,
    ),
    ParamSpec(
        "tau_deflate_s",
        _DEFAULT_VALVE.tau_deflate_s,
        "pressure time constant while venting",
        "s",
        min=1e-4,
        max=5.0,
    ),
    ParamSpec(
        "deadband_pa",
        _DEFAULT_VALVE.deadband_pa,
        "valve hysteresis: set-point change it ignores",
        "Pa",
        min=0.0,
        max=1e5,
    ),
    ParamSpec(
        "valve_lead",
        0.75,
        "lead compensation gain K of the valve commands (0 = off, 1 = cancels the lag)",
        min=0.0,
        max=2.0,
    ),
    ParamSpec(
        "valve_lead_filter_s",
        0.01,
        "time constant of the low-pass on the rate the lead uses (0 = one-period difference)",
        "s",
        min=0.0,
        max=0.5,
    ),
    ParamSpec(
        "base_pressure_pa",
        0.0,
        "co-contraction pressure of both muscles (0 = the joint model's default)",
        "Pa",
        min=0.0,
        max=6.0e5,
    ),
    ParamSpec(
        "period_s", 0.005, "control period (one valve update per command)", "s", min=1e-4, max=0.1
    ),
    ParamSpec("faults", [], "the run's faults, starts in seconds (brhl_ros.loop.faults; brhl run "
              "--fault): the valve faults act on the muscles' pressures", read_only=True),
)


def valve_params(values, max_pressure_pa: float) -> ValveParams:
    """Return the ValveParams for a set of this node's parameter values."""
    return ValveParams(
        dead_time_s=values["dead_time_s"],
        tau_inflate_s=values["tau_inflate_s"],
        tau_deflate_s=values["tau_deflate_s"],
        deadband_pa=values["deadband_pa"],
        max_pressure_pa=max_pressure_pa,
        ideal=values["valves"] == "ideal",
    )
