"""The plant node's topics for each rig: what it publishes every cycle and the commands it takes.

:class:`HangingIO` and :class:`BipedIO` own the rig's core
(:class:`~brhl_ros.loop.plant.HangingPlant`, :class:`~brhl_ros.loop.biped_plant.BipedPlant`,
built by :func:`~brhl_ros.loop.plants.make_plant`), create the rig's publishers and command
subscriptions on the plant node, turn the core's state into messages (:meth:`send`) and messages
into the core's commands (:class:`CommandIO`: reading and rejecting them, and the muscles'
pressures both rigs take). The node (:mod:`brhl_ros.nodes.plant`) keeps what both rigs share: the
clock, the start, the lockstep deadline, the realtime tick and the status.

Every message published each cycle is kept serialized and rewritten in place
(:class:`~brhl_ros.nodes.control_io.SerializedMessage`), and the commands are read from their
serialisation (raw subscriptions, :class:`~brhl_ros.nodes.control_io.LayoutBytesReader`): the
cycle converts no message object. ``/joint_states`` goes out first, the rest after it, while the
controller works on it.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from .. import topics
from ..errors import MessageError
from ..loop.biped_plant import BipedPlant
from ..loop.faults import diagnostic_entries
from ..loop.plant import HangingPlant
from ..loop.plants import make_plant
from ..rigs import Rig
from .control_io import (
    LayoutBytesReader,
    serialized_joint_state,
    serialized_layout,
    serialized_wrench_stamped,
)
from .diagnostics import DiagnosticsPublisher
from .markers import WalkMarkers


class CommandIO:
    """What both rigs' topics share: the node, the command callback, the pressures' command.

    A subclass sets ``plant``, its rig's core.
    """

    plant: HangingPlant | BipedPlant

    def __init__(self, node, on_command: Callable[[], None]) -> None:
        self._node = node
        self._on_command = on_command
        self._pam_reader = LayoutBytesReader(topics.PAM_PRESSURE_LABELS, topics.PAM_PRESSURES)

    def _take(self, reader: LayoutBytesReader, data: bytes, apply: Callable[..., None]) -> None:
        """Read a command's serialisation, hand its values to ``apply``, then tell the node.

        A malformed command, or one the core refuses (MessageError), is rejected and not told.
        """
        try:
            apply(*reader.read(data))
        except MessageError as exc:
            self._node._reject(exc)
            return
        self._on_command()

    def _on_pam(self, data: bytes) -> None:
        def take(stamp, _flexor_setpoint, _extensor_setpoint, flexor_pa, extensor_pa, _saturated):
            self.plant.set_pressures(int(stamp), flexor_pa, extensor_pa)

        self._take(self._pam_reader, data, take)


class HangingIO(CommandIO):
    """The hanging rig's topics (``/joint_states``, ``/pam/state``, ``/fourbar/closure_error``)."""

    plant: HangingPlant

    def __init__(self, node, values: Mapping[str, Any], on_command: Callable[[], None]) -> None:
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray

        super().__init__(node, on_command)
        self.plant = make_plant(Rig.HANGING, values)
        pub_qos, qos = topics.loop_publisher_qos(), topics.loop_qos()
        self.state_pub = node.create_publisher(JointState, topics.JOINT_STATES, pub_qos)
        self._pam_pub = node.create_publisher(Float64MultiArray, topics.PAM_STATE, pub_qos)
        self._closure_pub = node.create_publisher(
            Float64MultiArray, topics.FOURBAR_CLOSURE, pub_qos
        )
        n = len(topics.JOINT_STATE_NAMES)
        self._js = serialized_joint_state(
            topics.JOINT_STATE_NAMES, ("position", "velocity", "effort")
        )
        self._js_arrays = ([0.0] * n, [0.0] * n, [0.0] * n)
        self._pam = serialized_layout(topics.PAM_STATE_LABELS)
        self._closure = serialized_layout(topics.FOURBAR_CLOSURE_LABELS)
        self._hip_reader = LayoutBytesReader(topics.HIP_TORQUE_LABELS, topics.HIP_TORQUE)
        sub = node.create_subscription
        self.command_subs = (
            sub(Float64MultiArray, topics.HIP_TORQUE, self._on_hip, qos, raw=True),
            sub(Float64MultiArray, topics.PAM_PRESSURES, self._on_pam, qos, raw=True),
        )

    def _on_hip(self, data: bytes) -> None:
        def take(stamp, hip_nm):
            self.plant.set_hip_torque(int(stamp), hip_nm)

        self._take(self._hip_reader, data, take)

    def send(self, t: int) -> None:
        """Publish the leg's state for the current time ``t`` (ns)."""
        from ..loop.plant import joint_state_arrays

        st = self.plant.state
        js = self._js
        js.set_stamp(t)
        position, velocity, effort = self._js_arrays
        joint_state_arrays(st, position, velocity, effort)
        js.set(0, position)
        js.set(1, velocity)
        js.set(2, effort)
        self.state_pub.publish(js.data())
        (p1, p2), (e1, e2), (f1, f2) = st.pressure_pa, st.contraction, st.force_n
        self._pam.set(
            0, (t, p1, p2, e1, e2, f1, f2, st.drive_torque_nm, st.knee_torque_nm)
        )
        self._pam_pub.publish(self._pam.data())
        self._closure.set(0, (t, st.closure_error_m))
        self._closure_pub.publish(self._closure.data())


class BipedIO(CommandIO):
    """The walking rig's topics (topics.py's walking section) and its three command slots."""

    plant: BipedPlant

    def __init__(self, node, values: Mapping[str, Any], on_command: Callable[[], None]) -> None:
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray
        from visualization_msgs.msg import MarkerArray

        super().__init__(node, on_command)
        self.plant = make_plant(Rig.BIPED, values)
        sim = self.plant.sim
        pub_qos, qos = topics.loop_publisher_qos(), topics.loop_qos()
        pub = node.create_publisher
        self.state_pub = pub(JointState, topics.JOINT_STATES, pub_qos)
        self._wrench_pubs = (
            pub(WrenchStamped, topics.ARTIFICIAL_FOOT_WRENCH, pub_qos),
            pub(WrenchStamped, topics.BIONIC_FOOT_WRENCH, pub_qos),
        )
        self._knee_pub = pub(Float64MultiArray, topics.BIONIC_KNEE_STATE, pub_qos)
        self._feet_pub = pub(Float64MultiArray, topics.FEET_STATE, pub_qos)
        self._rig_pub = pub(Float64MultiArray, topics.RIG_STATE, pub_qos)
        self._pam_pub = pub(Float64MultiArray, topics.PAM_STATE, pub_qos)
        self._closure_pub = pub(Float64MultiArray, topics.FOURBAR_CLOSURE, pub_qos)
        self._marker_pub = pub(MarkerArray, topics.MARKERS, pub_qos)
        self._js = serialized_joint_state(sim.joint_names, ("position", "velocity", "effort"))
        self._wrenches = (serialized_wrench_stamped("world"), serialized_wrench_stamped("world"))
        self._knee = serialized_layout(topics.BIONIC_KNEE_STATE_LABELS)
        self._feet = serialized_layout(topics.FEET_STATE_LABELS)
        self._rig = serialized_layout(topics.RIG_STATE_LABELS)
        self._pam = serialized_layout(topics.PAM_STATE_LABELS)
        self._closure = serialized_layout(topics.FOURBAR_CLOSURE_LABELS)
        self._knee_slot = sim.joint_names.index(topics.ARTIFICIAL_KNEE)
        self._drive_slot = sim.joint_names.index(topics.ARTIFICIAL_FOURBAR_DRIVE)
        self._hip_reader = LayoutBytesReader(topics.BIPED_HIP_TORQUE_LABELS, topics.HIP_TORQUE)
        self._knee_reader = LayoutBytesReader(  # a NaN command is the knee watchdog's
            topics.IBL_KNEE_COMMAND_LABELS, topics.IBL_KNEE_COMMAND, nonfinite=("command",)
        )
        self._markers = WalkMarkers()
        self._diagnostics = DiagnosticsPublisher(node, "bionic_knee")
        self._marker_period_ns = int(round(topics.MARKER_PERIOD_S * 1e9))
        self._next_marker_ns = 0
        sub = node.create_subscription
        subs = [
            sub(Float64MultiArray, topics.HIP_TORQUE, self._on_hip, qos, raw=True),
            sub(Float64MultiArray, topics.PAM_PRESSURES, self._on_pam, qos, raw=True),
        ]
        if self.plant.knee_commanded:
            subs.append(
                sub(Float64MultiArray, topics.IBL_KNEE_COMMAND, self._on_knee, qos, raw=True)
            )
        self.command_subs = tuple(subs)

    # ------------------------------------------------------------------ commands
    def _on_hip(self, data: bytes) -> None:
        def take(stamp, artificial_nm, bionic_nm):
            self.plant.set_hip_torques(int(stamp), artificial_nm, bionic_nm)

        self._take(self._hip_reader, data, take)

    def _on_knee(self, data: bytes) -> None:
        def take(stamp, command):
            self.plant.set_knee_command(int(stamp), command)

        self._take(self._knee_reader, data, take)

    # ------------------------------------------------------------------ state
    def send(self, t: int) -> None:
        """Publish the rig's state for the current time ``t`` (ns).

        ``/joint_states`` first (what the controllers wait for), then the rest.
        """
        plant = self.plant
        sim, st = plant.sim, plant.state
        js = self._js
        js.set_stamp(t)
        js.set(0, st.position)
        js.set(1, st.velocity)
        js.set(2, st.effort)
        self.state_pub.publish(js.data())
        for msg, pub, (fx, fz, my) in zip(self._wrenches, self._wrench_pubs, st.grf):
            msg.set_stamp(t)
            msg.set(0, (fx, 0.0, fz))
            msg.set(1, (0.0, my, 0.0))
            pub.publish(msg.data())
        self._knee.set(
            0,
            (t, st.knee_command, st.knee_command_applied, st.knee_torque_nm, st.knee_power_w,
             st.pylon_load_n, sim.knee.clamped_commands, sim.knee.invalid_commands,
             plant.lost_commands, sim.knee.watchdog.trips, sim.knee.watchdog.level),
        )
        self._knee_pub.publish(self._knee.data())
        self._diagnostics.send(t, diagnostic_entries(t, plant))
        self._feet.set(0, feet_state_values(t, st, sim.feet_points()))
        self._feet_pub.publish(self._feet.data())
        self._rig.set(
            0,
            (t, st.support_force_n, st.fore_aft_force_n, sim.belt_speed_m_s, sim.weight_n,
             st.pelvis_height_target_m),
        )
        self._rig_pub.publish(self._rig.data())
        self._pam.set(
            0, _pam_state(t, sim, st.position[self._drive_slot], st.effort[self._knee_slot])
        )
        self._pam_pub.publish(self._pam.data())
        self._closure.set(0, (t, st.closure_error_m))
        self._closure_pub.publish(self._closure.data())
        if t >= self._next_marker_ns:
            self._next_marker_ns = t + self._marker_period_ns
            self._marker_pub.publish(self._markers.update(sim, t))


def feet_state_values(t: int, state, feet) -> list[float]:
    """Return /feet/state's values (FEET_STATE_LABELS) from the rig's state and its feet's points.

    ``feet``: each foot's (heel, toe) world points (m), artificial then bionic
    (:meth:`brhl_ros.sim.biped_sim.BipedSim.feet_points`).
    """
    values = [float(t)]
    for k in (0, 1):
        heel, toe = feet[k]
        values += [heel[0], heel[2], toe[0], toe[2], float(state.contact[k]), float(state.flat[k])]
    values.append(state.penetration_m)
    return values


def _pam_state(t: int, sim, drive_rad: float, knee_torque_nm: float) -> tuple[float, ...]:
    """Return /pam/state's values for the walking rig's artificial knee."""
    from ..models import antagonistic

    joint = sim.joint
    p1, p2 = sim.pressures_pa
    e1, e2 = antagonistic.contractions(drive_rad, joint)
    f1, f2 = antagonistic.muscle_forces(p1, p2, drive_rad, 0.0, joint)
    drive_torque = joint.radius_m * (f1 - f2)
    return (t, p1, p2, float(e1), float(e2), float(f1), float(f2), drive_torque, knee_torque_nm)
