"""brhl tune's study accounting: stale trials queued again, what counts, the feasible best."""

from __future__ import annotations

import fcntl
import os
import time

import optuna
import pytest
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState, create_trial

from brhl_ros.tune.metrics import limits_for
from brhl_ros.tune.space import default_space
from brhl_ros.tune.study import (
    GRACE_S, FlockLock, HeartbeatJournalStorage, _Objective, best_trials, count_trials,
    create_study, open_storage, requeue, work,
)
from brhl_ros.tune.trial import TuneSetup

pytestmark = pytest.mark.filterwarnings(
    "ignore::optuna.exceptions.ExperimentalWarning",
    "ignore:Heartbeat of storage is supposed to be used with Study.optimize",
)
optuna.logging.set_verbosity(optuna.logging.ERROR)
X = {"x": FloatDistribution(0.0, 1.0)}


def _trial(value, x, feasible=True, state=TrialState.COMPLETE):
    t = create_trial(state=state, value=value if state == TrialState.COMPLETE else None,
                     params={"x": x}, distributions=X)
    t.set_constraint("limit", -1.0 if feasible else 2.0)
    return t


def _hanging(cycles=3):
    """Return a study setup of the hanging rig's default space, ``cycles`` gait cycles."""
    return TuneSetup("hanging", cycles, default_space("hanging"), ("knee_rms_deg",),
                     limits_for("hanging", []))


def test_a_running_trial_without_heartbeat_is_failed_and_queued_again(tmp_path):
    """A trial whose heartbeat is older than the grace period: FAIL, a WAITING copy, same x."""
    storage = open_storage(None, tmp_path)
    assert isinstance(storage, HeartbeatJournalStorage)
    study = optuna.create_study(storage=storage, study_name="s")
    trial = study.ask({"x": X["x"]})
    storage.set_trial_system_attr(trial._trial_id, "brhl_heartbeat", time.time() - GRACE_S - 1)
    optuna.storages.fail_stale_trials(study)
    trials = study.get_trials()
    assert [t.state for t in trials] == [TrialState.FAIL, TrialState.WAITING]
    assert trials[1].params == trials[0].params
    assert trials[1].system_attrs["failed_trial"] == 0
    counts = count_trials(trials)
    assert (counts.finished, counts.waiting, counts.claimed) == (0, 1, 1)


def test_a_fresh_heartbeat_keeps_a_trial_running(tmp_path):
    """A trial that beat just now stays RUNNING."""
    storage = open_storage(None, tmp_path)
    study = optuna.create_study(storage=storage, study_name="s")
    trial = study.ask({"x": X["x"]})
    storage.record_heartbeat(trial._trial_id)
    optuna.storages.fail_stale_trials(study)
    assert [t.state for t in study.get_trials()] == [TrialState.RUNNING]


def test_requeue_fails_a_dead_workers_trial_once(tmp_path):
    """requeue(): FAIL and one WAITING copy; a second call on the finished trial adds nothing."""
    study = optuna.create_study(storage=open_storage(None, tmp_path), study_name="s")
    study.ask({"x": X["x"]})
    requeue(study, study.get_trials()[0])
    requeue(study, study.get_trials()[0])
    states = [t.state for t in study.get_trials()]
    assert states == [TrialState.FAIL, TrialState.WAITING]


def test_retried_and_surplus_trials_do_not_count():
    """FAIL trials queued again and surplus ones are left out; a plain FAIL counts as finished."""
    study = optuna.create_study()
    study.add_trial(_trial(1.0, 0.1))
    failed = _trial(None, 0.2, state=TrialState.FAIL)
    study.add_trial(failed)
    retry = _trial(2.0, 0.2)
    retry.system_attrs["retry_history"] = [1]
    study.add_trial(retry)
    surplus = _trial(None, 0.3, state=TrialState.FAIL)
    surplus.set_user_attr("surplus", True)
    study.add_trial(surplus)
    study.add_trial(_trial(None, 0.4, state=TrialState.FAIL))
    c = count_trials(study.get_trials())
    assert (c.finished, c.complete, c.failed) == (3, 2, 1)


def test_the_best_trial_is_the_best_feasible_one():
    """An infeasible trial with a lower value is not the best."""
    study = optuna.create_study()
    for value, ok in ((0.5, False), (1.0, True), (2.0, True)):
        study.add_trial(_trial(value, value / 4, ok))
    (best,) = best_trials(study.get_trials())
    assert best.value == 1.0


def test_several_objectives_give_the_feasible_pareto_front():
    """(1, 3), (2, 2), (3, 1) are the front; (3, 3) is dominated, (0, 0) infeasible."""
    study = optuna.create_study(directions=["minimize", "minimize"])
    for a, b, ok in ((1, 3, True), (2, 2, True), (3, 1, True), (3, 3, True), (0, 0, False)):
        t = create_trial(values=[a, b], params={"x": 0.5}, distributions=X)
        t.set_constraint("limit", -1.0 if ok else 1.0)
        study.add_trial(t)
    front = best_trials(study.get_trials())
    assert [tuple(t.values) for t in front] == [(1, 3), (2, 2), (3, 1)]


def test_an_unknown_storage_url_is_refused():
    """--storage redis://... is not a storage brhl tune opens: one line, password hidden."""
    from brhl_ros.errors import ConfigError

    with pytest.raises(ConfigError, match=r"redis://me:\*\*\*@host/0: must be postgresql"):
        open_storage("redis://me:secret@host/0", None)


def _locked(path) -> bool:
    """Return whether another open of ``path`` is refused its exclusive flock now."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False


def test_the_journal_lock_is_a_kernel_lock_held_between_acquire_and_release(tmp_path):
    """The journal lock holds flock on <journal>.flock from acquire to release; storage uses it.

    The kernel drops such a lock with its holder, so a killed worker leaves none behind.
    """
    journal = str(tmp_path / "journal.log")
    lock = FlockLock(journal)
    assert lock.acquire()
    assert _locked(lock.path)
    lock.release()
    assert not _locked(lock.path)
    storage = open_storage(journal, None)
    optuna.create_study(storage=storage, study_name="s").ask({"x": X["x"]})
    assert os.path.exists(lock.path) and not os.path.exists(journal + ".lock")


def test_a_pruned_trial_records_its_limits_over_the_strides_it_ran():
    """A trial stopped at its first report (stride 2) keeps the metrics and constraints so far."""
    setup = _hanging(4)
    study = optuna.create_study(pruner=optuna.pruners.ThresholdPruner(upper=0.0))
    study.enqueue_trial(setup.space.defaults())
    study.optimize(_Objective(study, setup, 1), n_trials=1)
    (trial,) = study.get_trials()
    assert trial.state == TrialState.PRUNED
    assert trial.user_attrs["strides"] == 2
    assert trial.intermediate_values[2] == trial.user_attrs["metrics"]["knee_rms_deg"] > 0
    assert set(trial.constraints) == {"hip_rms_deg<=1", "hip_max_deg<=2"}
    assert all(c < 0 for c in trial.constraints.values())


def test_a_waiting_trial_is_run_even_when_it_makes_the_count(tmp_path):
    """A 1-trial study: its queued baseline (WAITING, already counted) is run, not skipped."""
    storage = open_storage(None, tmp_path)
    create_study(storage, "one", _hanging(), 1, "random")
    assert work(storage, "one") == 1
    (trial,) = optuna.load_study(study_name="one", storage=storage).get_trials()
    assert trial.state == TrialState.COMPLETE and trial.user_attrs["baseline"]
    assert trial.params == _hanging().space.defaults()


def test_a_retried_trial_is_not_stale_for_the_beat_its_failed_trial_left(tmp_path):
    """A retried trial carrying its failed trial's old beat is not stale once it restarts."""
    # the copy Optuna queues keeps the failed trial's system attributes, its old heartbeat too;
    # the trial's own start is the later of the two, and it is within the grace period
    storage = open_storage(None, tmp_path)
    study = optuna.create_study(storage=storage, study_name="s")
    trial = study.ask({"x": X["x"]})
    storage.set_trial_system_attr(trial._trial_id, "brhl_heartbeat", time.time() - GRACE_S - 1)
    optuna.storages.fail_stale_trials(study)
    retried = study.ask({"x": X["x"]})  # the WAITING copy, now RUNNING
    assert storage.get_trial(retried._trial_id).system_attrs.get("failed_trial") == 0
    assert storage._get_stale_trial_ids(study._study_id) == []


def test_the_population_is_the_studys_and_every_workers_sampler_takes_it(tmp_path):
    """--population is kept with the study, and the sampler a worker builds from it has it."""
    from brhl_ros.tune.study import POPULATION_ATTR, load_study, make_sampler, SAMPLER_ATTR

    storage = open_storage(None, tmp_path)
    setup = TuneSetup("hanging", 3, default_space("hanging"), ("knee_rms_deg", "hip_rms_deg"),
                      limits_for("hanging", []))
    create_study(storage, "p", setup, 4, "nsga2", population=6)
    study, got = load_study(storage, "p")
    sampler = make_sampler(study.user_attrs[SAMPLER_ATTR], got, 0,
                           study.user_attrs[POPULATION_ATTR])
    assert study.user_attrs[POPULATION_ATTR] == 6 and sampler._population_size == 6


def test_the_percentile_pruner_stops_what_the_median_one_lets_go_on():
    """At a stride where four trials gave 1, 2, 3, 4: 2.4 goes on by the median, not the quarter.

    The median of the four is 2.5, their 25th percentile 1.75 (numpy's linear rule): a trial at
    2.4 beats the median and is kept by it, but is pruned by the percentile rule.
    """
    from brhl_ros.tune.study import make_pruner

    setup = _hanging()
    for name, pruned in (("median", False), ("percentile", True), ("none", False)):
        study = optuna.create_study(pruner=make_pruner(name, setup, 2))
        for v in (1.0, 2.0, 3.0, 4.0):
            t = study.ask()
            t.report(v, 2)
            study.tell(t, v)
        t = study.ask()
        t.report(2.4, 2)
        assert bool(t.should_prune()) is pruned, name
