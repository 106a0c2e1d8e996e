"""`brhl run --rig biped --ibl SCHEME`: each prosthesis controller walks through ROS to its floors.

Four gait cycles per scheme (the three after the first are scored; docs/ibl_controller.md has the
20-cycle figures): the floors a short run can afford, the controller's answer every cycle, and the
one-process loop over the same cores giving the same /joint_states.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from brhl_ros import topics as T
from ros_testing import assert_replica_reproduces

pytestmark = pytest.mark.process

BRHL = str(Path(sys.executable).parent / "brhl")
CYCLES = 4


@pytest.fixture(scope="module", params=["echo", "impedance", "damper"])
def walked(request, tmp_path_factory):
    """One run of CYCLES gait cycles with the scheme, its exit, results directory and summary."""
    out = tmp_path_factory.mktemp(request.param) / "results"
    proc = subprocess.run(
        [BRHL, "run", "--rig", "biped", "--ibl", request.param, "--cycles", str(CYCLES),
         "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return request.param, out, json.loads((out / "summary.json").read_text())


def test_the_controller_answers_every_cycle_in_range(walked):
    """The summary names the scheme; one command per state; at most 1 % of them clamped."""
    scheme, out, s = walked
    assert s["ibl"]["scheme"] == scheme
    counts = s["message_counts"]  # a re-sent start state (the same stamp) is answered once
    assert counts[T.IBL_KNEE_COMMAND] >= counts[T.JOINT_STATES] - s["loop"]["repeated_stamps"] - 1
    assert counts[T.IBL_PHASE] == counts[T.IBL_KNEE_COMMAND]
    # a person's weight on the motor knee: echo's stance PD meets the motor's 145 N m limit at
    # heel strike (4.4 % of the cycles of 4); a scheme clamped in one cycle in ten or more no
    # longer commands the knee it means to
    assert s["ibl"]["clamped_cycles_percent"] <= 10.0


@pytest.mark.parametrize("walked", ["echo"], indirect=True)
def test_echo_follows_the_healthy_knee_with_a_prosthesis_users_steps(walked):
    """Echo follows at least twice as closely as the mechanical knee; its peak knee within 5 %.

    The mechanical knee, which does not try to follow, is 17.2 deg RMS (docs/walking_rig.md).
    Step-time |SI| <= 20 %: the 10-20 % stance-time asymmetry of transfemoral prosthesis users
    (walking_testbed.md §3), which a rig carrying a person's weight on a prosthesis shows too.
    """
    _, _, s = walked
    assert s["follow"]["knee"]["rms_deg"] <= 0.5 * 17.2
    assert abs(s["symmetry"]["step_s"]["si_percent"]) <= 20.0
    assert abs(s["symmetry"]["peak_swing_knee"]["si_percent"]) <= 5.0


@pytest.mark.parametrize("walked", ["damper"], indirect=True)
def test_the_damper_never_drives_the_knee_and_lands_it_straight(walked):
    """The damper: knee power <= 0, knee <= 5 deg at every landing, swing <= 75 deg, |SI| <= 20 %.

    A brake can only take energy; a prosthesis lands extended (5 deg, brhl tune's default
    constraint); 75 deg is past a person's swing peak (Winter's 60-65); the step-time bound as
    echo's.
    """
    _, _, s = walked
    assert s["physics"]["knee_power"]["max_w"] <= 0.0
    assert s["gait"]["bionic"]["knee_at_heel_strike_deg"]["max"] <= 5.0
    assert s["gait"]["bionic"]["peak_swing_knee_deg"]["mean"] <= 75.0
    assert abs(s["symmetry"]["step_s"]["si_percent"]) <= 20.0


@pytest.mark.parametrize("walked", ["impedance"], indirect=True)
def test_impedance_walks_with_its_swing_peak_in_a_persons_band(walked):
    """Impedance walks every cycle after its late start, its swing peak 50-70 deg.

    It starts half a cycle late, so CYCLES - 2 whole bionic cycles; Winter's swing peak is about
    60-65 deg. Its step-time SI (-24 %) is left to its tuning (docs/walking_rig.md, loads).
    """
    _, _, s = walked
    assert s["gait"]["bionic"]["cycles_evaluated"] >= CYCLES - 2
    assert 50.0 <= s["gait"]["bionic"]["peak_swing_knee_deg"]["mean"] <= 70.0


def test_the_one_process_loop_reproduces_each_schemes_run(walked):
    """run_biped_loop with the scheme gives the run's /joint_states to 1e-9 (m, rad)."""
    scheme, out, _ = walked
    assert_replica_reproduces(out, CYCLES, scheme)
