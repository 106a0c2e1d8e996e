r"""The prosthetic knee's own watchdog: no valid command for a while -> the safe state, and back.

A microprocessor knee holds its safe state itself (the C-Leg goes to high stance damping when its
controller fails). The plant's bionic knee does the same, one control period at a time, by rule
(no wall clock, so that a lockstep run stays deterministic):

- a command is **valid** when it is finite and plausible (:func:`command_is_valid`): a motor
  torque within ``+- f T_max``, a damping within ``[0, f b_max]`` (``f`` =
  :attr:`WatchdogParams.implausible_factor`). Between the actuator's clamp and that range the
  actuator clamps and counts, as before; beyond it, or NaN/inf, the command is **no command**:
  counted (``invalid_commands``), never applied, and the lockstep goes on;
- each control period either had a valid command for its stamp or not. After
  ``N = ceil(timeout_s / period_s)`` periods in a row without one the watchdog **trips**
  (``trips`` + 1) and the safe level ``L`` ramps from 0 to 1 by ``period_s / ramp_s`` per period;
  the first valid command ends the trip and ``L`` ramps back to 0 at the same rate:

.. math:: L_{k+1} = \begin{cases} \min(1, L_k + h_c / t_r) & \text{tripped} \\
                                  \max(0, L_k - h_c / t_r) & \text{otherwise} \end{cases}

- the command the actuator gets is the blend of the last valid command ``u`` (held) and the safe
  one, ``u_L = (1 - L) u + L u_safe`` (:func:`blend_command`): the MR damper's ``u_safe`` is its
  highest damping ``b_max``; the motor's is zero torque, plus a damping ``L b_safe`` on the knee
  (the plant applies it implicitly:
  :func:`~brhl_ros.models.knee_actuators.implicit_damping_torque_nm`).
  With ``L`` moving by at most ``h_c / t_r`` per period the hand-over has no jump;
- with :attr:`WatchdogParams.flexion_only` (the default) the safe state resists **flexion only**:
  while the knee extends, the MR damper's share of the safe state is its lowest damping ``b_min``
  and the motor's safe damping is off (:func:`safe_resists`), so a knee caught flexed in swing
  still extends for the heel strike, and then holds against buckling. This is the C-Leg 4's
  stumble-recovery resistance: high flexion resistance with the extension resistance "dropped to
  a minimum" so that the knee can extend (Ottobock UK, "Stumble recovery"). Measured
  (``brhl faults``, 100 ms command loss at 75 % of the third bionic cycle, mid-swing): without it
  the knee stayed flexed into the next stance, its largest deviation from the fault-free run 21.5
  deg (damper) and 78.2 deg (echo, the artificial knee 74.5 deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import law_checks as chk

#: Default time without a valid command before the knee trips (s): 4 control periods of 5 ms.
WATCHDOG_TIMEOUT_S = 0.02
#: Default time of the ramp into (and out of) the safe state (s).
WATCHDOG_RAMP_S = 0.02
#: The motor knee's damping in the safe state (N m s/rad): the MR damper's highest default level.
SAFE_MOTOR_DAMPING_NM_S_PER_RAD = 40.0
#: A command beyond this multiple of the actuator's limit is implausible (no command).
IMPLAUSIBLE_FACTOR = 2.0


@dataclass(frozen=True)
class WatchdogParams:
    """The watchdog's settings (SI units).

    Attributes
    ----------
    period_s : float
        The control period ``h_c`` (s, > 0): the watchdog counts periods.
    timeout_s : float
        Time without a valid command before a trip (s, >= ``period_s``).
    ramp_s : float
        Time of the ramp from normal to safe and back (s, >= 0; 0: a step).
    safe_damping_nm_s_per_rad : float
        The motor knee's damping in the safe state (N m s/rad, >= 0).
    implausible_factor : float
        A command beyond this multiple of the actuator's limit is no command (>= 1).
    flexion_only : bool
        Whether the safe state resists flexion only (module docstring).
    """

    period_s: float = 0.005
    timeout_s: float = WATCHDOG_TIMEOUT_S
    ramp_s: float = WATCHDOG_RAMP_S
    safe_damping_nm_s_per_rad: float = SAFE_MOTOR_DAMPING_NM_S_PER_RAD
    implausible_factor: float = IMPLAUSIBLE_FACTOR
    flexion_only: bool = True

    def __post_init__(self) -> None:
        """Validate the fields (ParameterError quoting the bad value)."""
        chk.positive("period_s", self.period_s, "s")
        chk.in_range("timeout_s", self.timeout_s, self.period_s, 60.0, "s (at least period_s)")
        chk.in_range("ramp_s", self.ramp_s, 0.0, 10.0, "s")
        chk.non_negative("safe_damping_nm_s_per_rad", self.safe_damping_nm_s_per_rad, "N m s/rad")
        chk.in_range("implausible_factor", self.implausible_factor, 1.0, 1.0e6, "")

    @property
    def timeout_periods(self) -> int:
        """Return ``N = ceil(timeout_s / period_s)`` (periods in a row without a valid command)."""
        return max(1, math.ceil(self.timeout_s / self.period_s - 1e-9))

    @property
    def level_step(self) -> float:
        """Return the safe level's change per period, ``h_c / t_r`` (1 for ``ramp_s`` 0)."""
        return 1.0 if self.ramp_s <= 0.0 else min(1.0, self.period_s / self.ramp_s)


def command_is_valid(kind: str, value: float, limit: float, factor: float) -> bool:
    """Return whether a knee command is a command at all (finite and plausible).

    Parameters
    ----------
    kind
        ``motor`` (``value`` N m, plausible within ``+- factor limit``) or ``mr_damper``
        (``value`` N m s/rad, plausible within ``[0, factor limit]``); any other kind takes no
        command (False).
    limit
        The motor's torque limit (N m) or the damper's ``b_max`` (N m s/rad).
    factor
        :attr:`WatchdogParams.implausible_factor`.
    """
    if not math.isfinite(value):
        return False
    if kind == "motor":
        return abs(value) <= factor * limit
    if kind == "mr_damper":
        return 0.0 <= value <= factor * limit
    return False


def safe_resists(flexion_only: bool, knee_rate_rad_s: float) -> bool:
    """Return whether the safe state's resistance acts at this knee rate (rad/s, + flexion).

    Always without ``flexion_only``; with it, while the knee flexes or is at rest.
    """
    return not flexion_only or knee_rate_rad_s >= 0.0


def blend_command(held: float, safe: float, level: float) -> float:
    """Return ``(1 - L) u + L u_safe``: the command between the held one and the safe one."""
    if level <= 0.0:
        return held
    if level >= 1.0:
        return safe
    return (1.0 - level) * held + level * safe


class KneeWatchdog:
    """The watchdog's state, advanced once per control period (module docstring).

    Attributes
    ----------
    level : float
        The safe level ``L`` in [0, 1] for the current period (0: the controller's command).
    tripped : bool
        Whether the knee is in (or ramping into) its safe state.
    missed : int
        Periods in a row without a valid command.
    trips : int
        Trips so far.
    """

    def __init__(self, params: WatchdogParams | None = None) -> None:
        self.params = params if params is not None else WatchdogParams()
        self.level = 0.0
        self.tripped = False
        self.missed = 0
        self.trips = 0

    def period(self, valid: bool) -> float:
        """Account one control period (``valid``: it had a valid command); return its level ``L``.

        The period's own command decides: a valid one ends a trip at once and starts the ramp
        back; the ``N``-th period in a row without one trips, and the ramp into the safe state
        starts in that period.
        """
        p = self.params
        if valid:
            self.missed = 0
            self.tripped = False
        else:
            self.missed += 1
            if not self.tripped and self.missed >= p.timeout_periods:
                self.tripped = True
                self.trips += 1
        step = p.level_step
        if self.tripped:
            self.level = min(1.0, self.level + step)
        else:
            self.level = max(0.0, self.level - step)
        return self.level

    @property
    def active(self) -> bool:
        """Return whether the safe state has any share (tripped, or still ramping back)."""
        return self.tripped or self.level > 0.0
