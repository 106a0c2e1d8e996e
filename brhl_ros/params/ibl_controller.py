"""Parameters of the ``ibl_controller`` node (pure: no rclpy) and the laws' settings they build.

Every field of the schemes' parameter classes is a ROS parameter under the scheme's prefix
(``echo.kp_nm_per_rad``, ``impedance.swing_flexion.stiffness_nm_per_rad``,
``damper.early_stance_nm_s_per_rad``, ``phase.swing_load_fraction``), with its unit and range; the
defaults are the classes' (docs/ibl.md gives their sources). Changes at run time go through the
classes' own validation, so a refused value is refused with the law's reason.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any, Mapping

from ..errors import ConfigError, ParameterError
from ..models.contact import ContactParams
from ..models.damper_control import DamperParams
from ..models.echo_control import EchoParams
from ..models.gait_phase import PHASE_NAMES, PhaseParams
from ..models.impedance_control import ImpedanceGains, ImpedanceParams
from ..models.knee_actuators import MrDamperParams
from .schema import ParamSpec

SCHEMES = ("echo", "impedance", "damper")
#: The plant actuator each scheme commands.
SCHEME_ACTUATOR = {"echo": "motor", "impedance": "motor", "damper": "mr_damper"}
#: The bionic knee angle the walking reference plans each scheme's stances for
#: (``bionic_knee_model``): echo plays the artificial knee's stance flexion on the bionic knee
#: half a cycle later, so its stances are planned on Winter's knee; the mechanical knee, the
#: impedance scheme's stance phase and the damper's stance damping hold the knee near straight
#: until pre-swing (docs/walking_rig.md, loads).
SCHEME_KNEE_MODEL = {"passive": "preswing", "echo": "winter", "impedance": "preswing",
                     "damper": "preswing", "external": "preswing"}
#: The nodes that build the walking reference, and so declare ``bionic_knee_model``.
REFERENCE_NODES = ("plant", "gait_reference", "pid_controller")


def scheme_knee_model(scheme: str | None, config: Mapping[str, Mapping[str, Any]]) -> str:
    """Return the ``bionic_knee_model`` of a walking run: the configuration's, else the scheme's.

    A value set for any of :data:`REFERENCE_NODES` holds for all three (the first found in
    that order); ``scheme`` None is the mechanical knee.

    Raises
    ------
    ConfigError
        If the nodes are given different values (they would build different references).
    """
    given = {config.get(n, {}).get("bionic_knee_model") for n in REFERENCE_NODES} - {None}
    if len(given) > 1:
        raise ConfigError(
            f"bionic_knee_model is set to {sorted(map(str, given))} on different nodes; the "
            "plant, the gait reference and the PID controller must build one walking reference"
        )
    if given:
        return str(given.pop())
    return SCHEME_KNEE_MODEL["passive" if scheme is None else scheme]


_UNITS = {
    "_nm_per_rad": "N m/rad",
    "_nm_s_per_rad": "N m s/rad",
    "_kg_m2": "kg m^2",
    "_rad_s": "rad/s",
    "_rad": "rad",
    "_s": "s",
    "_n": "N",
}


def _unit(name: str) -> str:
    for suffix, unit in _UNITS.items():
        if name.endswith(suffix):
            return unit
    return ""


def _specs_of(prefix: str, instance: Any, description: str) -> tuple[ParamSpec, ...]:
    """One ParamSpec per dataclass field (the law checks the values; no second copy of ranges)."""
    out = []
    for f in fields(instance):
        value = getattr(instance, f.name)
        if isinstance(value, ImpedanceGains):
            continue
        default = float(value) if isinstance(value, float) else value
        out.append(
            ParamSpec(f"{prefix}.{f.name}", default, f"{description}: {f.name}", _unit(f.name))
        )
    return tuple(out)


def _impedance_specs() -> tuple[ParamSpec, ...]:
    base = ImpedanceParams()
    out: list[ParamSpec] = []
    for phase in PHASE_NAMES:
        g = getattr(base, phase)
        out += [
            ParamSpec(
                f"impedance.{phase}.stiffness_nm_per_rad",
                g.stiffness_nm_per_rad,
                f"impedance in {phase}: stiffness k",
                "N m/rad",
                min=0.0,
            ),
            ParamSpec(
                f"impedance.{phase}.damping_nm_s_per_rad",
                g.damping_nm_s_per_rad,
                f"impedance in {phase}: damping b",
                "N m s/rad",
                min=0.0,
            ),
            ParamSpec(
                f"impedance.{phase}.equilibrium_rad",
                g.equilibrium_rad,
                f"impedance in {phase}: equilibrium angle theta_eq",
                "rad",
                min=-0.5,
                max=math.pi,
            ),
        ]
    out += [
        ParamSpec(
            "impedance.phase_blend_s",
            base.phase_blend_s,
            "blend of the impedance at a phase change (0: instant, as published)",
            "s",
            min=0.0,
            max=1.0,
        ),
        ParamSpec(
            "impedance.change_blend_s",
            base.change_blend_s,
            "blend of the impedance after a parameter change (bumpless)",
            "s",
            min=0.0,
            max=5.0,
        ),
    ]
    return tuple(out)


def _damper_specs() -> tuple[ParamSpec, ...]:
    base = DamperParams()
    return tuple(
        ParamSpec(
            f"damper.{phase}_nm_s_per_rad",
            base.level(i),
            f"damping level in {phase}",
            "N m s/rad",
            min=0.0,
        )
        for i, phase in enumerate(PHASE_NAMES)
    )


PARAMS = (
    ParamSpec("scheme", "echo", "prosthesis control scheme", choices=SCHEMES),
    ParamSpec(
        "body_weight_n",
        PhaseParams().body_weight_n,
        "the weight the legs carry (the robot's weight less the rig's support): the load "
        "thresholds' unit",
        "N",
        min=1.0,
    ),
    ParamSpec(
        "damper.b_min_nm_s_per_rad",
        MrDamperParams().b_min_nm_s_per_rad,
        "the MR damper's lowest damping (field off): no level may be below it",
        "N m s/rad",
        min=0.0,
    ),
    ParamSpec(
        "damper.b_max_nm_s_per_rad",
        MrDamperParams().b_max_nm_s_per_rad,
        "the MR damper's highest damping: no level may be above it",
        "N m s/rad",
        min=0.0,
    ),
    ParamSpec(
        "contact.strike_fraction",
        ContactParams().strike_fraction,
        "echo: the artificial foot's heel strike when its vertical force rises above this "
        "fraction of body_weight_n",
        min=0.0,
        max=2.0,
    ),
    ParamSpec(
        "contact.off_fraction",
        ContactParams().off_fraction,
        "echo: ... and its toe-off when the force falls below this fraction (hysteresis)",
        min=0.0,
        max=2.0,
    ),
)
PARAMS += tuple(
    s
    for s in _specs_of("phase", PhaseParams(), "gait-phase detector")
    if s.name != "phase.body_weight_n"
)
PARAMS += _specs_of("echo", EchoParams(), "echo control")
PARAMS += _impedance_specs() + _damper_specs()
PARAMS += (
    ParamSpec("faults", [], "the run's faults, starts in seconds (brhl_ros.loop.faults; brhl run "
              "--fault): the sensor faults act on what this controller reads", read_only=True),
)


def phase_params(values: Mapping[str, Any]) -> PhaseParams:
    """Return the detector's rules (load thresholds in fractions of ``body_weight_n``)."""
    kw = {
        f.name: values[f"phase.{f.name}"]
        for f in fields(PhaseParams)
        if f.name != "body_weight_n"
    }
    return PhaseParams(body_weight_n=float(values["body_weight_n"]), **kw)


def echo_params(values: Mapping[str, Any]) -> EchoParams:
    """Return the echo scheme's parameters."""
    return EchoParams(**{f.name: values[f"echo.{f.name}"] for f in fields(EchoParams)})


def contact_params(values: Mapping[str, Any]) -> ContactParams:
    """Return the echo scheme's heel-strike detector of the artificial foot."""
    return ContactParams(
        body_weight_n=float(values["body_weight_n"]),
        strike_fraction=float(values["contact.strike_fraction"]),
        off_fraction=float(values["contact.off_fraction"]),
    )


def impedance_params(values: Mapping[str, Any]) -> ImpedanceParams:
    """Return the impedance scheme's per-phase gains and blends."""
    gains = {
        phase: ImpedanceGains(
            float(values[f"impedance.{phase}.stiffness_nm_per_rad"]),
            float(values[f"impedance.{phase}.damping_nm_s_per_rad"]),
            float(values[f"impedance.{phase}.equilibrium_rad"]),
        )
        for phase in PHASE_NAMES
    }
    return ImpedanceParams(
        **gains,
        phase_blend_s=float(values["impedance.phase_blend_s"]),
        change_blend_s=float(values["impedance.change_blend_s"]),
    )


def damper_params(values: Mapping[str, Any]) -> DamperParams:
    """Return the damper scheme's per-phase levels and the damper's range."""
    return DamperParams(
        *(float(values[f"damper.{phase}_nm_s_per_rad"]) for phase in PHASE_NAMES),
        actuator=MrDamperParams(
            b_min_nm_s_per_rad=float(values["damper.b_min_nm_s_per_rad"]),
            b_max_nm_s_per_rad=float(values["damper.b_max_nm_s_per_rad"]),
        ),
    )


def sensor_fault_params(values: Mapping[str, Any]):
    """Return the sensor faults of the ``faults`` list (starts in seconds), severities in SI.

    Raises
    ------
    ConfigError
        A bad spec, or a gait-event start (this node has no cadence to place it).
    """
    from ..loop.faults import check_faults, sensor_faults

    return sensor_faults(check_faults(values.get("faults", []), math.inf))


def validate_params(values: Mapping[str, Any]) -> str | None:
    """Return why a full parameter set is refused (the laws' own checks), or None."""
    for build in (phase_params, echo_params, contact_params, impedance_params, damper_params,
                  sensor_fault_params):
        try:
            build(values)
        except (ParameterError, ConfigError) as exc:
            return str(exc)
    return None
