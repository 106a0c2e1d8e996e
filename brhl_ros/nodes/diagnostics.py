"""``/diagnostics`` from a node, the ROS convention: a DiagnosticArray while something is wrong.

:class:`DiagnosticsPublisher` publishes one ``diagnostic_msgs/DiagnosticArray`` stamped t for
every control period in which one of its entries is above OK, and one more when all are OK
again; nothing while all is well. The entries come from a pure function of the node's core
(``(level, name, message, values)``, the levels of ``DiagnosticStatus``: 0 OK, 1 WARN, 2 ERROR):
:func:`brhl_ros.loop.faults.diagnostic_entries` for the plant,
:func:`brhl_ros.loop.faults.valve_alarm_entries` for the PAM driver.
"""

from __future__ import annotations

from typing import Sequence

from .. import topics


class DiagnosticsPublisher:
    """A node's ``/diagnostics`` (module docstring), for the hardware ``hardware_id``."""

    def __init__(self, node, hardware_id: str) -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        self._cls = DiagnosticArray
        self._hardware_id = hardware_id
        self._pub = node.create_publisher(
            DiagnosticArray, topics.DIAGNOSTICS, topics.loop_publisher_qos()
        )
        self._active = False

    def send(self, t: int, entries: Sequence[tuple[int, str, str, list[tuple[str, str]]]]) -> None:
        """Publish the period's entries at ``t`` (ns) if one is, or just was, above OK."""
        from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

        active = any(level > 0 for level, *_ in entries)
        if not (active or self._active):
            return
        self._active = active
        msg = self._cls()
        msg.header.stamp = topics.ns_to_stamp(t)
        msg.status = [
            DiagnosticStatus(
                level=bytes([level]), name=name, message=message,
                hardware_id=self._hardware_id,
                values=[KeyValue(key=k, value=v) for k, v in values],
            )
            for level, name, message, values in entries
        ]
        self._pub.publish(msg)
