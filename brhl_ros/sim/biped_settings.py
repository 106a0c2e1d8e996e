"""Engine, guide, contact and actuator settings of the walking rig (SI units), validated.

The numbers and why (measured on this rig; docs/walking_rig.md has the tables):

- **Physics step 1 ms** as the hanging rig's: the muscles' forces change fast with the drive angle,
  and the compliant contact is stable at it. **15 solver iterations with 5 inner iterations** for
  the non-contact rows keep the four-bar closed below 1e-4 m while walking at about 0.4 ms of
  physics per 5 ms cycle (50/3 closed it no better and cost 2.5 times as much).
- **Compliant soles**: every contact sphere is an implicit spring-damper of the solver (PyBullet's
  ``contactStiffness`` / ``contactDamping``, Catto's soft constraint: ``erp = h k / (h k + d)``,
  ``cfm = 1 / (h k + d)``), 150 kN/m and 600 N s/m per sphere: a flat foot on four spheres is 600
  kN/m, the heel's two 300 kN/m, within the 100-300 kN/m of a shoe region; the damping (0.09-0.18
  of critical for the rig's 75 kg on one to four spheres: 43-68 % of an impact dissipated, at and
  below the 63-82 % of a heel impact that shoes on prosthetic feet dissipate; A. P. Klute, J. S.
  Berge, A. D. Segal, J. Rehabil. Res. Dev. 41(4) (2004) 535-546). Rigid contact stopped the
  falling pelvis within one step (force spikes of 7-14 times the weight) and chattered.
- **Cushion heel**: the spring ``F = k c + k3 c^3`` on the pad's travel ``c`` (a hardening spring,
  the form Klute et al. 2004 fit to heel regions; with k 25 kN/m and k3 2.15e8 N/m^3 it carries
  196 N at 6 mm and 465 N at 10 mm, 0.27 and 0.63 of the rig's weight), no
  preload and travel to spare, so the pad never rests on a joint limit. Its damper ``c_d = 900 N
  s/m`` is applied **implicitly**, as the solver's velocity row towards 0 on the pad's joint with
  the force bound ``min(c_d |c'_k|, F_max)`` (``c'_k`` the pad's rate at the step's start): the
  impulse only ever opposes the end-of-step rate, so the damper is stable for any ``c_d h / m_pad``
  (an explicit ``-c_d c'`` needs ``c_d h / m_pad < 1``, i.e. at most 100 N s/m on the 0.1 kg pad;
  ``heel_damping_implicit=False`` gives the explicit law, allowed up to that bound). Measured on
  the walking rig: 60 N s/m explicit -> 300 N s/m implicit took the largest artificial vertical
  force from 2.31 to 2.09 of the weight and the 5-10 Hz ringing of the force from 0.196 to 0.175 of
  the weight (docs/walking_rig.md); with the heel damper at 900 N s/m and the vertical guide's
  damping at 800 N s/m (below) the bionic foot's first peak fell from 1.75 to 1.50 BW and its
  largest single-stance force from 1.88 to 1.56 BW (mechanical knee, 8 cycles; 1500 N s/m changed
  either by less than 0.05 BW).
- **Pelvis guidance**: fore-aft an impedance to a set point moving at the belt speed (``F = k (x0 +
  v t - x) + c (v - x')``): a rigidly driven carriage over-constrains single stance (Winter's
  angles make the flat foot's speed relative to the hip vary from 1.1 to 0.5 m/s; the carriage then
  pushed up to 1.4 kN on the leg). Vertical: a free slider with the body-weight support
  ``bws_fraction W`` and a soft guidance spring (0.1 W per cm, damped 800 N s/m, 0.8 of
  critical for the rig's 75 kg) towards the gait's own pelvis height
  (:mod:`brhl_ros.sim.walking_reference`) raised by ``rig_z_lift_m`` (default 0: the legs carry
  the whole weight on average, 100.9 % measured with the mechanical knee; a lift of 5 mm left them
  94 %, 20 mm 80 %), without which the rig hopped into flight phases.
- **Belt speed**: None (the default) = the walking reference's design speed at the cadence
  (:func:`brhl_ros.sim.walking_reference.default_belt_speed_m_s`, 0.85 m/s at 105 steps/min): the
  stance feet of the reference roll without slipping while the pelvis moves at that speed over
  them, so on a belt at that speed under a pelvis held in place they stand still on the belt.
- **Artificial ankle**: a PD at the physics rate (150 N m/rad, 4 N m s/rad: a compliant servo;
  stiffer ones lifted the robot into flight at push-off; 300 N m/rad and 6 N m s/rad raised the
  artificial first peak from 1.55 to 1.64 BW) on the adapted ankle reference, with the push-off
  moment at Winter's per kilogram (gain 1.0, :mod:`brhl_ros.models.ankle_push_off`: 0.8 left the
  artificial first peak at 1.72 BW, 1.0 1.55 BW).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ParameterError
from ..models.ankle_push_off import AnklePushOffParams
from ..models.knee_watchdog import WatchdogParams
from ..models.knee_actuators import (
    KNEE_ACTUATOR_KINDS,
    MotorParams,
    STANCE_ASSIST_STIFFNESS_NM_PER_RAD,
    MrDamperParams,
    PassiveKneeParams,
)
from ..units import G0_M_S2


@dataclass(frozen=True)
class ProstheticKneeSettings:
    """The bionic knee's actuator (brhl_ros.models.knee_actuators) and its extension stop.

    ``kind``: ``passive`` (a conventional knee: extension assist, damper, stop), ``motor``
    (torque command) or ``mr_damper`` (damping command). The motor and the MR damper get the same
    extension stop as the passive knee (the package's bumper law): every knee has one. The rig's
    mechanical knee damps with 1.0 N m s/rad, not the 3.18 derived from Winter for 75 kg: on the
    34 kg rig 3.18 landed the knee 17.7 deg flexed at its heel strikes (0.5 deg with 1.0), the
    step-time symmetry index +12.1 % (+0.8 %; ``bench/ibl_search.py --scheme passive --grid
    plant.biped.passive.damping_nm_s_per_rad=1.0,3.18``). The MR
    damper knee also has the conventional knee's extension-assist spring beside its damper,
    ``mr_assist_stiffness_nm_per_rad`` (torque ``-k q`` for ``q > 0``; default the mechanical
    knee's 2.45 N m/rad, 0 for none): a damper can only resist motion, and without the spring the
    swinging shank stalled 24 deg short of extension when the hip decelerated in terminal swing
    (docs/walking_rig.md). The spring is conservative; the damper's power (the passivity check)
    does not include it.
    """

    kind: str = "passive"
    passive: PassiveKneeParams = field(
        default_factory=lambda: PassiveKneeParams(damping_nm_s_per_rad=1.0)
    )
    motor: MotorParams = field(default_factory=MotorParams)
    mr_damper: MrDamperParams = field(default_factory=MrDamperParams)
    mr_assist_stiffness_nm_per_rad: float = STANCE_ASSIST_STIFFNESS_NM_PER_RAD
    stop_engage_rad: float = math.radians(0.5)
    stop_stiffness_nm_rad: float = 5.0e4
    stop_damping_nm_s: float = 100.0
    #: the knee's own watchdog (:mod:`brhl_ros.models.knee_watchdog`)
    watchdog: WatchdogParams = field(default_factory=WatchdogParams)

    def __post_init__(self) -> None:
        """Refuse an unknown kind (ParameterError quoting it)."""
        if self.kind not in KNEE_ACTUATOR_KINDS:
            raise ParameterError(
                f"knee actuator ({self.kind!r}) must be one of {', '.join(KNEE_ACTUATOR_KINDS)}"
            )
        k = self.mr_assist_stiffness_nm_per_rad
        if not (math.isfinite(k) and k >= 0.0):
            raise ParameterError(f"mr_assist_stiffness_nm_per_rad ({k!r}) must be >= 0 N m/rad")

    @property
    def actuator_params(self):
        """Return the parameters of the selected actuator."""
        return {"passive": self.passive, "motor": self.motor, "mr_damper": self.mr_damper}[
            self.kind
        ]


@dataclass(frozen=True)
class BipedSettings:
    """Everything :class:`~brhl_ros.sim.biped_sim.BipedSim` is run with (module docstring)."""

    #: open PyBullet's window, framed on the rig and following it (:mod:`.viewer`)
    gui: bool = False
    physics_dt_s: float = 0.001
    solver_iterations: int = 15
    inner_iterations: int = 5
    erp: float = 1.0
    contact_erp: float = 0.2
    friction_erp: float = 0.2
    constraint_max_force_n: float = 1.0e5
    belt_speed_m_s: float | None = None
    bws_fraction: float = 0.0
    rig_x_stiffness_n_m: float = 300.0
    rig_x_damping_n_s_m: float = 50.0
    rig_z_stiffness_n_m: float = 3300.0
    rig_z_damping_n_s_m: float = 800.0
    rig_z_lift_m: float = 0.0
    ankle_kp_nm_rad: float = 150.0
    ankle_kd_nm_s: float = 4.0
    ankle_max_torque_nm: float = 200.0
    ankle_push_off: AnklePushOffParams = field(default_factory=AnklePushOffParams)
    bumper_engage_rad: float = math.radians(0.5)
    bumper_stiffness_nm_rad: float = 5.0e4
    bumper_damping_nm_s: float = 100.0
    heel_stiffness_n_m: float = 25000.0
    heel_hardening_n_m3: float = 2.15e8
    heel_damping_n_s_m: float = 900.0
    heel_damping_implicit: bool = True
    heel_damping_max_force_n: float = 2000.0
    sole_stiffness_n_m: float = 150000.0
    sole_damping_n_s_m: float = 600.0
    knee: ProstheticKneeSettings = field(default_factory=ProstheticKneeSettings)
    pelvis_min_height_m: float = 0.70
    artificial_knee_max_rad: float = math.radians(80.0)
    gravity_m_s2: float = G0_M_S2

    def __post_init__(self) -> None:
        """Refuse settings that cannot run (ParameterError quoting the value)."""
        positive = (
            "physics_dt_s",
            "constraint_max_force_n",
            "sole_stiffness_n_m",
            "ankle_max_torque_nm",
            "heel_damping_max_force_n",
            "pelvis_min_height_m",
            "artificial_knee_max_rad",
        )
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ParameterError(f"{name} ({value!r}) must be a finite number > 0")
        non_negative = (
            "rig_x_stiffness_n_m",
            "rig_x_damping_n_s_m",
            "rig_z_stiffness_n_m",
            "rig_z_damping_n_s_m",
            "ankle_kp_nm_rad",
            "ankle_kd_nm_s",
            "bumper_stiffness_nm_rad",
            "bumper_damping_nm_s",
            "heel_stiffness_n_m",
            "heel_hardening_n_m3",
            "heel_damping_n_s_m",
            "sole_damping_n_s_m",
            "gravity_m_s2",
        )
        for name in non_negative:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise ParameterError(f"{name} ({value!r}) must be a finite number >= 0")
        belt = self.belt_speed_m_s
        if belt is not None and not (
            isinstance(belt, (int, float)) and math.isfinite(belt) and belt >= 0.0
        ):
            raise ParameterError(
                f"belt_speed_m_s ({belt!r}) must be a finite number >= 0 (or None: the walking "
                "reference's design speed)"
            )
        if not (
            isinstance(self.rig_z_lift_m, (int, float)) and -0.05 <= self.rig_z_lift_m <= 0.05
        ):
            raise ParameterError(
                f"rig_z_lift_m ({self.rig_z_lift_m!r}) must be in [-0.05, 0.05] m"
            )
        if not 0.0 <= self.bws_fraction <= 0.9:
            raise ParameterError(f"bws_fraction ({self.bws_fraction!r}) must be in [0, 0.9]")
        for name in ("solver_iterations", "inner_iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"{name} ({value!r}) must be an integer >= 1")
        if self.physics_dt_s > 0.002:
            raise ParameterError(
                f"physics_dt_s ({self.physics_dt_s}) must be <= 0.002 s for the contact to hold"
            )
