"""The ``plant`` node's behaviour for the walking rig, without ROS: command slots, start, cycle.

The walking plant holds the last command of each kind with its stamp: the hip torques of both legs
(``/hip/torque_command``), the artificial knee's muscle pressures (``/pam/pressures``) and, when a
prosthesis controller drives the bionic knee, its command (``/ibl/knee_command``). In lockstep it
steps when every command for the current time t has arrived; in realtime a tick steps anyway and
counts the cycle late. A cycle moves the artificial ankle's servo target along the walking
reference (with the leg's inverse-dynamics torque as the servo's feedforward) and steps the physics
(:class:`brhl_ros.sim.biped_sim.BipedSim`).

The knee command of a stamp is **answered** when a message for it arrived, valid or not: a
non-finite or implausible command is no command for the knee's watchdog
(:mod:`brhl_ros.models.knee_watchdog`), counted, and the lockstep goes on. Each command slot
(the hips' torques, the muscles' pressures, the knee's command) has the run's command faults
(:class:`brhl_ros.loop.faults.CommandSlot`): in a loss window the command of every stamp inside
it is lost by rule (the plant does not wait for it and drops it if it comes, the command in force
stays); in a delay window the command of stamp t answers t but the actuator gets the one of
stamp ``t - N h_c``. Each period tells the knee's watchdog whether a valid command came since
the last one (in lockstep, its own stamp's; in realtime a late one counts too).
Perturbations (``perturbations``) act on the rig by rule too: a trip's or a push's impulse
``J`` is a constant force ``J / (n h_c)`` at the link's centre of mass over the ``n`` control
periods whose stamps are in its window (a trip's backward), so the impulse delivered is ``J``
exactly; a belt step sets the belt to ``(1 + p / 100)`` of its speed over its window; a belt
ramp takes it there linearly over its window and keeps it there after.
"""

from __future__ import annotations

import math

from typing import Any, Mapping

from .. import topics
from ..errors import ConfigError, MessageError
from ..models import feedforward as ff_model
from ..models.ankle_push_off import AnklePushOff
from ..models.antagonistic import DEFAULT_KNEE_JOINT
from ..sim.biped_sim import BipedSim, BipedState
from ..sim.walking_kinematics import Kinematics
from ..sim.walking_reference import WalkingReference
from .faults import CommandSlot
from .plant import PlantTiming, SimRun

#: Clearance of the artificial sole above the belt at the start (m): it settles onto it.
START_CLEARANCE_M = 0.0005
#: The prosthetic knee's angle at the start (rad): extended (:meth:`BipedPlant.place`).
START_BIONIC_KNEE_RAD = 0.0


class BipedPlant(SimRun):
    """The walking rig, its command slots and its cycle.

    Parameters
    ----------
    sim
        The rig (owned: :meth:`close` closes it).
    reference
        The walking reference (the ankle's servo target; the start pose).
    timing
        Period, physics steps per period, end of the run.
    knee_commanded
        Whether a prosthesis controller commands the bionic knee (its command is then awaited).
    max_pressure_pa
        The artificial knee muscles' largest allowed pressure (Pa).
    command_slots
        The command faults of the hips, the pressures and the knee, in :attr:`command_topics`'
        order (none: no fault).
    perturbations
        ``(kind, target, start_ns, end_ns, value)`` of the run's trips, pushes and belt steps
        (:func:`brhl_ros.loop.faults.perturbations`).
    fault_windows
        Every fault's ``(name, message, start_ns, end_ns)``, for ``/diagnostics``
        (:func:`brhl_ros.loop.faults.fault_windows`).
    """

    def __init__(
        self,
        sim: BipedSim,
        reference: WalkingReference,
        timing: PlantTiming,
        knee_commanded: bool,
        max_pressure_pa: float = DEFAULT_KNEE_JOINT.muscle.max_pressure_pa,
        command_slots: tuple[CommandSlot, ...] = (),
        perturbations: tuple[tuple[str, str, int, int, float], ...] = (),
        fault_windows: tuple[tuple[str, str, int, int], ...] = (),
    ) -> None:
        self.sim = sim
        self.reference = reference
        self.timing = timing
        self.knee_commanded = knee_commanded
        self._max_pa = float(max_pressure_pa)
        self._chain = ff_model.chain_from_leg()
        s = sim.settings
        carried_kg = sim.weight_n * (1.0 - s.bws_fraction) / s.gravity_m_s2
        self._push_off = AnklePushOff(s.ankle_push_off, carried_kg)
        self.command_topics = (topics.HIP_TORQUE, topics.PAM_PRESSURES) + (
            (topics.IBL_KNEE_COMMAND,) if knee_commanded else ()
        )
        self._stamps = [-1] * len(self.command_topics)
        #: whether a valid knee command came since the last period (late ones too, in realtime)
        self._knee_valid = False
        self.fault_windows = tuple(fault_windows)
        slots = tuple(command_slots) or tuple(CommandSlot() for _ in range(3))
        #: the command faults of the hips, the pressures and the knee
        self.slots = slots[:len(self.command_topics)]
        self.perturbations = tuple(perturbations)
        self._base_belt_m_s = sim.belt_speed_m_s
        period = timing.period_ns
        self._impulse_periods = {}
        for kind, target, a, b, _ in self.perturbations:
            if kind in ("belt_step", "belt_ramp"):
                continue
            n = -(-b // period) - -(-a // period)  # stamps k h_c in [a, b)
            if n < 1:
                raise ConfigError(f"{kind}:{target} window [{a * 1e-9:g}, {b * 1e-9:g}) s "
                                  "holds no control period's stamp: make it longer")
            if target not in sim.link_index:
                raise ConfigError(f"{kind}:{target}: the rig has no {target} link (a trunk "
                                  "needs biped.trunk_mass_kg > 0)")
            self._impulse_periods[(a, b)] = n
        self.cycles = 0
        self.late_commands = 0

    @property
    def lost_commands(self) -> int:
        """Return the knee commands dropped by a command-loss window so far."""
        return self.slots[2].lost if self.knee_commanded else 0

    @property
    def state(self) -> BipedState:
        """Return the rig's current state (shared, filled in place)."""
        return self.sim.state

    # ------------------------------------------------------------------ start
    def place(self) -> None:
        """Put the rig at its start: the reference's pose at t = 0, the prosthetic knee extended.

        The artificial foot just above the belt, the guide moving at the belt speed. The bionic
        leg is in late swing at t = 0; its knee starts extended and at rest (a passive knee rests
        on its stop, and an MR damper cannot extend a flexed knee by itself: started at Winter's
        knee of late swing, 60 deg, the damper landed its first heel strikes 20 deg flexed and
        stumbled in its third cycle, 5.8 mm sole deflection and 92 mm slip; started extended, its
        largest deflection after the first cycle stays below the 3 mm the physics test allows).
        """
        sim, ref = self.sim, self.reference
        (h, k, a), (hd, kd, ad), _ = ref.artificial(0.0)
        bh, bhd, _ = ref.bionic_hip(0.0)
        bk, bkd = START_BIONIC_KNEE_RAD, 0.0
        kin = Kinematics(sim)
        kin.pose((h, k, a), (bh, bk))
        depth = kin.depth_m("artificial")
        sim.reset(depth + START_CLEARANCE_M, (h, k, a, hd, kd, ad), (bh, bk, bhd, bkd))
        self._set_ankle_target(0)

    # ------------------------------------------------------------------ commands
    def _take(self, k: int, stamp_ns: int, command):
        """Return what slot ``k``'s actuator gets for its command of ``stamp_ns`` (None: none).

        A lost command is counted and does not answer its stamp; any other does.
        """
        slot = self.slots[k]
        if slot.is_lost(stamp_ns):
            slot.lost += 1
            return None
        self._stamps[k] = stamp_ns
        return slot.value(stamp_ns, command)

    def set_hip_torques(self, stamp_ns: int, artificial_nm: float, bionic_nm: float) -> None:
        """Take both hips' torque demands (N m, + flexion) for the cycle at ``stamp_ns``."""
        got = self._take(0, stamp_ns, (artificial_nm, bionic_nm))
        if got is not None:
            self.sim.hip_torque_nm[0], self.sim.hip_torque_nm[1] = got

    def set_pressures(self, stamp_ns: int, flexor_pa: float, extensor_pa: float) -> None:
        """Take the artificial knee muscles' pressures (Pa) for the cycle at ``stamp_ns``.

        Raises
        ------
        MessageError
            If a pressure is outside [0, max_pressure_pa] (the command is not taken).
        """
        for label, value in (
            ("flexor_pressure_pa", flexor_pa),
            ("extensor_pressure_pa", extensor_pa),
        ):
            if not 0.0 <= value <= self._max_pa:
                raise MessageError(
                    f"{topics.PAM_PRESSURES}: {label} ({value}) must be in "
                    f"[0, {self._max_pa:g}] Pa"
                )
        got = self._take(1, stamp_ns, (flexor_pa, extensor_pa))
        if got is not None:
            self.sim.pressures_pa = got

    def set_knee_command(self, stamp_ns: int, command: float) -> None:
        """Take the prosthesis controller's knee command for the cycle at ``stamp_ns``.

        A command beyond the actuator's limit is the actuator's to clamp and count; a non-finite
        or implausible one answers the stamp but is no command (the watchdog's: counted in the
        knee's ``invalid_commands``); one for a stamp in a command-loss window is dropped
        (``lost_commands``).

        Raises
        ------
        MessageError
            If no controller is expected.
        """
        if not self.knee_commanded:
            raise MessageError(
                f"{topics.IBL_KNEE_COMMAND}: the bionic knee is passive (no command is taken)"
            )
        got = self._take(2, stamp_ns, command)
        if got is None:  # lost, or late by more than the run so far: the held command stays
            return
        if self.sim.knee.set_command(got):
            self._knee_valid = True

    def commands_complete(self) -> bool:
        """Return whether every command for the current time has arrived."""
        return not self.missing_commands()

    def missing_commands(self) -> list[str]:
        """Return the command topics whose message for the current time has not arrived.

        A command of a stamp in a command-loss window is never missing (it is lost).
        """
        t = self.sim.time_ns
        return [
            topic for topic, s, slot in zip(self.command_topics, self._stamps, self.slots)
            if s != t and not slot.is_lost(t)
        ]

    # ------------------------------------------------------------------ the cycle
    def _set_ankle_target(self, t_ns: int) -> None:
        """Set the ankle servo's target at ``t_ns``.

        The reference's ankle; the servo's feedforward is the leg's inverse dynamics' ankle torque
        plus the stance torque of Winter's ankle moment under the foot's measured load (the last
        period's; :mod:`brhl_ros.models.ankle_push_off`).
        """
        ref = self.reference
        t_s = t_ns * 1e-9
        q, qd, qdd = ref.artificial(t_s)
        torque = ff_model.leg_torques(q, qd, qdd, self._chain)[2]
        torque += self._push_off.torque_nm(ref.phase(t_s), self.sim.state.grf[0][1])
        self.sim.ankle_target = (q[2], qd[2], torque)

    def advance(self) -> BipedState:
        """Apply the commands in force and step one control period (late cycles are counted).

        Raises
        ------
        Collapse
            If the rig collapsed in the period.
        """
        if not self.commands_complete():
            self.late_commands += 1
        if self.knee_commanded:
            self.sim.knee.watch(self._knee_valid)
            self._knee_valid = False
        if self.perturbations:
            self._perturb(self.sim.time_ns)
        self._set_ankle_target(self.sim.time_ns + self.timing.period_ns)
        state = self.sim.step(self.timing.n_steps)
        self.cycles += 1
        if self.sim.viewer is not None:
            self._show(state)
        return state

    def _show(self, state: BipedState) -> None:
        """Update the window: the camera on the pelvis, the artificial leg's reference shown."""
        sim = self.sim
        t_s = sim.time_ns * 1e-9
        names = sim.joint_names
        q = state.position
        actual = tuple(q[names.index(j)] for j in (
            topics.ARTIFICIAL_HIP, topics.ARTIFICIAL_KNEE, topics.ARTIFICIAL_ANKLE))
        sim.viewer.update(t_s, q[names.index("pelvis_x")], self.reference.artificial(t_s)[0],
                          actual)

    def _perturb(self, t_ns: int) -> None:
        """Set the period's external forces and belt speed (module docstring)."""
        sim = self.sim
        period_s = self.timing.period_ns * 1e-9
        forces = []
        belt = self._base_belt_m_s
        for kind, target, a, b, value in self.perturbations:
            if kind == "belt_ramp" and t_ns >= a:
                belt *= 1.0 + value / 100.0 * min(1.0, (t_ns - a) / (b - a))
                continue
            if not a <= t_ns < b:
                continue
            if kind == "belt_step":
                belt *= 1.0 + value / 100.0
                continue
            force = value / (self._impulse_periods[(a, b)] * period_s)
            forces.append((target, (-force if kind == "trip" else force, 0.0)))
        sim.external_forces = forces
        if belt != sim.belt_speed_m_s:
            sim.set_belt_speed(belt)

    def close(self) -> None:
        """Release the physics engine."""
        self.sim.close()


def biped_plant(values: Mapping[str, Any]) -> BipedPlant:
    """Return the walking rig for a set of the ``plant`` node's parameter values, at its start.

    The walking reference is built on the rig's own kinematics
    (:func:`~brhl_ros.sim.walking_reference.walking_reference`); its pelvis height, lifted by
    ``rig_z_lift_m``, is the vertical guidance's target, and without a configured belt speed the
    belt runs at the reference's design speed.

    Raises
    ------
    ParameterError
        If a parameter or the URDF is not usable, or the ``plan.*`` parameters are not the
        rig's (the message names it).
    """
    from ..params.plant import biped_settings, biped_geometry, check_reference_plan
    from ..resources import share_file
    from ..sim.walking_reference import design_for, walking_reference
    from .plant import plant_timing

    urdf = values["biped.urdf_path"] or str(share_file("urdf", "brhl_biped.urdf"))
    check_reference_plan(values)
    timing = plant_timing(values)
    settings = biped_settings(values)
    sim = BipedSim(urdf, settings, biped_geometry(values))
    try:
        cadence = float(values["cadence_steps_per_min"])
        ref = walking_reference(sim, cadence, design=design_for(values))
        if settings.belt_speed_m_s is None:  # the belt under feet that do not slip
            sim.set_belt_speed(ref.design_speed_m_s)
        from .faults import (
            check_faults, command_delay_windows, command_loss_windows, fault_windows,
            perturbations,
        )

        faults = check_faults(values.get("faults", []), (timing.end_ns or 0) * 1e-9 or math.inf,
                              ref.cycle_s, ref.start_phase)
        plant = BipedPlant(sim, ref, timing, values["biped.knee_actuator"] != "passive",
                           command_slots=tuple(
                               CommandSlot(command_loss_windows(faults, target),
                                           command_delay_windows(faults, target), timing.period_ns)
                               for target in ("hips", "pam", "knee")),
                           perturbations=perturbations(faults),
                           fault_windows=fault_windows(faults))
        sim.height_profile = ref.height_profile(settings.rig_z_lift_m)
        sim.pace_profile = ref.pace_profile()
        plant.place()
    except BaseException:
        sim.close()
        raise
    return plant
