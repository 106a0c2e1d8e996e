"""Whether a run's bag holds every cycle's messages: the recorder's count against the plant's.

In lockstep every loop topic but a few carries one message per control cycle (the plant's state
and its answers, stamped with the cycle), and the plant counts its cycles (``/plant/status``). A
topic recorded with fewer messages than the plant ran cycles lost some on the way to the recorder
(a recorder starved of CPU behind a fast loop can fall behind a reliable writer's history): the
numbers of the run are then computed on part of it, which :func:`incomplete_topics` makes visible.
"""

from __future__ import annotations

from typing import Mapping

from .. import topics as T

#: Topics that are not one message per cycle: the reference (published ahead), the status and the
#: markers (a few per second), the start trigger, the diagnostics (only while a fault or the
#: knee's watchdog is active).
NOT_PER_CYCLE = frozenset({T.GAIT_REFERENCE, T.PLANT_STATUS, T.MARKERS, T.START, T.DIAGNOSTICS})


def incomplete_topics(
    message_counts: Mapping[str, int], plant_cycles: int, topics: list[str] | tuple[str, ...]
) -> dict[str, int]:
    """Return ``{topic: messages}`` of every per-cycle topic recorded fewer than ``plant_cycles``.

    Parameters
    ----------
    message_counts
        Messages per topic in the bag.
    plant_cycles
        Cycles the plant ran (its status' ``cycles``); each per-cycle topic carries at least that
        many (the initial state adds one to the state's topics).
    topics
        The loop's topics to check (those of :data:`NOT_PER_CYCLE` are skipped).
    """
    return {
        t: int(message_counts.get(t, 0))
        for t in topics
        if t not in NOT_PER_CYCLE and int(message_counts.get(t, 0)) < plant_cycles
    }
