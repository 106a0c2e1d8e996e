"""A bag's per-cycle topics against the plant's cycle count: the incomplete ones are named."""

from brhl_ros import topics as T
from brhl_ros.analysis.completeness import incomplete_topics


def test_a_topic_with_fewer_messages_than_cycles_is_named_with_its_count():
    """915 cycles: /joint_states 916 is whole, a wrench with 408 and a missing topic are named."""
    counts = {T.JOINT_STATES: 916, T.ARTIFICIAL_FOOT_WRENCH: 408, T.GAIT_REFERENCE: 10}
    topics = [T.JOINT_STATES, T.ARTIFICIAL_FOOT_WRENCH, T.BIONIC_FOOT_WRENCH, T.GAIT_REFERENCE]
    assert incomplete_topics(counts, 915, topics) == {
        T.ARTIFICIAL_FOOT_WRENCH: 408,
        T.BIONIC_FOOT_WRENCH: 0,
    }


def test_topics_that_are_not_one_per_cycle_are_not_checked():
    """Topics not sent once per cycle (diagnostics among them) are never incomplete."""
    # The reference, the status, the markers, the start trigger and the diagnostics (sent only
    # while a fault or the watchdog is active) are never incomplete.
    topics = [T.GAIT_REFERENCE, T.PLANT_STATUS, T.MARKERS, T.START, T.DIAGNOSTICS]
    assert incomplete_topics({}, 915, topics) == {}
