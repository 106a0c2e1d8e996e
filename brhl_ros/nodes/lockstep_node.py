"""What the lockstep loop's nodes share: read or reject, a merged parameter change, a repeat.

Each of the loop's nodes (gait_reference, pid_controller, pam_driver, ibl_controller) converts a
message, hands it to its core and publishes what the core answers. Around that, the same three
things: a message that cannot be read is rejected and the node goes on (:meth:`take`, through
:class:`~brhl_ros.nodes.control_io.RejectsMalformed`); a parameter change is applied as the whole
set with the change laid over (:meth:`merged`); and a stamp offered again is answered again, the
plant re-sending its start state until the loop has matched (:meth:`answer_arrival`: the last
answer published again on :attr:`~brhl_ros.loop.lockstep.Arrival.REPEAT`, what the node still
waits for logged on :attr:`~brhl_ros.loop.lockstep.Arrival.DUPLICATE`).
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, TypeVar

from ..errors import BrhlError
from ..loop.lockstep import Arrival, Waiting
from .control_io import RejectsMalformed

T = TypeVar("T")


class LockstepNode(RejectsMalformed):
    """Mixin of the loop's nodes (module docstring); the node has ``params`` (its values)."""

    params: Any

    def merged(self, changed: Mapping[str, Any]) -> dict[str, Any]:
        """Return the node's parameter values with ``changed`` laid over them."""
        values = dict(self.params.values)
        values.update(changed)
        return values

    def take(self, read: Callable[[], T]) -> T | None:
        """Return ``read()``, or None when the message is malformed (rejected and counted)."""
        try:
            return read()
        except BrhlError as exc:
            self._reject(exc)
            return None

    def answer_arrival(
        self,
        arrival: Arrival,
        republish: Callable[[], None],
        waiting: Callable[[], Waiting | None],
    ) -> None:
        """Publish the last answer again for a repeated stamp; log what a duplicate waits for."""
        if arrival is Arrival.REPEAT:
            republish()
        elif arrival is Arrival.DUPLICATE:
            self.log_waiting(waiting())

    def log_waiting(self, waiting: Waiting | None) -> None:
        """Log what the oldest pending stamp holds and lacks (nothing when none waits)."""
        if waiting is not None:
            self.get_logger().warning(waiting.describe())
