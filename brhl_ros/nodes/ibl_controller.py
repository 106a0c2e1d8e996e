"""ibl_controller node: the intelligent bionic leg's knee controller (echo, impedance, MR damper).

Subscribes ``/joint_states`` (the bionic knee's angle and rate, the bionic thigh's angle =
``pelvis_pitch + bionic_hip``, the artificial knee's angle), ``/bionic/knee_state`` (the pylon's
axial load from the prosthesis's load cell) and, for echo control, ``/artificial/foot_wrench`` (the
healthy foot's vertical force, for its heel strikes). Once every input stamped t has arrived it
runs the scheme (``scheme``: echo, impedance, damper; brhl_ros.loop.ibl.IblCore) and publishes,
stamped t, once per lockstep cycle:

- ``/ibl/knee_command`` (IBL_KNEE_COMMAND_LABELS): the knee's command for the plant's actuator,
  N m for ``motor`` (echo, impedance), N m s/rad for ``mr_damper`` (damper);
- ``/ibl/phase`` (IBL_PHASE_LABELS): the gait phase the scheme acted in, its index and the time in
  it; the phase's name is the label of the layout's second dimension;
- ``/ibl/sensed`` (IBL_SENSED_LABELS): what the scheme read, the knee's angle and rate, the thigh's
  angle and the pylon load, which differ from the true ones only under the run's sensor faults
  (``faults``: brhl_ros.models.sensor_faults; a missing reading is NaN, and the command then too).

Every scheme's parameters are ROS parameters (brhl_ros.params.ibl_controller), validated by the
laws themselves before they apply, changeable at run time.
"""

from __future__ import annotations

import sys

from rclpy.node import Node

from .. import topics
from ..loop.ibl import IblCore, KneeSenses, ibl_settings
from ..models.gait_phase import PHASE_NAMES
from ..params.ibl_controller import PARAMS, validate_params
from .control_io import (
    JointStateReader,
    LayoutBytesReader,
    WrenchBytesReader,
)
from .declare import declare_params
from .lockstep_node import LockstepNode
from .runtime import run_node

#: The joints the prosthesis reads from /joint_states (the thigh's angle is the bionic hip's plus
#: the pelvis pitch, when the rig has the pitch joint free).
_SENSED = (topics.BIONIC_KNEE, topics.BIONIC_HIP, topics.ARTIFICIAL_KNEE)


def phase_message(stamp_ns: int, index: int, time_in_phase_s: float):
    """Return the /ibl/phase message.

    The labelled fields, and the phase's name as the label of a second dimension (size 0).
    """
    from std_msgs.msg import MultiArrayDimension

    msg = topics.make_layout_msg(
        topics.IBL_PHASE_LABELS, (float(stamp_ns), float(index), time_in_phase_s)
    )
    msg.layout.dim = [*msg.layout.dim, MultiArrayDimension(label=PHASE_NAMES[index], size=0)]
    return msg


class IblControllerNode(LockstepNode, Node):
    """The prosthesis controller as a ROS node (see the module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("ibl_controller", **kwargs)
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray

        self.params = declare_params(self, PARAMS, validate_params, on_change=self._on_change)
        self.core = IblCore(ibl_settings(self.params.values), topics.LOOP_QOS_DEPTH)
        self._reader = JointStateReader(topics.JOINT_STATES, _SENSED, velocity=True)
        self._pitch = JointStateReader(topics.JOINT_STATES, (topics.PELVIS_PITCH,), velocity=False)
        qos = topics.loop_qos()
        pub_qos = topics.loop_publisher_qos()
        self._cmd_pub = self.create_publisher(Float64MultiArray, topics.IBL_KNEE_COMMAND, pub_qos)
        self._phase_pub = self.create_publisher(Float64MultiArray, topics.IBL_PHASE, pub_qos)
        self._sensed_pub = self.create_publisher(Float64MultiArray, topics.IBL_SENSED, pub_qos)
        self._sensed_msg = topics.make_layout_msg(topics.IBL_SENSED_LABELS, (0.0,) * 5)
        self._cmd_msg = topics.make_layout_msg(topics.IBL_KNEE_COMMAND_LABELS, (0.0, 0.0))
        self._phase_msg = phase_message(0, 0, 0.0)
        self.create_subscription(JointState, topics.JOINT_STATES, self._on_state, qos)
        # read from their serialisation (raw subscriptions, :mod:`.control_io`)
        self._knee_reader = LayoutBytesReader(  # the command as received: NaN when it was none
            topics.BIONIC_KNEE_STATE_LABELS, topics.BIONIC_KNEE_STATE,
            nonfinite=("command", "command_applied"),
        )
        self._load_at = topics.BIONIC_KNEE_STATE_LABELS.index("pylon_load_n")
        self._wrench_reader = WrenchBytesReader(topics.ARTIFICIAL_FOOT_WRENCH)
        self.create_subscription(
            Float64MultiArray, topics.BIONIC_KNEE_STATE, self._on_knee_state, qos, raw=True
        )
        self.create_subscription(
            WrenchStamped, topics.ARTIFICIAL_FOOT_WRENCH, self._on_foot_wrench, qos, raw=True
        )
        self.get_logger().info(f"scheme {self.core.settings.scheme}")

    @property
    def answered(self) -> int:
        """Return the number of cycles answered so far."""
        return self.core.answered

    def _on_change(self, changed) -> None:
        self.core.configure(ibl_settings(self.merged(changed)))

    def _on_state(self, msg) -> None:
        def add():
            stamp_ns, pos, vel = self._reader.read(msg)
            knee, hip, artificial_knee = pos
            pitch = self._pitch.read(msg)[1][0] if topics.PELVIS_PITCH in msg.name else 0.0
            senses = KneeSenses(knee, vel[0], pitch + hip, artificial_knee)
            return self.core.add_state(stamp_ns, senses)

        got = self.take(add)
        if got is None:
            return
        arrival, answers = got
        self.answer_arrival(arrival, self._republish, lambda: self.core.waiting(
            topics.JOINT_STATES, topics.BIONIC_KNEE_STATE, topics.ARTIFICIAL_FOOT_WRENCH
        ))
        self._publish(answers)

    def _republish(self) -> None:
        self._cmd_pub.publish(self._cmd_msg)
        self._phase_pub.publish(self._phase_msg)
        self._sensed_pub.publish(self._sensed_msg)

    def _on_knee_state(self, msg) -> None:
        def add():
            values = self._knee_reader.read(msg)
            return self.core.add_load(int(values[0]), values[self._load_at])

        self._publish(self.take(add) or [])

    def _on_foot_wrench(self, msg) -> None:
        def add():
            stamp_ns, force, _ = self._wrench_reader.read(msg)
            return self.core.add_foot_force(stamp_ns, force[2])

        self._publish(self.take(add) or [])

    def _publish(self, answers) -> None:
        for a in answers:
            d = self._cmd_msg.data
            d[0], d[1] = float(a.stamp_ns), a.command
            self._cmd_pub.publish(self._cmd_msg)
            self._phase_msg = phase_message(a.stamp_ns, a.phase.index, a.phase.time_in_phase_s)
            self._phase_pub.publish(self._phase_msg)
            d = self._sensed_msg.data
            for i, x in enumerate((float(a.stamp_ns), *a.sensed)):
                d[i] = x
            self._sensed_pub.publish(self._sensed_msg)


def main(args=None) -> None:
    """Entry point of the ``ibl_controller`` executable."""
    sys.exit(run_node(IblControllerNode, args))
