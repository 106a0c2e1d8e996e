r"""The bionic knee's actuator in the plant: the package's law, its extension stop, its accounting.

The laws are :mod:`brhl_ros.models.knee_actuators` (passive, motor, MR damper). In the plant:

- the motor and the MR damper get the extension stop the passive knee has built in (the package's
  bumper law, :func:`~brhl_ros.models.bumper.bumper_torque_nm`, evaluated one step ahead);
- the dampers (passive knee, MR damper) are evaluated implicitly
  (:func:`~brhl_ros.models.knee_actuators.implicit_damping_torque_nm`) with a lower bound of the
  knee's effective inertia ``1 / (M^{-1})_{kk}`` from the engine's mass matrix;
- the **MR damper's** viscous torque is applied by the solver itself as a brake: a velocity row
  towards 0 whose force is bounded by ``min(b |w|, T_max)`` (``VELOCITY_CONTROL``, target velocity
  0). Its impulse can only oppose the knee's end-of-step velocity, so its work over every physics
  step is ``<= 0`` even when the knee reverses within the step (the explicit law ``-b w_k`` did
  positive work on such a step: +0.16 W measured); the torque the solver applied is read back
  after the step;
- the work of the actuator over each physics step is measured (the stop excluded for the motor and
  the MR damper; the passive law has its stop built in, so its work includes it),
  ``W_k = T_k (q_{k+1} - q_k)``; its sum over a control period gives the published mean power,
  and the largest per-step power is kept (the damper's passivity check);
- the knee's **watchdog** (:mod:`brhl_ros.models.knee_watchdog`): a non-finite or implausible
  command is no command (counted, not applied); once per control period :meth:`watch` is told
  whether the period had a valid command, and the actuator gets the blend of the held command and
  the safe one (the MR damper's ``b_max``; the motor's zero torque, with the damping
  ``L b_safe`` added to its torque, implicitly), against flexion only by default (an extending
  knee meets the damper's ``b_min`` share, no motor damping). Without a trip (``L`` = 0) the
  command reaches the law exactly as it arrived.
"""

from __future__ import annotations

import math

from ..models.bumper import bumper_torque_nm
from ..models.knee_actuators import implicit_damping_torque_nm, make_knee_actuator
from ..models.knee_watchdog import KneeWatchdog, blend_command, command_is_valid, safe_resists
from .biped_settings import ProstheticKneeSettings


class ProstheticKnee:
    """The bionic knee's actuator as the plant applies it (module docstring).

    Parameters
    ----------
    settings
        The actuator kind, its law's parameters and the stop.
    dt_s
        The physics step (s).
    inertia_kg_m2
        A lower bound of the knee's effective inertia (kg m^2).
    """

    __slots__ = (
        "settings",
        "dt_s",
        "law",
        "inertia_kg_m2",
        "command",
        "torque_nm",
        "work_j",
        "power_max_w",
        "_last",
        "_stop",
        "brake",
        "watchdog",
        "invalid_commands",
        "_held",
        "_limit",
        "_safe",
    )

    def __init__(
        self, settings: ProstheticKneeSettings, dt_s: float, inertia_kg_m2: float
    ) -> None:
        self.settings = settings
        self.dt_s = dt_s
        self.law = make_knee_actuator(settings.kind, settings.actuator_params)
        self.inertia_kg_m2 = inertia_kg_m2
        #: the last command as received (N m or N m s/rad; 0 for the passive knee)
        self.command = 0.0
        #: the actuator's torque of the last physics step (N m, + flexion; the motor's and the MR
        #: damper's without the stop; the passive law's with its own stop)
        self.torque_nm = 0.0
        #: the actuator's work since the last :meth:`begin_period` (J)
        self.work_j = 0.0
        #: the largest power of one physics step so far (W)
        self.power_max_w = -math.inf
        self._last: tuple[float, float] | None = None  # (torque, angle) of the step in progress
        self._stop = settings.kind != "passive"  # the passive law has its own stop
        #: the MR damper is a brake in the solver (module docstring)
        self.brake = settings.kind == "mr_damper"
        #: the knee's watchdog (module docstring)
        self.watchdog = KneeWatchdog(settings.watchdog)
        #: commands that were no command (non-finite or implausible), so far
        self.invalid_commands = 0
        mr = settings.kind == "mr_damper"
        self._limit = (
            settings.mr_damper.b_max_nm_s_per_rad if mr else settings.motor.torque_limit_nm
        )
        self._safe = settings.mr_damper.b_max_nm_s_per_rad if mr else 0.0
        self._held = settings.mr_damper.b_min_nm_s_per_rad if mr else 0.0  # the last valid one

    def set_command(self, value: float) -> bool:
        """Take the controller's command (motor: N m; MR damper: N m s/rad; passive: ignored).

        Return whether it was a valid command: a non-finite or implausible one is counted in
        ``invalid_commands`` and not applied (the held command stays in force).
        """
        self.command = value
        if self.settings.kind == "passive":
            return True
        if not command_is_valid(
            self.settings.kind, value, self._limit, self.settings.watchdog.implausible_factor
        ):
            self.invalid_commands += 1
            return False
        self._held = value
        if self.watchdog.active:
            self.law.set_command(blend_command(value, self._safe, self.watchdog.level))
        else:
            self.law.set_command(value)
        return True

    def watch(self, valid: bool) -> float:
        """Account a control period for the watchdog (``valid``: it had a valid command).

        Sets the actuator's command for the period (the blend of the held command and the safe
        one) and returns the safe level ``L``.
        """
        wd = self.watchdog
        was_active = wd.active
        level = wd.period(valid)
        if was_active or wd.active:
            self.law.set_command(blend_command(self._held, self._safe, level), count=False)
        return level

    @property
    def command_applied(self) -> float:
        """Return the command after the actuator's clamp (0 for the passive knee)."""
        law = self.law
        return float(getattr(law, "command_nm", getattr(law, "command_nm_s_per_rad", 0.0)))

    @property
    def clamped_commands(self) -> int:
        """Return how many commands the actuator has clamped so far."""
        return int(self.law.clamped_commands)

    def begin_period(self) -> None:
        """Start a control period's work account."""
        self.work_j = 0.0

    def close_step(self, knee_rad: float, solver_torque_nm: float | None = None) -> None:
        """Account the step just taken with the angle it reached (and the brake's torque)."""
        if self._last is None:
            return
        torque, q0 = self._last
        if self.brake and solver_torque_nm is not None:
            torque = solver_torque_nm
            self.torque_nm = torque
        work = torque * (knee_rad - q0)
        self.work_j += work
        power = work / self.dt_s
        if power > self.power_max_w:
            self.power_max_w = power
        self._last = None

    def torque(self, knee_rad: float, knee_rate_rad_s: float) -> float:
        """Return the knee torque the plant applies over the next step (N m, + flexion).

        The actuator's torque plus the stop (motor, MR damper); for the MR damper the viscous part
        is the solver's brake (:meth:`brake_bound_nm`), so its torque here is 0, and its
        extension-assist spring ``-k q`` (``q > 0``) is added (neither the spring nor the stop is
        in the actuator's work).
        """
        t = self.law.step(
            self.dt_s, knee_rad, knee_rate_rad_s, knee_rate_rad_s, self.inertia_kg_m2
        )
        if self.brake:
            t = 0.0
        level = self.watchdog.level
        if (level > 0.0 and not self.brake and self._stop  # the motor's safe damping
                and safe_resists(self.settings.watchdog.flexion_only, knee_rate_rad_s)):
            t += implicit_damping_torque_nm(
                level * self.settings.watchdog.safe_damping_nm_s_per_rad, knee_rate_rad_s,
                self.dt_s, self.inertia_kg_m2, self._limit,
            )
        self.torque_nm = t
        self._last = (t, knee_rad)
        s = self.settings
        if self.brake and knee_rad > 0.0:
            t -= s.mr_assist_stiffness_nm_per_rad * knee_rad
        if self._stop:
            t += bumper_torque_nm(
                knee_rad,
                knee_rate_rad_s,
                s.stop_engage_rad,
                s.stop_stiffness_nm_rad,
                s.stop_damping_nm_s,
                self.dt_s,
            )
        return t

    def brake_bound_nm(self, knee_rate_rad_s: float) -> float:
        """Return the MR brake's force bound for the next step, ``min(b |w|, T_max)`` (N m).

        While the watchdog's safe state has a share ``L`` and resists flexion only, an extending
        knee meets ``min(b, (1 - L) u + L b_min)``: the safe state's share at the lowest damping
        (:func:`~brhl_ros.models.knee_watchdog.safe_resists`).
        """
        law = self.law
        b = float(getattr(law, "damping_nm_s_per_rad", 0.0))
        level = self.watchdog.level
        if level > 0.0 and not safe_resists(self.settings.watchdog.flexion_only, knee_rate_rad_s):
            b_min = self.settings.mr_damper.b_min_nm_s_per_rad
            b = min(b, blend_command(self._held, b_min, level))
        bound = b * abs(knee_rate_rad_s)
        limit = self.settings.mr_damper.torque_limit_nm
        return limit if bound > limit else bound
