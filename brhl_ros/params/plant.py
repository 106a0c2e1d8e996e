"""Parameters of the ``plant`` node (pure: no rclpy) and the simulation settings they build."""

from __future__ import annotations

from typing import Any, Mapping

from ..errors import ParameterError
from ..models import gait
from ..models.ankle_push_off import AnklePushOffParams
from ..models.leg import REFERENCE_LEG
from ..models.knee_actuators import (
    KNEE_ACTUATOR_KINDS,
    MotorParams,
    MrDamperParams,
    PassiveKneeParams,
)
from ..models.knee_watchdog import WatchdogParams
from ..sim.biped_geometry import BipedGeometry
from ..sim.biped_settings import BipedSettings, ProstheticKneeSettings
from ..sim.settings import ANKLE_MODES, BUMPER_ENGAGE_MAX_RAD, SimSettings
from ..rigs import Rig
from .rig import BIONIC_KNEE_MODEL_PARAM, PLAN_PARAMS, RIG_PARAM
from .schema import ParamSpec

_LEG = REFERENCE_LEG
MODES = ("lockstep", "realtime")
_SIM = SimSettings()  # the simulation defaults the parameters below start from

PARAMS = (
    RIG_PARAM,
    BIONIC_KNEE_MODEL_PARAM,
    *PLAN_PARAMS,
    ParamSpec(
        "mode",
        "lockstep",
        "lockstep (the plant is the clock) or realtime (wall clock)",
        choices=MODES,
        read_only=True,
    ),
    ParamSpec("physics_dt_s", 0.001, "physics step", "s", min=1e-5, max=0.01, read_only=True),
    ParamSpec(
        "period_s",
        0.005,
        "control period: an integer number of physics steps",
        "s",
        min=1e-4,
        max=1.0,
        read_only=True,
    ),
    ParamSpec(
        "duration_s", 0.0, "simulated time to run (0 = forever)", "s", min=0.0, read_only=True
    ),
    ParamSpec(
        "command_timeout_s",
        5.0,
        "lockstep: wall-clock wait for a cycle's commands before giving up",
        "s",
        min=0.01,
        max=3600.0,
        read_only=True,
    ),
    ParamSpec(
        "start_timeout_s",
        30.0,
        "lockstep: wall-clock wait for the first cycle's commands (the nodes discover each other "
        "first; over a network that can take seconds)",
        "s",
        min=0.01,
        max=3600.0,
        read_only=True,
    ),
    ParamSpec(
        "autostart",
        True,
        "start when the loop is connected (false: wait for /brhl/start)",
        read_only=True,
    ),
    ParamSpec(
        "initial_from_gait",
        True,
        "start on the gait reference at t = 0 (angles and rates)",
        read_only=True,
    ),
    ParamSpec(
        "cadence_steps_per_min",
        gait.DEFAULT_CADENCE,
        "cadence of the gait used for the start and the ankle",
        "steps/min",
        min=gait.CADENCE_MIN,
        max=gait.CADENCE_MAX,
        read_only=True,
    ),
    ParamSpec(
        "initial_hip_rad",
        0.0,
        "initial hip angle (initial_from_gait false)",
        "rad",
        min=_LEG.hip_range.min_rad,
        max=_LEG.hip_range.max_rad,
        read_only=True,
    ),
    ParamSpec(
        "initial_knee_rad",
        0.0,
        "initial knee angle (initial_from_gait false)",
        "rad",
        min=_LEG.knee_range.min_rad,
        max=_LEG.knee_range.max_rad,
        read_only=True,
    ),
    ParamSpec(
        "initial_ankle_rad",
        0.0,
        "initial ankle angle (initial_from_gait false, ankle_mode torque)",
        "rad",
        min=_LEG.ankle_range.min_rad,
        max=_LEG.ankle_range.max_rad,
        read_only=True,
    ),
    ParamSpec(
        "ankle_mode",
        "locked",
        "ankle: locked at neutral, gait (stiff servo on the gait's ankle), torque",
        choices=ANKLE_MODES,
        read_only=True,
    ),
    ParamSpec(
        "ankle_torque_nm",
        0.0,
        "constant ankle torque in ankle_mode torque (+ dorsiflexion)",
        "N m",
        min=-300.0,
        max=300.0,
        read_only=True,
    ),
    ParamSpec(
        "solver_iterations",
        50,
        "constraint-solver iterations per physics step",
        min=1,
        max=10000,
        read_only=True,
    ),
    ParamSpec(
        "inner_iterations",
        3,
        "inner iterations of the loop-closure constraint per solver iteration",
        min=1,
        max=100,
        read_only=True,
    ),
    ParamSpec(
        "erp",
        1.0,
        "error reduction per step of the loop closure and joint limits",
        min=0.01,
        max=1.0,
        read_only=True,
    ),
    ParamSpec(
        "constraint_max_force_n",
        1.0e5,
        "force bound of the loop-closure constraint",
        "N",
        min=1.0,
        read_only=True,
    ),
    ParamSpec(
        "drive_damping_nm_s",
        0.0,
        "viscous damping on the drive shaft (0 = none)",
        "N m s/rad",
        min=0.0,
        max=100.0,
        read_only=True,
    ),
    ParamSpec(
        "bumper_engage_rad",
        _SIM.bumper_engage_rad,
        "knee angle where the extension bumper engages",
        "rad",
        min=0.0,
        max=BUMPER_ENGAGE_MAX_RAD,
        read_only=True,
    ),
    ParamSpec(
        "bumper_stiffness_nm_rad",
        _SIM.bumper_stiffness_nm_rad,
        "stiffness of the knee's extension bumper (0 = none: the URDF limit only)",
        "N m/rad",
        min=0.0,
        max=1e7,
        read_only=True,
    ),
    ParamSpec(
        "bumper_damping_nm_s",
        _SIM.bumper_damping_nm_s,
        "damping of the knee's extension bumper",
        "N m s/rad",
        min=0.0,
        max=1e5,
        read_only=True,
    ),
    ParamSpec(
        "split_drive_torque",
        _SIM.split_drive_torque,
        "apply the drive torque over fourbar_drive and fourbar_shank so the cut joint carries "
        "no load",
        read_only=True,
    ),
    ParamSpec(
        "exit_when_done",
        True,
        "exit after duration_s (false: stay idle until stopped, so that a recorder takes the last "
        "messages while their publisher still exists)",
        read_only=True,
    ),
    ParamSpec("gui", False, "open PyBullet's window (for a person watching)", read_only=True),
    ParamSpec(
        "urdf_path",
        "",
        "URDF of the leg (empty: the package's urdf/brhl_leg.urdf)",
        read_only=True,
    ),
)

_BIPED = BipedSettings()
#: ``biped.belt_speed_m_s`` that asks for the walking reference's design speed
BELT_SPEED_FROM_REFERENCE = -1.0
_GEOMETRY = BipedGeometry()
_KNEE = ProstheticKneeSettings()
_PASSIVE = _KNEE.passive
_MOTOR = MotorParams()
_MR = MrDamperParams()
_WATCHDOG = WatchdogParams()


def _b(name: str, default, description: str, unit: str = "", **kw) -> ParamSpec:
    return ParamSpec(f"biped.{name}", default, description, unit, read_only=True, **kw)


#: The walking rig's parameters (``rig`` biped; docs/walking_rig.md has their sources).
BIPED_PARAMS = (
    _b("urdf_path", "", "URDF of the rig (empty: the package's urdf/brhl_biped.urdf)"),
    _b("belt_speed_m_s", BELT_SPEED_FROM_REFERENCE,
       "the treadmill belt's speed; -1: the walking reference's design speed at the cadence, "
       "at which the stance feet do not slip (0.85 m/s at 105 steps/min)", "m/s",
       min=BELT_SPEED_FROM_REFERENCE, max=3.0),
    _b("bws_fraction", _BIPED.bws_fraction,
       "body-weight support: fraction of the robot's weight the vertical slider carries",
       min=0.0, max=0.9),
    _b("pelvis_mass_kg", _GEOMETRY.pelvis_mass_kg, "pelvis with both hip drives (needs the URDF "
       "regenerated: brhl urdf --rig biped)", "kg", min=1.0, max=100.0),
    _b("trunk_mass_kg", _GEOMETRY.trunk_mass_kg, "trunk on the pelvis: the head, arms and trunk "
       "the hips carry (needs the URDF regenerated: brhl urdf --rig biped)", "kg", min=0.0,
       max=150.0),
    _b("knee_actuator", "passive",
       "the prosthetic knee's actuator: passive (mechanical knee), motor (torque command), "
       "mr_damper (damping command)", choices=KNEE_ACTUATOR_KINDS),
    _b("passive.damping_nm_s_per_rad", _PASSIVE.damping_nm_s_per_rad,
       "mechanical knee: constant damping", "N m s/rad", min=0.0, max=100.0),
    _b("passive.assist_stiffness_nm_per_rad", _PASSIVE.assist_stiffness_nm_per_rad,
       "mechanical knee: extension-assist spring", "N m/rad", min=0.0, max=100.0),
    _b("passive.assist_preload_nm", _PASSIVE.assist_preload_nm,
       "mechanical knee: extension-assist preload", "N m", min=0.0, max=20.0),
    _b("motor.torque_limit_nm", _MOTOR.torque_limit_nm, "motor knee: torque limit", "N m",
       min=1.0, max=500.0),
    _b("motor.time_constant_s", _MOTOR.time_constant_s, "motor knee: first-order lag", "s",
       min=0.0, max=0.2),
    _b("mr_damper.b_min_nm_s_per_rad", _MR.b_min_nm_s_per_rad,
       "MR damper: field-off damping", "N m s/rad", min=0.01, max=100.0),
    _b("mr_damper.b_max_nm_s_per_rad", _MR.b_max_nm_s_per_rad, "MR damper: highest damping",
       "N m s/rad", min=0.01, max=500.0),
    _b("mr_damper.time_constant_s", _MR.time_constant_s, "MR damper: lag of the damping", "s",
       min=0.0, max=0.2),
    _b("mr_damper.torque_limit_nm", _MR.torque_limit_nm, "MR damper: torque limit", "N m",
       min=1.0, max=500.0),
    _b("mr_damper.assist_stiffness_nm_per_rad", _KNEE.mr_assist_stiffness_nm_per_rad,
       "MR damper knee: extension-assist spring beside the damper (0: none)", "N m/rad",
       min=0.0, max=100.0),
    ParamSpec("faults", [], "walking rig: the run's faults, KIND:TARGET@START_S+DURATION_S "
              "(brhl_ros.loop.faults; brhl run --fault)", read_only=True),
    _b("watchdog.timeout_s", _WATCHDOG.timeout_s,
       "bionic knee's watchdog: time without a valid command before its safe state (counted in "
       "control periods, rounded up)", "s", min=0.001, max=60.0),
    _b("watchdog.ramp_s", _WATCHDOG.ramp_s,
       "bionic knee's watchdog: ramp into the safe state and back (0: a step)", "s",
       min=0.0, max=10.0),
    _b("watchdog.safe_damping_nm_s_per_rad", _WATCHDOG.safe_damping_nm_s_per_rad,
       "bionic knee's watchdog: the motor knee's damping in the safe state", "N m s/rad",
       min=0.0, max=500.0),
    _b("watchdog.implausible_factor", _WATCHDOG.implausible_factor,
       "bionic knee's watchdog: a command beyond this multiple of the actuator's limit (motor "
       "torque, MR damper b_max; a negative damping) is no command", min=1.0, max=1.0e6),
    _b("watchdog.safe_flexion_only", _WATCHDOG.flexion_only,
       "bionic knee's watchdog: the safe state resists flexion only, so that a knee caught flexed "
       "in swing still extends (the C-Leg 4's stumble-recovery resistance); false: both ways"),
    _b("solver_iterations", _BIPED.solver_iterations, "constraint-solver iterations per step",
       min=1, max=1000),
    _b("inner_iterations", _BIPED.inner_iterations,
       "inner iterations of the non-contact rows (the four-bar's loop) per solver iteration",
       min=1, max=100),
    _b("sole_stiffness_n_m", _BIPED.sole_stiffness_n_m, "contact stiffness of each sole sphere",
       "N/m", min=1.0e3, max=1.0e8),
    _b("sole_damping_n_s_m", _BIPED.sole_damping_n_s_m, "contact damping of each sole sphere",
       "N s/m", min=0.0, max=1.0e5),
    _b("ankle_kp_nm_rad", _BIPED.ankle_kp_nm_rad, "artificial ankle servo: stiffness", "N m/rad",
       min=0.0, max=1.0e4),
    _b("ankle_kd_nm_s", _BIPED.ankle_kd_nm_s, "artificial ankle servo: damping", "N m s/rad",
       min=0.0, max=1.0e3),
    _b("rig_z_stiffness_n_m", _BIPED.rig_z_stiffness_n_m,
       "vertical guidance towards the gait's pelvis height (0: a free slider)", "N/m",
       min=0.0, max=1.0e5),
    _b("rig_z_damping_n_s_m", _BIPED.rig_z_damping_n_s_m, "vertical guidance damping", "N s/m",
       min=0.0, max=1.0e4),
    _b("rig_z_lift_m", _BIPED.rig_z_lift_m,
       "vertical guidance target above the walking reference's pelvis height (more: the guide "
       "carries more of the weight)", "m", min=-0.05, max=0.05),
    _b("ankle_push_off_gain", _BIPED.ankle_push_off.gain,
       "artificial ankle: share of Winter's ankle moment per kg applied in stance under the "
       "foot's load (0: the servo alone)", min=0.0, max=2.0),
    _b("heel_stiffness_n_m", _BIPED.heel_stiffness_n_m,
       "linear stiffness of each cushion heel (plus the hardening term)", "N/m",
       min=1.0e3, max=1.0e6),
    _b("heel_damping_n_s_m", _BIPED.heel_damping_n_s_m,
       "damping of each cushion heel (applied implicitly by the solver)", "N s/m",
       min=0.0, max=5.0e3),
    _b("rig_x_stiffness_n_m", _BIPED.rig_x_stiffness_n_m,
       "fore-aft guidance towards the set point moving at the belt speed", "N/m",
       min=0.0, max=1.0e5),
    _b("rig_x_damping_n_s_m", _BIPED.rig_x_damping_n_s_m, "fore-aft guidance damping", "N s/m",
       min=0.0, max=1.0e4),
    _b("pelvis_min_height_m", _BIPED.pelvis_min_height_m,
       "collapse: the pelvis below this ends the run", "m", min=0.1, max=2.0),
)
PARAMS = PARAMS + BIPED_PARAMS


def steps_per_period(period_s: float, physics_dt_s: float) -> int | None:
    """Return the physics steps in one control period.

    None if ``period_s`` is not an integer multiple of ``physics_dt_s``.
    """
    ratio = period_s / physics_dt_s
    n = round(ratio)
    return n if n >= 1 and abs(ratio - n) <= 1e-6 * ratio else None


def validate_params(values: Mapping[str, Any]) -> str | None:
    """Cross-field rules of the plant's parameters (why they are not allowed, or None)."""
    if steps_per_period(values["period_s"], values["physics_dt_s"]) is None:
        return (
            f"period_s ({values['period_s']}) must be an integer multiple of physics_dt_s "
            f"({values['physics_dt_s']})"
        )
    if values["rig"] == Rig.BIPED:
        try:
            biped_settings(values)
            biped_geometry(values)
        except ParameterError as exc:
            return str(exc)
    return None


def sim_settings(values: Mapping[str, Any]) -> SimSettings:
    """Return the simulation settings for a set of this node's parameter values."""
    return SimSettings(
        physics_dt_s=values["physics_dt_s"],
        solver_iterations=values["solver_iterations"],
        inner_iterations=values["inner_iterations"],
        erp=values["erp"],
        constraint_max_force_n=values["constraint_max_force_n"],
        ankle_mode=values["ankle_mode"],
        drive_damping_nm_s=values["drive_damping_nm_s"],
        gui=values["gui"],
        bumper_engage_rad=values["bumper_engage_rad"],
        bumper_stiffness_nm_rad=values["bumper_stiffness_nm_rad"],
        bumper_damping_nm_s=values["bumper_damping_nm_s"],
        split_drive_torque=values["split_drive_torque"],
    )


def biped_geometry(values: Mapping[str, Any]) -> BipedGeometry:
    """Return the walking rig's geometry for a set of this node's parameter values."""
    return BipedGeometry(
        pelvis_mass_kg=float(values["biped.pelvis_mass_kg"]),
        trunk_mass_kg=float(values["biped.trunk_mass_kg"]),
    )


def reference_plan(values: Mapping[str, Any]) -> dict[str, float]:
    """Return the ``plan.*`` values of this node's rig: what the walking reference plans for.

    The weight is the mass the rig's URDF puts on the slider times 9.81
    (:func:`~brhl_ros.sim.biped_geometry.slider_mass_kg`, rounded to 1e-6 N), the support and
    the feet's stiffnesses are the plant's own ``biped.*`` values
    (:data:`~brhl_ros.params.rig.PLAN_PARAMS`). ``brhl run`` gives them to every node that
    builds the reference.

    Raises
    ------
    UrdfError
        If the rig's URDF cannot be read.
    """
    from ..resources import share_file
    from ..sim.biped_geometry import slider_mass_kg
    from ..units import G0_M_S2

    urdf = values["biped.urdf_path"] or str(share_file("urdf", "brhl_biped.urdf"))
    return {
        "plan.weight_n": round(slider_mass_kg(urdf) * G0_M_S2, 6),
        "plan.bws_fraction": float(values["biped.bws_fraction"]),
        "plan.heel_stiffness_n_m": float(values["biped.heel_stiffness_n_m"]),
        "plan.sole_stiffness_n_m": float(values["biped.sole_stiffness_n_m"]),
    }


def check_reference_plan(values: Mapping[str, Any]) -> None:
    """Refuse ``plan.*`` values that are not this node's rig's (:func:`reference_plan`).

    A reference planned for other feet or another weight puts the loaded rig at another height
    and shares the load otherwise than planned; ``brhl run`` sets them from the rig, a launch of
    its own must give every node that builds the reference the same ones.

    Raises
    ------
    ParameterError
        Naming the first ``plan.*`` parameter, its value (0: the default rig's, resolved) and the
        rig's.
    """
    from ..sim.walking_reference import design_for

    got, rig = design_for(values), design_for(reference_plan(values))
    pairs = (
        ("plan.weight_n", got.planned_weight_n, rig.planned_weight_n),
        ("plan.bws_fraction", got.planned_support_fraction, rig.planned_support_fraction),
        ("plan.heel_stiffness_n_m", got.foot.heel_stiffness_n_m, rig.foot.heel_stiffness_n_m),
        ("plan.sole_stiffness_n_m", got.foot.sphere_stiffness_n_m, rig.foot.sphere_stiffness_n_m),
    )
    for name, a, b in pairs:
        if abs(a - b) > 1e-9 * max(abs(a), abs(b), 1.0):
            raise ParameterError(
                f"{name} ({values.get(name)!r}, i.e. {a:g}) must be the rig's {b:g}: the walking "
                "reference would plan the stances for another rig (brhl run sets plan.* from the "
                "plant's biped.* and URDF; give every node that builds the reference the same)"
            )


def biped_settings(values: Mapping[str, Any]) -> BipedSettings:
    """Return the walking rig's settings for a set of this node's parameter values.

    Raises
    ------
    ParameterError
        A value the rig's settings or the knee's laws refuse (quoting it).
    """
    b = {k[len("biped."):]: v for k, v in values.items() if k.startswith("biped.")}
    knee = ProstheticKneeSettings(
        kind=b["knee_actuator"],
        passive=PassiveKneeParams(
            damping_nm_s_per_rad=b["passive.damping_nm_s_per_rad"],
            assist_stiffness_nm_per_rad=b["passive.assist_stiffness_nm_per_rad"],
            assist_preload_nm=b["passive.assist_preload_nm"],
        ),
        motor=MotorParams(
            torque_limit_nm=b["motor.torque_limit_nm"],
            time_constant_s=b["motor.time_constant_s"],
        ),
        mr_damper=MrDamperParams(
            b_min_nm_s_per_rad=b["mr_damper.b_min_nm_s_per_rad"],
            b_max_nm_s_per_rad=b["mr_damper.b_max_nm_s_per_rad"],
            time_constant_s=b["mr_damper.time_constant_s"],
            torque_limit_nm=b["mr_damper.torque_limit_nm"],
        ),
        mr_assist_stiffness_nm_per_rad=float(b["mr_damper.assist_stiffness_nm_per_rad"]),
        watchdog=WatchdogParams(
            period_s=float(values["period_s"]),
            timeout_s=max(float(b["watchdog.timeout_s"]), float(values["period_s"])),
            ramp_s=float(b["watchdog.ramp_s"]),
            safe_damping_nm_s_per_rad=float(b["watchdog.safe_damping_nm_s_per_rad"]),
            implausible_factor=float(b["watchdog.implausible_factor"]),
            flexion_only=bool(b["watchdog.safe_flexion_only"]),
        ),
    )
    return BipedSettings(
        gui=bool(values["gui"]),
        physics_dt_s=float(values["physics_dt_s"]),
        solver_iterations=int(b["solver_iterations"]),
        inner_iterations=int(b["inner_iterations"]),
        belt_speed_m_s=_belt_speed(float(b["belt_speed_m_s"])),
        bws_fraction=float(b["bws_fraction"]),
        sole_stiffness_n_m=float(b["sole_stiffness_n_m"]),
        sole_damping_n_s_m=float(b["sole_damping_n_s_m"]),
        ankle_kp_nm_rad=float(b["ankle_kp_nm_rad"]),
        ankle_kd_nm_s=float(b["ankle_kd_nm_s"]),
        rig_z_stiffness_n_m=float(b["rig_z_stiffness_n_m"]),
        rig_z_damping_n_s_m=float(b["rig_z_damping_n_s_m"]),
        rig_z_lift_m=float(b["rig_z_lift_m"]),
        heel_damping_n_s_m=float(b["heel_damping_n_s_m"]),
        heel_stiffness_n_m=float(b["heel_stiffness_n_m"]),
        ankle_push_off=AnklePushOffParams(gain=float(b["ankle_push_off_gain"])),
        rig_x_stiffness_n_m=float(b["rig_x_stiffness_n_m"]),
        rig_x_damping_n_s_m=float(b["rig_x_damping_n_s_m"]),
        pelvis_min_height_m=float(b["pelvis_min_height_m"]),
        knee=knee,
    )


def _belt_speed(value: float) -> float | None:
    """Return the belt speed of ``biped.belt_speed_m_s`` (None: the reference's design speed).

    Raises
    ------
    ParameterError
        If the value is negative but not -1 (quoting it).
    """
    from ..errors import ParameterError

    if value == BELT_SPEED_FROM_REFERENCE:
        return None
    if value < 0.0:
        raise ParameterError(
            f"biped.belt_speed_m_s ({value!r}) must be >= 0 m/s, or -1 for the walking "
            "reference's design speed"
        )
    return value
