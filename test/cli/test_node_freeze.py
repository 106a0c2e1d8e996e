"""A realtime run's node freezes: stopped on the clock, continued on the wall time."""

from __future__ import annotations

from brhl_ros.cli.node_freeze import FreezeSchedule
from brhl_ros.loop.faults import check_faults, node_freezes


def test_freezes_come_from_the_specs_in_order_of_start():
    """node_freezes: (node, start stamp, wall duration) of each freeze, the earliest first."""
    faults = check_faults(["node_freeze:plant@2+0.1", "command_loss:knee@1+0.1",
                           "node_freeze:pam_driver@1.5+0.3"], 4.0)
    assert node_freezes(faults) == (("pam_driver", 1_500_000_000, 0.3),
                                    ("plant", 2_000_000_000, 0.1))


def test_a_node_is_stopped_at_its_start_and_continued_after_its_wall_duration():
    """SIGSTOP once the clock reaches the start, SIGCONT once the wall duration has passed."""
    s = FreezeSchedule([("ibl_controller", 2_000_000_000, 0.2)])
    assert s.actions(1_995_000_000, 10.0) == []
    assert s.actions(2_000_000_000, 10.01) == [("stop", "ibl_controller")]
    assert s.frozen() == ["ibl_controller"]
    assert s.actions(2_100_000_000, 10.2) == []  # 0.19 s of wall time
    assert s.actions(2_210_000_000, 10.21) == [("cont", "ibl_controller")]
    assert s.actions(3_000_000_000, 11.0) == [] and s.frozen() == []
    got = s.freezes[0].as_dict()
    assert got["stopped_at_s"] == 2.0 and got["continued_at_s"] == 2.21
    assert abs(got["frozen_wall_s"] - 0.2) < 1e-9


def test_a_frozen_plant_is_continued_on_the_wall_time_though_the_clock_stands():
    """The plant stops the clock when frozen: its SIGCONT comes by wall time alone."""
    s = FreezeSchedule([("plant", 1_000_000_000, 0.1)])
    assert s.actions(1_000_000_000, 5.0) == [("stop", "plant")]
    assert s.actions(1_000_000_000, 5.05) == []
    assert s.actions(1_000_000_000, 5.11) == [("cont", "plant")]


def test_a_second_freeze_of_a_frozen_node_waits_for_the_first_to_end():
    """Two overlapping freezes of one node: the second stops it again after the first's SIGCONT."""
    s = FreezeSchedule([("pid_controller", 1_000_000_000, 0.3), ("pid_controller", 1_100_000_000,
                                                                 0.1)])
    assert s.actions(1_000_000_000, 1.0) == [("stop", "pid_controller")]
    assert s.actions(1_200_000_000, 1.2) == []
    assert s.actions(1_300_000_000, 1.3) == [("cont", "pid_controller"),
                                             ("stop", "pid_controller")]
    assert s.actions(1_400_000_000, 1.41) == [("cont", "pid_controller")]


def test_every_node_still_frozen_is_continued_when_the_run_ends():
    """release() continues what is frozen, with the wall time it stood; a freeze not due stays."""
    s = FreezeSchedule([("gait_reference", 1_000_000_000, 5.0), ("plant", 9_000_000_000, 0.1)])
    s.actions(1_000_000_000, 2.0)
    assert s.release(1_500_000_000, 2.5) == [("cont", "gait_reference")]
    assert s.freezes[0].frozen_wall_s == 0.5 and s.freezes[1].as_dict()["stopped_at_s"] is None
