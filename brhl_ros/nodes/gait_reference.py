"""gait_reference node: Winter's normal gait as a stamped joint reference, sent ahead of the loop.

On every ``/clock`` time t (read from the message itself, independent of ``use_sim_time``) it
publishes the samples ``k * period_s`` not yet published up to
``t + REFERENCE_LOOKAHEAD * period_s`` on ``/gait/reference`` (sensor_msgs/JointState: hip, knee,
ankle; position rad, velocity rad/s), one sample per message stamped at its own time, so the
controller holds the sample for t before the plant's state for t arrives. A clock that goes back (a
new run) restarts the sequence at that time.
"""

from __future__ import annotations

import sys
from typing import Callable, Sequence

from rclpy.node import Node

from .. import topics
from .control_io import new_joint_state, set_stamp
from .declare import declare_params
from .lockstep_node import LockstepNode
from .runtime import run_node

from ..loop.reference import ReferenceSchedule
from ..params.gait_reference import PARAMS, build_reference, validate_params
from ..rigs import RIG_JOINTS, Rig


class GaitReferenceNode(LockstepNode, Node):
    """Publishes the gait reference ahead of each /clock tick (brhl_ros.loop.reference)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("gait_reference", **kwargs)
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState

        self.params = declare_params(self, PARAMS, validate_params, on_change=self._on_change)
        self._configure(self.params.values)
        self._pub = self.create_publisher(
            JointState, topics.GAIT_REFERENCE, topics.loop_publisher_qos()
        )
        self._msg = new_joint_state(
            RIG_JOINTS[self.params.values["rig"]].reference, ("position", "velocity")
        )
        self.create_subscription(Clock, topics.CLOCK, self._on_clock, topics.clock_qos())

    def _configure(self, values) -> None:
        model = build_reference(values)  # raises ParameterError (BrhlError) -> rejected or fatal
        self.model = model
        sample: Callable[[float], tuple[Sequence[float], Sequence[float]]]
        if values["rig"] == Rig.BIPED:
            from ..sim.walking_reference import design_for, load_walking_reference

            cadence = values["cadence_steps_per_min"]
            sample = load_walking_reference(cadence, design=design_for(values)).sample
        else:

            def hanging(t_s: float) -> tuple[Sequence[float], Sequence[float]]:
                return model.sample(t_s)[:2]

            sample = hanging

        self.schedule = ReferenceSchedule(
            sample, int(round(values["period_s"] * 1e9)), topics.REFERENCE_LOOKAHEAD
        )
        for report in model.limits:
            if report.violated:
                self.get_logger().warning(
                    f"limit_policy {model.limit_policy}: {report.describe()}"
                )

    def _on_change(self, changed) -> None:
        self._configure(self.merged(changed))  # the new schedule starts at the next clock

    def _on_clock(self, msg) -> None:
        msg_out, pub = self._msg, self._pub
        pos, vel = msg_out.position, msg_out.velocity  # rewritten in place
        for s_ns, q, qd in self.schedule.on_clock(topics.stamp_to_ns(msg.clock)):
            set_stamp(msg_out, s_ns)
            for k, (x, v) in enumerate(zip(q, qd)):
                pos[k], vel[k] = x, v
            pub.publish(msg_out)


def main(args=None) -> None:
    """Entry point of the ``gait_reference`` executable."""
    sys.exit(run_node(GaitReferenceNode, args))
