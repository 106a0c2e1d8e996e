"""Node freezes of a realtime run: when the supervisor stops a node's process and continues it.

A ``node_freeze:NODE@START+DURATION`` fault (:mod:`brhl_ros.loop.faults`) stops the node's
process with SIGSTOP once the run's clock (``/clock``, simulated time) reaches ``START``, and
continues it with SIGCONT ``DURATION`` seconds of wall time later: a frozen process cannot tell
time, and a frozen plant stops the clock itself. :class:`FreezeSchedule` decides, from the clock
and the wall time the supervisor reads on each turn of its loop, which signal goes to which node,
and keeps what happened (:class:`Freeze`): the clock when the node was stopped and continued and
the wall time it stood, which may exceed the planned duration by one turn of the supervisor's
loop (about 20 ms at most, ``Supervisor._supervise``) and the scheduler's delay.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

#: What the schedule asks of the supervisor: ``("stop" | "cont", node)``.
Action = tuple[str, str]


@dataclass
class Freeze:
    """One node freeze: as planned (start on the clock, wall duration) and as it happened."""

    node: str
    start_ns: int
    duration_s: float
    #: the clock (ns) when SIGSTOP was sent, and the wall time (s, monotonic) of it
    stopped_ns: int | None = None
    stopped_wall_s: float | None = None
    #: the clock (ns) when SIGCONT was sent, and the wall time the node stood (s)
    continued_ns: int | None = None
    frozen_wall_s: float | None = None

    def as_dict(self) -> dict[str, object]:
        """Return the freeze for ``summary.json`` (s; None where it did not happen)."""
        return {
            "node": self.node,
            "planned_start_s": self.start_ns * 1e-9,
            "planned_duration_s": self.duration_s,
            "stopped_at_s": None if self.stopped_ns is None else self.stopped_ns * 1e-9,
            "continued_at_s": None if self.continued_ns is None else self.continued_ns * 1e-9,
            "frozen_wall_s": self.frozen_wall_s,
        }


class FreezeSchedule:
    """The run's node freezes, each stopped on the clock and continued on the wall time.

    Parameters
    ----------
    freezes
        ``(node, start_ns, duration_s)`` (:func:`brhl_ros.loop.faults.node_freezes`).
    """

    def __init__(self, freezes: Sequence[tuple[str, int, float]]) -> None:
        self.freezes = [Freeze(n, int(a), float(d)) for n, a, d in freezes]

    def actions(self, clock_ns: int, wall_s: float) -> list[Action]:
        """Return the signals due at clock ``clock_ns`` and wall time ``wall_s``; mark them sent.

        A node is stopped once the clock has reached its start (never twice at once: a freeze
        of a node already frozen waits for it to be continued) and continued once it has stood
        its duration.
        """
        out: list[Action] = []
        for f in self.freezes:
            if f.stopped_wall_s is not None and f.frozen_wall_s is None:
                if wall_s - f.stopped_wall_s >= f.duration_s:
                    f.continued_ns, f.frozen_wall_s = clock_ns, wall_s - f.stopped_wall_s
                    out.append(("cont", f.node))
        for f in self.freezes:
            if f.stopped_wall_s is None and clock_ns >= f.start_ns and f.node not in self.frozen():
                f.stopped_ns, f.stopped_wall_s = clock_ns, wall_s
                out.append(("stop", f.node))
        return out

    def frozen(self) -> list[str]:
        """Return the nodes stopped and not yet continued (to continue on every way out)."""
        return [
            f.node for f in self.freezes
            if f.stopped_wall_s is not None and f.frozen_wall_s is None
        ]

    def release(self, clock_ns: int, wall_s: float) -> list[Action]:
        """Return a SIGCONT for every node still frozen (the run ends); mark them continued."""
        out: list[Action] = []
        for f in self.freezes:
            if f.stopped_wall_s is not None and f.frozen_wall_s is None:
                f.continued_ns, f.frozen_wall_s = clock_ns, wall_s - f.stopped_wall_s
                out.append(("cont", f.node))
        return out
