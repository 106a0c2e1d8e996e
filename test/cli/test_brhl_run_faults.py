"""``brhl run --fault`` and ``brhl faults``: command and sensor faults on record, the suite."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from brhl_ros import topics as T
from brhl_ros.bag.reader import read_messages

pytestmark = pytest.mark.process


def test_command_and_sensor_faults_act_as_specified_in_the_bag_and_the_summary(tmp_path):
    """Command and sensor faults act as specified, in the bag and in the summary."""
    # A command loss trips the watchdog; a knee-angle bias reads 5 deg more in its window and
    # the true angle elsewhere; a load dropout at the second bionic heel strike (1.4286 s, 10
    # ms: the stamps 1.430 and 1.435 s) reads NaN, answered as two invalid commands; all named
    # in /diagnostics.
    out = tmp_path / "run"
    r = subprocess.run(
        [str(Path(sys.executable).parent / "brhl"), "run", "--rig", "biped", "--ibl", "damper",
         "--cycles", "2", "--fault", "command_loss:knee@0.5+0.1",
         "--fault", "sensor_bias:knee_angle@0.2+0.2,offset=5",
         "--fault", "sensor_dropout:pylon_load@bionic_hs2+0.01",
         "--fault", "trip:bionic_foot@1.0+0.02,impulse=1.5",
         "--fault", "valve_stuck:flexor@1.8+0.2", "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    ibl = summary["ibl"]
    wd = ibl["watchdog"]
    # 20 lost periods; the 4th in a row (0.515 s) trips, the state at 0.52 s carries it
    assert (wd["trips"], wd["lost_commands"], wd["windows"][0][0]) == (1, 20, 0.52)
    assert wd["invalid_commands"] == 2
    assert ibl["faults"][2] == "sensor_dropout:pylon_load@1.428571429+0.01,at=bionic_hs2"
    names = set()
    for m in read_messages(out / "bag", topics=[T.DIAGNOSTICS]):
        msg = deserialize_message(m.data, DiagnosticArray)
        names.update(s.name for s in msg.status if s.level != b"\x00")
    assert names == {"bionic_knee: watchdog", "fault: command_loss knee",
                     "fault: sensor_bias knee_angle", "fault: sensor_dropout pylon_load",
                     "fault: trip bionic_foot", "fault: valve_stuck flexor",
                     "pam_driver: valve alarm flexor"}
    true_knee = {}
    for m in read_messages(out / "bag", topics=[T.JOINT_STATES]):
        js = deserialize_message(m.data, JointState)
        stamp = js.header.stamp.sec * 10**9 + js.header.stamp.nanosec
        true_knee[stamp] = js.position[list(js.name).index(T.BIONIC_KNEE)]
    offsets, missing = {}, []
    for m in read_messages(out / "bag", topics=[T.IBL_SENSED]):
        stamp, knee, _, _, load = deserialize_message(m.data, Float64MultiArray).data
        offsets[int(stamp)] = knee - true_knee[int(stamp)]
        if math.isnan(load):
            missing.append(int(stamp))
    biased = {s for s, d in offsets.items() if d != 0.0}
    assert biased == {s for s in offsets if 200_000_000 <= s < 400_000_000}
    assert max(abs(offsets[s] - math.radians(5.0)) for s in biased) < 1e-12
    assert missing == [1_430_000_000, 1_435_000_000]
    # the report's fault-free rerun reproduces the run before the first fault (to the graph's
    # 1e-9 rad, 6e-8 deg) and gives each fault its response
    sec = summary["faults"]
    assert sec["pre_fault_deviation_deg"] < 1e-6
    assert [r["window_s"][0] for r in sec["faults"]] == [0.5, 0.2, 1.4286, 1.0, 1.8]
    ((name, windows),) = sec["valve_alarms"].items()  # the stuck flexor's, inside its window
    assert name == "pam_driver: valve alarm flexor" and 1.8 <= windows[0][0] < 2.0
    assert all(r["collapsed"] is False for r in sec["faults"])


def test_a_frozen_controller_trips_the_watchdog_in_a_realtime_run(tmp_path):
    """A realtime run stops the controller 200 ms (SIGSTOP): the watchdog trips, the run ends."""
    # The freeze is stopped once the clock reaches 1.0 s and continued after 0.2 s of wall time;
    # with no command for more than the watchdog's 20 ms (4 periods) inside it, the watchdog must
    # trip, between the stop and the continue plus 20 ms; /diagnostics names the planned window.
    out = tmp_path / "run"
    r = subprocess.run(
        [str(Path(sys.executable).parent / "brhl"), "run", "--rig", "biped", "--ibl", "damper",
         "--mode", "realtime", "--cycles", "2", "--fault", "node_freeze:ibl_controller@1.0+0.2",
         "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "node freeze: ibl_controller stopped at t = " in r.stdout
    summary = json.loads((out / "summary.json").read_text())
    (freeze,) = summary["loop"]["node_freezes"]
    assert freeze["node"] == "ibl_controller" and freeze["stopped_at_s"] >= 1.0
    assert freeze["frozen_wall_s"] >= 0.2 and freeze["continued_at_s"] > freeze["stopped_at_s"]
    wd = summary["ibl"]["watchdog"]
    assert wd["trips"] >= 1
    # (a realtime run may trip it elsewhere too, on commands late by 4 periods: one trip at least
    # starts inside the freeze)
    assert any(freeze["stopped_at_s"] < a <= freeze["continued_at_s"] + 0.02
               for a, _ in wd["windows"]), wd["windows"]
    names = set()
    for m in read_messages(out / "bag", topics=[T.DIAGNOSTICS]):
        msg = deserialize_message(m.data, DiagnosticArray)
        names.update(s.name for s in msg.status if s.level != b"\x00")
    assert {"bionic_knee: watchdog", "fault: node_freeze ibl_controller"} <= names
    assert summary["faults"]["faults"][0]["spec"] == "node_freeze:ibl_controller@1+0.2"


def test_brhl_faults_prints_the_table_and_writes_its_files(tmp_path):
    """The faults command prints its table and writes the summary, the CSV and the figure."""
    # ``brhl faults`` with one given fault: the fault-free and the faulty run, one table row
    # naming the fault and its moment, the summary, the CSV and the figure.
    out = tmp_path / "suite"
    r = subprocess.run(
        [str(Path(sys.executable).parent / "brhl"), "faults", "--ibl", "damper", "--cycles", "3",
         "--workers", "1", "--fault", "command_loss:knee@bionic_hs2+75%+0.1", "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    (line,) = [x for x in r.stdout.splitlines() if "command_loss:knee" in x]
    assert [c.strip() for c in line.split("|")[1:4]] == ["command_loss:knee", "given",
                                                         "2.286-2.386"]
    (row,) = json.loads((out / "faults.json").read_text())["faults"]
    assert row["watchdog_trips"] == 1 and row["lost_commands"] == 20
    assert row["response"]["bionic_knee_deviation_deg"] > 0.0
    assert (out / "faults.csv").read_text().count("\n") == 2
    assert (out / "faults.png").stat().st_size > 10_000


def test_brhl_faults_refuses_a_bad_spec_before_any_run(tmp_path):
    """A bad fault spec is one line naming it, exit 2, nothing written."""
    r = subprocess.run(
        [str(Path(sys.executable).parent / "brhl"), "faults", "--ibl", "echo",
         "--fault", "sensor_noise:ankle@1+0.1", "--out", str(tmp_path / "x")],
        capture_output=True, text=True, timeout=120,
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "sensor_noise:ankle@1+0.1" in r.stderr and not (tmp_path / "x").exists()
