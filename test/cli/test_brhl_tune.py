"""`brhl tune` as a command: workers sharing a journal study, a killed worker, Ctrl-C and resume.

Studies are tiny (the hanging rig, a few trials of a few gait cycles, about a second each).
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import optuna
import pytest
from optuna.trial import TrialState

from brhl_ros.tune.study import count_trials, counted, open_storage

pytestmark = pytest.mark.process

BRHL = str(Path(sys.executable).parent / "brhl")
warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
optuna.logging.set_verbosity(optuna.logging.ERROR)


def _ctrl_c_as_a_terminal_gives_it() -> None:
    """Give the child SIGINT's default disposition (a suite run in the background ignores it)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def tune(out: Path, *args: str) -> subprocess.Popen:
    """Start ``brhl tune`` on the hanging rig into ``out`` (its own session, Ctrl-C live)."""
    return subprocess.Popen(
        [BRHL, "tune", "--rig", "hanging", "--out", str(out), "--no-confirm", "--no-progress",
         *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_ctrl_c_as_a_terminal_gives_it,
    )


def trials_of(out: Path, name: str):
    """Return the study's trials as its journal holds them now."""
    storage = open_storage(str(out / "journal.log"), None)
    return optuna.load_study(study_name=name, storage=storage).get_trials()


def wait_for(what, timeout_s: float = 120.0, proc: subprocess.Popen | None = None):
    """Return ``what()`` once truthy; fail if the command ends first or the time runs out."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        got = what()
        if got:
            return got
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"brhl tune ended first ({proc.returncode}): {proc.communicate()}")
        time.sleep(0.05)
    pytest.fail("timed out waiting")


def finish(proc: subprocess.Popen, timeout_s: float = 240.0) -> tuple[int, str, str]:
    """Wait for the command; return its exit code, stdout and stderr."""
    try:
        out, err = proc.communicate(timeout=timeout_s)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    return proc.returncode, out, err


def test_two_workers_finish_a_journal_study_and_write_its_results(tmp_path):
    """4 trials by 2 workers: 4 finished trials, both workers ran some, every output written."""
    out = tmp_path / "s"
    code, stdout, stderr = finish(tune(out, "--study", "two", "--trials", "4", "--workers", "2",
                                       "--cycles", "4"))
    assert code == 0, stderr
    trials = trials_of(out, "two")
    assert count_trials(trials).finished == 4 == len(trials)
    assert len({t.user_attrs["worker"] for t in trials}) == 2
    assert trials[0].user_attrs.get("baseline")
    assert trials[0].params["pid_controller.knee.kp"] == 500
    rows = list(csv.DictReader(open(out / "trials.csv")))
    assert [int(r["number"]) for r in rows] == [0, 1, 2, 3]
    assert (out / "best.yaml").is_file() and (out / "plots" / "history.png").is_file()
    strides = sum(int(t.user_attrs["strides"]) for t in trials)  # 16 unless a trial was pruned
    assert f"{strides} strides simulated in all" in stdout


def test_a_worker_killed_mid_trial_loses_no_trial_and_duplicates_none(tmp_path):
    """SIGKILL a worker mid-trial: the trial is queued again and run; 5 trials, all distinct."""
    out = tmp_path / "s"
    proc = tune(out, "--study", "kill", "--trials", "5", "--workers", "2", "--cycles", "10")

    def running():
        if not (out / "journal.log").exists():
            return None
        for t in trials_of(out, "kill"):
            if t.state == TrialState.RUNNING and "worker" in t.user_attrs:
                return t
        return None

    victim = wait_for(running, proc=proc)
    os.kill(int(victim.user_attrs["worker"].rsplit(":", 1)[1]), signal.SIGKILL)
    code, _, stderr = finish(proc)
    assert code == 0, stderr
    assert "was killed by SIGKILL" in stderr and "queued again" in stderr
    trials = trials_of(out, "kill")
    kept = counted(trials)
    assert len(kept) == 5 and all(t.state.is_finished() for t in trials)
    killed = trials[victim.number]
    assert killed.state == TrialState.FAIL
    (retry,) = [t for t in trials if t.system_attrs.get("failed_trial") == victim.number]
    # the killed trial holds the parameters it had been given when it died; its retry all of them
    assert killed.params.items() <= retry.params.items()
    assert retry.state in (TrialState.COMPLETE, TrialState.PRUNED)
    assert len({tuple(sorted(t.params.items())) for t in kept}) == 5


def interrupt_after_first_trial(out: Path, sig: int):
    """Send ``sig`` to a long study once a trial finished; return its trials then."""
    # a study far too long to end by itself before the signal, however fast its trials run
    proc = tune(out, "--study", "cc", "--trials", "100000", "--workers", "1", "--cycles", "6")
    wait_for(lambda: (out / "journal.log").exists() and any(
        t.state.is_finished() for t in trials_of(out, "cc")), proc=proc)
    os.kill(proc.pid, sig)
    code, _, stderr = finish(proc)
    assert code == 130, stderr
    assert f"brhl tune --resume --out {out}" in stderr
    before = trials_of(out, "cc")
    assert not [t for t in before if t.state == TrialState.RUNNING]
    assert (out / "trials.csv").is_file() and not (out / "plots").exists()
    return before


def test_ctrl_c_stops_cleanly_and_resume_finishes_the_study(tmp_path):
    """SIGINT after the first trial: exit 130, nothing left running; --resume runs the rest."""
    out = tmp_path / "s"
    before = interrupt_after_first_trial(out, signal.SIGINT)
    total = count_trials(before).claimed + 2  # the trial queued again by the stop, and 2 more
    code, stdout, stderr = finish(tune(out, "--resume", "--trials", str(total)))
    assert code == 0, stderr
    after = trials_of(out, "cc")
    assert count_trials(after).finished == total
    done = [t for t in before if t.state in (TrialState.COMPLETE, TrialState.PRUNED)]
    assert all(after[t.number].params == t.params and after[t.number].state == t.state
               for t in done)
    assert (out / "trials.csv").is_file()


def test_sigterm_stops_as_ctrl_c_does(tmp_path):
    """SIGTERM (a service manager's stop) after the first trial: the same clean stop."""
    interrupt_after_first_trial(tmp_path / "s", signal.SIGTERM)
