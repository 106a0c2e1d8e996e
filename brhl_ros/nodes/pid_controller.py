"""pid_controller node: a standard-form PID per controlled joint (hip, knee), optional feedforward.

Subscribes ``/joint_states`` (plant, stamped t) and ``/gait/reference`` (published ahead, one
sample per message). For each state at t it takes the reference at t (the exact sample, or linear
interpolation between the two samples around t), runs the hip and knee PIDs (models.pid) and
publishes ``/joint_commands`` (names [hip, knee]; effort = torque demand N m, about the hip flexion
and the knee flexion angle; position = reference angle) and ``/tracking_error`` (position =
reference - actual, rad; velocity = reference rate - actual rate, rad/s), both stamped t. A state
that arrives before its reference (and, with feedforward, the reference ``ff_advance_s`` ahead)
waits for it; every state stamp is answered exactly once, in order (a state re-sent with the stamp
just answered gets the same answer again, for a node that missed it at start-up; a state re-sent
while it still waits logs what the node holds and lacks for it). The reference is subscribed
transient local (:func:`brhl_ros.topics.reference_subscription_qos`): its samples are published
once, and a subscription that matched after the first ones went out gets them from the history.

With ``feedforward`` on, the inverse dynamics of the swinging leg (models.feedforward) at the
reference (angle, velocity, and the acceleration by central difference of the buffered reference
velocities) is added to each PID's output before its limits; ``<joint>.ff_advance_s`` takes it from
the reference that far ahead, to make up for an actuator's lag (the knee's valves). On the walking
rig the node also subscribes both feet's wrenches (``/artificial/foot_wrench``,
``/bionic/foot_wrench``, stamped t like the state); with ``stance_feedforward`` it adds each hip's
share of its foot's force (``-J^T F``, :mod:`brhl_ros.models.stance_load`) and the state at t
waits for both.

Gains are ROS parameters (``hip.kp``, ``knee.td_s``, ...; brhl_ros.params.pid_controller),
validated before they are applied and changed bumplessly. ``ti_s = 0`` disables the integral
(Ti = inf).

What the node does with the numbers is :class:`brhl_ros.loop.controller.ControllerCore`; the node
converts messages to floats, calls it and publishes its answers. It reads its inputs from their
serialisation (raw subscriptions) and publishes its answers as serialized messages rewritten in
place (:mod:`brhl_ros.nodes.control_io`).
"""

from __future__ import annotations

import sys

from rclpy.node import Node

from .. import topics
from ..loop.controller import (
    ControllerCore,
    controller_settings,
    rig_feedforward,
    stance_loads,
)
from ..params.pid_controller import GAIN_PREFIX, PARAMS, validate_params
from ..rigs import RIG_JOINTS, Rig
from .control_io import (
    JointStateBytesReader,
    WrenchBytesReader,
    serialized_joint_state,
)
from .declare import declare_params
from .lockstep_node import LockstepNode
from .runtime import run_node


class PidControllerNode(LockstepNode, Node):
    """The rig's joint PIDs between /joint_states, /gait/reference and /joint_commands."""

    def __init__(self, **kwargs) -> None:
        super().__init__("pid_controller", **kwargs)
        from sensor_msgs.msg import JointState

        self.params = declare_params(
            self, PARAMS, validator=validate_params, on_change=self._on_change
        )
        rig = self.params.values["rig"]
        names = RIG_JOINTS[rig]
        self._prefixes = [GAIN_PREFIX[rig][j] for j in names.controlled]
        self._n = len(names.controlled)
        loads = stance_loads(self.params.values)
        self.core = ControllerCore(
            names.controlled,
            [names.reference.index(j) for j in names.controlled],
            controller_settings(self.params.values, self._prefixes),
            rig_feedforward(self.params.values),
            loads,
        )
        self._state_reader = JointStateBytesReader(
            topics.JOINT_STATES, names.controlled + names.feedforward_extra, velocity=True
        )
        self._ref_reader = JointStateBytesReader(
            topics.GAIT_REFERENCE, names.reference, velocity=True
        )
        # kept serialized, rewritten in place every cycle
        self._cmd = serialized_joint_state(names.controlled, ("position", "effort"))
        self._err = serialized_joint_state(names.controlled, ("position", "velocity"))
        self._cmd_data = self._cmd.data()
        self._err_data = self._err.data()
        qos = topics.loop_qos()
        pub_qos = topics.loop_publisher_qos()
        self._cmd_pub = self.create_publisher(JointState, topics.JOINT_COMMANDS, pub_qos)
        self._err_pub = self.create_publisher(JointState, topics.TRACKING_ERROR, pub_qos)
        sub = self.create_subscription
        sub(
            JointState, topics.GAIT_REFERENCE, self._on_reference,
            topics.reference_subscription_qos(), raw=True,
        )
        sub(JointState, topics.JOINT_STATES, self._on_state, qos, raw=True)
        self._loads = loads
        if rig == Rig.BIPED:  # the stance feedforward's force plates (subscribed even when off,
            from geometry_msgs.msg import WrenchStamped  # so that the run's graph is one)

            feet = (topics.ARTIFICIAL_FOOT_WRENCH, topics.BIONIC_FOOT_WRENCH)
            self._wrench_readers = tuple(WrenchBytesReader(topic) for topic in feet)
            for index, topic in enumerate(feet):
                sub(
                    WrenchStamped, topic, lambda msg, k=index: self._on_wrench(k, msg), qos,
                    raw=True,
                )

    @property
    def answered(self) -> int:
        """States answered so far."""
        return self.core.answered

    def _on_change(self, changed) -> None:
        # validated before it applies
        self.core.configure(controller_settings(self.merged(changed), self._prefixes))

    def _on_reference(self, msg) -> None:
        answers = self.take(lambda: self.core.add_reference(*self._ref_reader.read(msg)))
        for answer in answers or ():
            self._publish(answer)

    def _on_wrench(self, index: int, msg) -> None:
        if not self._loads:
            return
        got = self.take(lambda: self._wrench_readers[index].read(msg))
        if got is None:
            return
        stamp_ns, force, torque = got
        for answer in self.core.add_load(stamp_ns, index, (force[0], force[2], torque[1])):
            self._publish(answer)

    def _on_state(self, msg) -> None:
        def add():
            stamp_ns, pos, vel = self._state_reader.read(msg)
            n = self._n
            extra = [x for pair in zip(pos[n:], vel[n:]) for x in pair]  # angle, rate per joint
            return self.core.add_state(stamp_ns, pos[:n], vel[:n], extra)

        got = self.take(add)
        if got is None:
            return
        arrival, answers = got
        self.answer_arrival(arrival, self._republish, self._waiting)
        for answer in answers:
            self._publish(answer)

    def _republish(self) -> None:
        self._cmd_pub.publish(self._cmd_data)
        self._err_pub.publish(self._err_data)

    def _waiting(self):
        feet = (topics.ARTIFICIAL_FOOT_WRENCH, topics.BIONIC_FOOT_WRENCH)[: self._loads]
        return self.core.waiting(topics.JOINT_STATES, topics.GAIT_REFERENCE, feet)

    def _publish(self, answer) -> None:
        cmd, err = self._cmd, self._err
        cmd.set_stamp(answer.stamp_ns)
        cmd.set(0, answer.reference_rad)
        cmd.set(1, answer.torque_nm)
        self._cmd_data = cmd.data()
        self._cmd_pub.publish(self._cmd_data)
        err.set_stamp(answer.stamp_ns)
        err.set(0, answer.error_rad)
        err.set(1, answer.error_rate_rad_s)
        self._err_data = err.data()
        self._err_pub.publish(self._err_data)


def main(args=None) -> None:
    """Entry point of the ``pid_controller`` executable."""
    sys.exit(run_node(PidControllerNode, args))
