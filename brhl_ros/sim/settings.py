"""Engine and actuator settings of the simulated leg (SI units), validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError
from ..units import G0_M_S2

ANKLE_MODES = ("locked", "gait", "torque")
#: Largest allowed engagement angle of the extension bumper.
BUMPER_ENGAGE_MAX_RAD = math.radians(5.0)


@dataclass(frozen=True)
class SimSettings:
    """Engine and actuator settings of :class:`LegSim` (SI units).

    Attributes
    ----------
    physics_dt_s : float
        Physics step (default 1 ms).
    solver_iterations : int
        Constraint-solver (projected Gauss-Seidel) iterations per step.
    inner_iterations : int
        Inner iterations of the non-contact constraints per solver iteration
        (``numNonContactInnerIterations``): the light bars make the loop's constraint rows
        ill-conditioned, and these iterations are what closes it to micrometres.
    erp : float
        Error reduction parameter of the non-contact constraints (the loop closure, joint limits),
        in (0, 1].
    constraint_max_force_n : float
        Force bound of the loop-closure constraint.
    ankle_mode : str
        ``locked`` | ``gait`` | ``torque``.
    ankle_servo_max_torque_nm : float
        Torque bound of the ankle's position servo (``locked``, ``gait``).
    ankle_servo_position_gain, ankle_servo_velocity_gain : float
        PyBullet position-servo gains of the ankle (fraction of the error removed per step).
    drive_damping_nm_s : float
        Explicit viscous torque ``-c theta_dot`` on the drive shaft (0: none).
    bumper_engage_rad : float
        Knee angle where the extension bumper starts to be compressed (rad, in [0, 5 deg]).
    bumper_stiffness_nm_rad, bumper_damping_nm_s : float
        Stiffness (N m/rad) and damping (N m s/rad) of the bumper on the knee angle
        (:func:`bumper_torque_nm`, evaluated one physics step ahead; stiffness 0: no bumper, only
        the URDF limit stops the drive).
    split_drive_torque : bool
        Apply the drive-shaft torque (muscles, damping, bumper) as the split generalised force that
        needs no cut-joint force (module docstring); False: on ``fourbar_drive`` alone.
    gravity_m_s2 : float
        Gravitational acceleration (along -z).
    hip_height_m : float
        Height of the hip above the world origin (display only: the leg touches nothing).
    gui : bool
        Open PyBullet's window instead of the headless engine.
    """

    physics_dt_s: float = 0.001
    solver_iterations: int = 50
    inner_iterations: int = 3
    erp: float = 1.0
    constraint_max_force_n: float = 1.0e5
    ankle_mode: str = "locked"
    ankle_servo_max_torque_nm: float = 300.0
    ankle_servo_position_gain: float = 0.2
    ankle_servo_velocity_gain: float = 1.0
    drive_damping_nm_s: float = 0.0
    bumper_engage_rad: float = math.radians(0.5)
    bumper_stiffness_nm_rad: float = 5.0e4
    bumper_damping_nm_s: float = 100.0
    split_drive_torque: bool = True
    gravity_m_s2: float = G0_M_S2
    hip_height_m: float = 1.0
    gui: bool = False

    def __post_init__(self) -> None:
        """Check the settings; a bad one raises ParameterError naming it and its value."""

        def positive(name: str) -> None:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ParameterError(f"{name} ({value}) must be finite and > 0")

        for name in ("physics_dt_s", "constraint_max_force_n", "ankle_servo_max_torque_nm"):
            positive(name)
        if self.physics_dt_s > 0.01:
            raise ParameterError(
                f"physics_dt_s ({self.physics_dt_s}) must be <= 0.01 s for the loop to hold"
            )
        for name in ("solver_iterations", "inner_iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"{name} ({value!r}) must be an integer >= 1")
        for name in ("erp", "ankle_servo_position_gain", "ankle_servo_velocity_gain"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 < value <= 1.0):
                raise ParameterError(f"{name} ({value}) must be in (0, 1]")
        if self.ankle_mode not in ANKLE_MODES:
            raise ParameterError(
                f"ankle_mode ({self.ankle_mode!r}) must be one of {', '.join(ANKLE_MODES)}"
            )
        for name in (
            "drive_damping_nm_s",
            "gravity_m_s2",
            "bumper_stiffness_nm_rad",
            "bumper_damping_nm_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(f"{name} ({value}) must be finite and >= 0")
        if not (
            math.isfinite(self.bumper_engage_rad)
            and 0.0 <= self.bumper_engage_rad <= BUMPER_ENGAGE_MAX_RAD
        ):
            raise ParameterError(
                f"bumper_engage_rad ({self.bumper_engage_rad}) must be in "
                f"[0, {BUMPER_ENGAGE_MAX_RAD:.6f}] rad (0 .. 5 deg of knee flexion)"
            )
