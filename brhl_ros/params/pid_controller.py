"""Parameters of the ``pid_controller`` node (pure: no rclpy) and the PID gains they build."""

from __future__ import annotations

import math

from .. import topics
from ..errors import ParameterError
from ..models.pid import ANTIWINDUP_MODES, DERIVATIVE_MODES, PidGains
from ..rigs import Rig
from ..models.gait import CADENCE_MAX, CADENCE_MIN
from .gait_reference import GAIT_TABLE_PARAM
from .rig import BIONIC_KNEE_MODEL_PARAM, PLAN_PARAMS, RIG_PARAM
from .schema import ParamSpec

JOINTS = topics.CONTROLLED_JOINTS  # (hip, knee)
#: How the walking rig's controller feeds its stance feet's ground forces forward.
STANCE_FEEDFORWARD_MODES = ("planned", "measured", "off")
#: The parameter prefix of each controlled joint of each rig (the biped's artificial leg keeps the
#: hanging rig's ``hip.*`` and ``knee.*`` gains).
GAIN_PREFIX = {
    Rig.HANGING: {topics.HIP: "hip", topics.KNEE: "knee"},
    Rig.BIPED: {
        topics.ARTIFICIAL_HIP: "hip",
        topics.ARTIFICIAL_KNEE: "knee",
        topics.BIONIC_HIP: "bionic_hip",
    },
}

#: Default gains: those of the default experiment (config/brhl.yaml: default valves, feedforward
#: on; docs/control.md). The source's ideal-valve, PID-only gains are in
#: config/ideal_valves_pid.yaml.
DEFAULT_GAINS = {
    # the hip's derivative filter N = 100 (filter time 0.2 ms): with N = 10 its 2 ms lag fed a
    # 28 Hz hip-knee oscillation into the valves' set points (docs/control.md, set-point chatter)
    "hip": dict(kp=8000.0, ti_s=0.2, td_s=0.02, u_lim=250.0, ff_advance_s=0.0, n_filter=100.0),
    "knee": dict(kp=500.0, ti_s=1.0, td_s=0.1, u_lim=150.0, ff_advance_s=0.015, n_filter=10.0),
    # the bionic leg swings about a sixth of the artificial leg's inertia about the hip: the
    # artificial hip's kp 8000 made it a 40-50 Hz limit cycle (saturating at +-250 N m)
    "bionic_hip": dict(
        kp=2000.0, ti_s=0.2, td_s=0.02, u_lim=250.0, ff_advance_s=0.0, n_filter=10.0
    ),
}


def _joint_specs(joint: str) -> tuple[ParamSpec, ...]:
    d = DEFAULT_GAINS[joint]
    return (
        ParamSpec(f"{joint}.kp", d["kp"], f"{joint} proportional gain Kp", "N m/rad", min=0.0),
        ParamSpec(
            f"{joint}.ti_s", d["ti_s"], f"{joint} integral time Ti (0 = no integral)", "s", min=0.0
        ),
        ParamSpec(f"{joint}.td_s", d["td_s"], f"{joint} derivative time Td", "s", min=0.0),
        ParamSpec(
            f"{joint}.n_filter",
            d["n_filter"],
            f"{joint} derivative filter N (filter time Td/N)",
            min=1e-3,
        ),
        ParamSpec(
            f"{joint}.tt_s",
            0.0,
            f"{joint} back-calculation tracking time Tt (0 = sqrt(Ti Td))",
            "s",
            min=0.0,
        ),
        ParamSpec(
            f"{joint}.ff_advance_s",
            d["ff_advance_s"],
            f"{joint} feedforward taken from the reference this far ahead (actuator lag)",
            "s",
            min=0.0,
            max=0.1,
        ),
        ParamSpec(f"{joint}.u_min_nm", -d["u_lim"], f"{joint} torque demand lower limit", "N m"),
        ParamSpec(f"{joint}.u_max_nm", d["u_lim"], f"{joint} torque demand upper limit", "N m"),
    )


PARAMS = (
    (
        RIG_PARAM,
        BIONIC_KNEE_MODEL_PARAM,
        *PLAN_PARAMS,
        ParamSpec(
            "feedforward",
            True,
            "add the leg's inverse-dynamics torque at the reference to the PID output",
        ),
        ParamSpec(
            "stance_feedforward",
            STANCE_FEEDFORWARD_MODES[0],
            "biped: each stance foot's ground force on its leg's joints (-J^T F; needs "
            "feedforward): planned = the walking reference's planned force on both hips and the "
            "artificial knee, measured = the force plate's on both hips, off",
            choices=STANCE_FEEDFORWARD_MODES,
            read_only=True,
        ),
        ParamSpec(
            "cadence_steps_per_min",
            105.0,
            "biped, stance_feedforward planned: the walking reference's cadence",
            "steps/min",
            min=CADENCE_MIN,
            max=CADENCE_MAX,
            read_only=True,
        ),
        ParamSpec(
            "antiwindup", "back_calculation", "integrator anti-windup", choices=ANTIWINDUP_MODES
        ),
        ParamSpec(
            "derivative_on",
            "error",
            "derivative of the error or of the measurement",
            choices=DERIVATIVE_MODES,
        ),
        ParamSpec(
            "period_s",
            0.005,
            "control period, used as dt of the first cycle",
            "s",
            min=1e-4,
            max=0.1,
        ),
    )
    + _joint_specs("hip")
    + _joint_specs("knee")
    + _joint_specs("bionic_hip")
    # the walking reference's healthy-side cycle (its planned stance feedforward is built on it)
    + (GAIT_TABLE_PARAM,)
)


def gains_from_params(values, joint: str) -> PidGains:
    """Return the PidGains of ``joint`` from parameter values.

    A bad value raises ParameterError, which quotes it.
    """
    ti = values[f"{joint}.ti_s"]
    return PidGains(
        kp=values[f"{joint}.kp"],
        ti_s=math.inf if ti == 0.0 else ti,
        td_s=values[f"{joint}.td_s"],
        n_filter=values[f"{joint}.n_filter"],
        u_min=values[f"{joint}.u_min_nm"],
        u_max=values[f"{joint}.u_max_nm"],
        antiwindup=values["antiwindup"],
        tt_s=values[f"{joint}.tt_s"],
        derivative_on=values["derivative_on"],
    )


def validate_params(values) -> str | None:
    """Cross-field check of a full parameter set: the reason it is refused, or None."""
    for joint in DEFAULT_GAINS:
        try:
            gains_from_params(values, joint)
        except ParameterError as exc:
            return f"{joint}: {exc}"
    return None
