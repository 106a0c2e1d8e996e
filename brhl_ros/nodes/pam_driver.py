"""pam_driver node: knee torque demand -> the two muscles' pressures (antagonistic model + valves).

For each ``/joint_commands`` message at t (effort = [hip, knee] torque demand, N m) it takes the
drive angle ``fourbar_drive`` from ``/joint_states`` at the same stamp, converts the knee torque to
the drive shaft by virtual work, ``T_drive = T_knee * d(knee)/d(drive)`` (models.fourbar), solves
the antagonistic pair for the flexor and extensor pressure set points
(models.antagonistic.inverse_pressures, around the co-contraction ``base_pressure_pa``), optionally
lead-compensates the commands for the valves' lag (``valve_lead``, models.valve.lead_setpoint),
advances each muscle's valve one control period (models.valve) and publishes, both stamped t
(``stamp_ns``), hip first:

- ``/hip/torque_command`` (HIP_TORQUE_LABELS): the hip demand passed through;
- ``/pam/pressures`` (PAM_PRESSURE_LABELS): set points, the pressures the valves reach, saturated
  flag.

A command that arrives before its state waits for it; each command stamp is answered once (a
command re-sent with the stamp just answered gets the same answer again, for a plant that missed
it; an input re-sent while the driver still waits logs what it holds and lacks).

The chain and the join are :class:`brhl_ros.loop.driver.DriverCore` (around
:class:`~brhl_ros.loop.driver.PamChain`); the node converts messages, calls it and publishes. It
reads its inputs from their serialisation (raw subscriptions) and publishes serialized messages
rewritten in place (:mod:`brhl_ros.nodes.control_io`).
"""

from __future__ import annotations

import sys

from rclpy.node import Node

from .. import topics
from ..errors import MessageError
from ..loop.driver import DriverCore, PamChain, driver_settings
from ..loop.faults import valve_alarm_entries
from ..models.antagonistic import DEFAULT_KNEE_JOINT
from ..params.pam_driver import PARAMS
from ..rigs import RIG_JOINTS
from .control_io import JointStateBytesReader, serialized_layout
from .declare import declare_params
from .lockstep_node import LockstepNode
from .diagnostics import DiagnosticsPublisher
from .runtime import run_node


class PamDriverNode(LockstepNode, Node):
    """Knee torque -> muscle pressures, hip torque passed through."""

    def __init__(self, **kwargs) -> None:
        super().__init__("pam_driver", **kwargs)
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray

        self._max_pa = float(DEFAULT_KNEE_JOINT.muscle.max_pressure_pa)
        self.params = declare_params(self, PARAMS, on_change=self._on_change)
        self.core = DriverCore(
            PamChain(driver_settings(self.params.values, self._max_pa)), topics.LOOP_QOS_DEPTH
        )
        names = RIG_JOINTS[self.params.values["rig"]]
        self._drive_reader = JointStateBytesReader(
            topics.JOINT_STATES, (names.drive,), velocity=False
        )
        self._cmd_reader = JointStateBytesReader(
            topics.JOINT_COMMANDS, names.hips + (names.knee,), velocity=False
        )
        self._n_hips = len(names.hips)
        qos = topics.loop_qos()
        pub_qos = topics.loop_publisher_qos()
        self._hip_pub = self.create_publisher(Float64MultiArray, topics.HIP_TORQUE, pub_qos)
        self._pam_pub = self.create_publisher(Float64MultiArray, topics.PAM_PRESSURES, pub_qos)
        # kept serialized, rewritten in place every cycle
        self._hip = serialized_layout(names.hip_labels)
        self._pam = serialized_layout(topics.PAM_PRESSURE_LABELS)
        self._hip_data = self._hip.data()
        self._pam_data = self._pam.data()
        self._diagnostics = DiagnosticsPublisher(self, "pam_driver")
        sub = self.create_subscription
        sub(JointState, topics.JOINT_STATES, self._on_state, qos, raw=True)
        sub(JointState, topics.JOINT_COMMANDS, self._on_command, qos, raw=True)

    @property
    def answered(self) -> int:
        """Commands answered so far."""
        return self.core.answered

    def _on_change(self, changed) -> None:
        self.core.chain.configure(driver_settings(self.merged(changed), self._max_pa))

    def _on_state(self, msg) -> None:
        def add():
            stamp_ns, pos, _ = self._drive_reader.read(msg)
            return stamp_ns == self.core.newest_state_ns, self.core.add_state(stamp_ns, pos[0])

        got = self.take(add)
        if got is None:
            return
        resent, answers = got
        if resent:  # the plant's re-sent start state: waiting for its command, if unanswered
            self.log_waiting(self._waiting())
        self._publish_all(answers)

    def _waiting(self):
        return self.core.waiting(topics.JOINT_STATES, topics.JOINT_COMMANDS)

    def _on_command(self, msg) -> None:
        def add():
            stamp_ns, _, _ = self._cmd_reader.read(msg)
            efforts = self._cmd_reader.efforts(msg)
            n = self._n_hips
            return self.core.add_command(stamp_ns, tuple(efforts[:n]), efforts[n])

        got = self.take(add)
        if got is None:
            return
        arrival, answers = got
        self.answer_arrival(arrival, self._republish, self._waiting)
        self._publish_all(answers)

    def _republish(self) -> None:
        self._hip_pub.publish(self._hip_data)
        self._pam_pub.publish(self._pam_data)

    def _publish_all(self, answers) -> None:
        dropped = self.core.dropped_ns
        while dropped:
            stamp = dropped.pop(0)
            self._reject(
                MessageError(
                    f"{topics.JOINT_COMMANDS}: no {topics.JOINT_STATES} at stamp {stamp} ns"
                )
            )
        for answer in answers:
            self._hip.set(0, (answer.stamp_ns, *answer.hip_torques_nm))
            self._hip_data = self._hip.data()
            self._hip_pub.publish(self._hip_data)
            pr = answer.pressures
            self._pam.set(
                0,
                (answer.stamp_ns, pr.flexor_setpoint_pa, pr.extensor_setpoint_pa, pr.flexor_pa,
                 pr.extensor_pa, 1.0 if pr.saturated else 0.0),
            )
            self._pam_data = self._pam.data()
            self._pam_pub.publish(self._pam_data)
            if self.core.chain.faults:  # the valves' alarm (only a faulty valve can raise it)
                self._diagnostics.send(answer.stamp_ns, valve_alarm_entries(self.core.chain))


def main(args=None) -> None:
    """Entry point of the ``pam_driver`` executable."""
    sys.exit(run_node(PamDriverNode, args))
