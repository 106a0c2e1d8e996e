"""A tuning study in Optuna: storage, sampler, pruner, the worker's loop, the trials' accounting.

Storages: the default is Optuna's journal file in the study's directory (nothing to start), made
heartbeat-aware here (:class:`HeartbeatJournalStorage`) as Optuna's RDB storage is, its writers
serialised by a kernel file lock (:class:`FlockLock`) that a killed worker cannot leave held; a
``postgresql://``, ``mysql://`` or ``sqlite://`` URL is Optuna's
:class:`~optuna.storages.RDBStorage` with its heartbeat. Either way a worker records a heartbeat
every :data:`HEARTBEAT_S` seconds while it runs a trial; a trial whose heartbeat is older than
:data:`GRACE_S` is failed by the next worker that starts a trial and queued again with the same
parameters (:class:`~optuna.storages.RetryHeartbeatStaleTrialCallback`), so a worker killed
mid-trial loses nothing. The study's setup (:class:`~.trial.TuneSetup`) and its trial count are
study attributes: a worker on another machine needs only the storage URL and the study's name.

Counting (:func:`count_trials`): a trial counts once it is finished (complete, pruned, or failed
and not queued again) or claimed (running, waiting); a worker starts no trial once the claimed
and finished ones reach the study's count and none is waiting (a waiting trial, the baseline or
a failed one's copy, is run first), and a trial asked for past the count by two workers at once
is ended at once as ``surplus`` and not counted, so the study ends with exactly its count.
"""

from __future__ import annotations

import fcntl
import math
import os
import socket
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import optuna
from optuna.storages import BaseStorage, JournalStorage, RDBStorage
from optuna.storages import RetryHeartbeatStaleTrialCallback
from optuna.storages._heartbeat import BaseHeartbeat
from optuna.storages.journal import JournalFileBackend
from optuna.storages.journal._file import BaseJournalFileLock
from optuna.trial import FrozenTrial, TrialState

from ..errors import BrhlError, ConfigError
from .trial import TrialResult, TuneSetup, run_trial

#: A running trial's heartbeat period (s), and the age past which it is stale (s).
HEARTBEAT_S = 2
GRACE_S = 10
#: How often a stale trial is queued again before it counts as failed.
MAX_RETRY = 3
#: The journal file in a study's directory.
JOURNAL = "journal.log"
#: Study attributes: the setup (JSON) and the number of trials the study runs.
SETUP_ATTR = "brhl_setup"
TRIALS_ATTR = "brhl_trials"
SAMPLER_ATTR = "brhl_sampler"
#: the sampler's population (``--population``: NSGA-II's, CMA-ES's), None: the sampler's own
POPULATION_ATTR = "brhl_population"
PRUNER_ATTR = "brhl_pruner"
WARMUP_ATTR = "brhl_prune_warmup"
#: Trial attributes.
WORKER_ATTR = "worker"
_HEARTBEAT_ATTR = "brhl_heartbeat"
#: The samplers ``--sampler`` takes (auto: TPE for one objective, NSGA-II for several).
SAMPLERS = ("auto", "tpe", "cmaes", "gp", "nsga2", "random")
PRUNERS = ("median", "percentile", "none")
#: The percentile pruner's percentile: a trial goes on while its stride's objective is among the
#: best quarter of the other trials' at that stride (the median rule keeps the best half).
PRUNE_PERCENTILE = 25.0


class FlockLock(BaseJournalFileLock):
    """The journal's write lock: ``flock`` on ``<journal>.flock``, one holder at a time.

    Optuna's own journal locks (a symlink or an exclusive file) outlive a process killed while it
    writes, and every other worker then waits out their 30 s grace period, its heartbeat
    stalled; the kernel releases this one when its holder dies. Threads of one process (a trial
    and its heartbeat) take turns through a thread lock, each open of the file being its own lock.
    """

    def __init__(self, journal: str) -> None:
        self.path = journal + ".flock"
        self._threads = threading.Lock()
        self._fd: int | None = None

    def acquire(self) -> bool:
        """Block until this process and thread hold the lock; return True."""
        self._threads.acquire()
        fd = -1
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            fcntl.flock(fd, fcntl.LOCK_EX)
        except BaseException:
            if fd >= 0:
                os.close(fd)
            self._threads.release()
            raise
        self._fd = fd
        return True

    def release(self) -> None:
        """Release the lock (closing the file releases the kernel's lock)."""
        fd, self._fd = self._fd, None
        if fd is not None:
            os.close(fd)
        self._threads.release()


def journal_backend(path: Path) -> JournalFileBackend:
    """Return Optuna's journal file backend at ``path``, locked by :class:`FlockLock`."""
    return JournalFileBackend(str(path), lock_obj=FlockLock(str(path)))


class HeartbeatJournalStorage(JournalStorage, BaseHeartbeat):
    """Optuna's journal storage with the RDB storage's heartbeat (a trial system attribute)."""

    def __init__(
        self,
        backend: Any,
        heartbeat_interval: int = HEARTBEAT_S,
        grace_period: int = GRACE_S,
        stale_trial_callback: Callable[[optuna.Study, FrozenTrial], None] | None = None,
    ) -> None:
        super().__init__(backend)
        self.heartbeat_interval = heartbeat_interval
        self.grace_period = grace_period
        self.heartbeat_stale_trial_callback = stale_trial_callback

    def record_heartbeat(self, trial_id: int) -> None:
        """Record that the trial's worker is alive now (wall clock, s)."""
        try:
            self.set_trial_system_attr(trial_id, _HEARTBEAT_ATTR, time.time())
        except optuna.exceptions.UpdateFinishedTrialError:
            pass

    def _get_stale_trial_ids(self, study_id: int) -> list[int]:
        now = time.time()
        stale = []
        for t in self.get_all_trials(study_id, deepcopy=False, states=(TrialState.RUNNING,)):
            beat = t.system_attrs.get(_HEARTBEAT_ATTR)
            if t.datetime_start is not None and (
                beat is None or "failed_trial" in t.system_attrs  # a retry: its beat is the
            ):  # failed trial's (Optuna copies it), older than the retry's own start
                start = t.datetime_start.timestamp()
                beat = start if beat is None else max(float(beat), start)
            if beat is not None and now - float(beat) > self.grace_period:
                stale.append(t._trial_id)
        return stale

    def get_heartbeat_interval(self) -> int | None:
        """Return the heartbeat period (s)."""
        return self.heartbeat_interval

    def get_heartbeat_stale_trial_callback(
        self,
    ) -> Callable[[optuna.Study, FrozenTrial], None] | None:
        """Return what is done with a stale trial (queued again)."""
        return self.heartbeat_stale_trial_callback


def open_storage(url: str | None, study_dir: Path | None) -> BaseStorage:
    """Return the study's storage: the journal in ``study_dir`` (url None) or the URL's.

    Raises
    ------
    ConfigError
        For a URL of an unknown kind, or no URL and no study directory.
    """
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        retry = RetryHeartbeatStaleTrialCallback(max_retry=MAX_RETRY)
    if url is None:
        if study_dir is None:
            raise ConfigError("--storage: needed without a study directory")
        study_dir.mkdir(parents=True, exist_ok=True)
        return HeartbeatJournalStorage(
            journal_backend(study_dir / JOURNAL), stale_trial_callback=retry
        )
    if url.startswith(("postgresql://", "postgresql+", "mysql://", "mysql+", "sqlite://")):
        # Two workers opening a new database at once both create Optuna's tables; the server lets
        # one through and refuses the other (a unique violation in its catalogue): the second
        # opens the tables the first created.
        for attempt in range(3):
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                    return RDBStorage(
                        url,
                        heartbeat_interval=HEARTBEAT_S,
                        grace_period=GRACE_S,
                        heartbeat_stale_trial_callback=retry,
                        engine_kwargs={"pool_pre_ping": True},
                    )
            except Exception as exc:  # the driver's own: unreachable server, bad credentials
                text = str(exc).strip()
                if attempt < 2 and ("UniqueViolation" in text or "already exists" in text):
                    time.sleep(0.5)
                    continue
                first = text.splitlines()[0] if text else type(exc).__name__
                raise ConfigError(f"--storage {_redact(url)}: cannot be opened: {first}") from None
        raise AssertionError("unreachable")
    if url.endswith(".log"):
        path = Path(url)
        path.parent.mkdir(parents=True, exist_ok=True)
        return HeartbeatJournalStorage(journal_backend(path), stale_trial_callback=retry)
    raise ConfigError(
        f"--storage {_redact(url)}: must be postgresql://, mysql://, sqlite:// or a journal file "
        "ending in .log"
    )


def _redact(url: str) -> str:
    """Return the URL without its password."""
    head, at, tail = url.rpartition("@")
    if not at or "://" not in head:
        return url
    scheme, _, cred = head.partition("://")
    user, colon, _ = cred.partition(":")
    return f"{scheme}://{user}:***@{tail}" if colon else url


def make_sampler(
    name: str, setup: TuneSetup, seed: int | None, population: int | None = None
) -> optuna.samplers.BaseSampler:
    """Return the sampler ``--sampler`` names.

    Each trial sets its limits' values as Optuna constraints (:meth:`optuna.Trial.set_constraint`),
    which TPE, NSGA-II and GP use to choose; CMA-ES (Optuna's
    :class:`~optuna.samplers.CmaEsSampler`, started at the space's defaults) does not, and the
    best trial is chosen among the feasible ones whatever the sampler. GP needs PyTorch.

    Raises
    ------
    ConfigError
        For an unknown sampler, one that cannot take several objectives, GP without PyTorch.
    """
    multi = len(setup.objectives) > 1
    if name not in SAMPLERS:
        raise ConfigError(f"--sampler ({name!r}) must be one of {', '.join(SAMPLERS)}")
    if name == "auto":
        name = "nsga2" if multi else "tpe"
    if name == "tpe":
        return optuna.samplers.TPESampler(
            seed=seed, multivariate=True, constant_liar=True,
            n_startup_trials=min(10, max(2, len(setup.space.params))),
        )
    if name == "nsga2":
        return optuna.samplers.NSGAIISampler(
            seed=seed, population_size=population or 20
        )
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if multi:
        raise ConfigError(f"--sampler {name}: takes one objective (use tpe or nsga2 for several)")
    if name == "cmaes":
        import warnings

        with warnings.catch_warnings():
            # x0 is deprecated since Optuna 4.9 and goes in 6.0; until then it starts the search
            # at the defaults (the baseline), which the space's centre need not be near
            warnings.filterwarnings("ignore", "`x0` has been deprecated", FutureWarning)
            return optuna.samplers.CmaEsSampler(
                x0=setup.space.defaults(), seed=seed, popsize=population,
                warn_independent_sampling=False,
            )
    import importlib.util

    if importlib.util.find_spec("torch") is None:
        raise ConfigError(
            "--sampler gp: Optuna's GP sampler needs PyTorch (pip install torch)"
        ) from None
    return optuna.samplers.GPSampler(seed=seed)


def make_pruner(name: str, setup: TuneSetup, warmup_strides: int) -> optuna.pruners.BasePruner:
    """Return the pruner: the median or percentile rule past ``warmup_strides`` strides, or none.

    ``median`` stops a trial whose objective at a stride is worse than the median of the other
    trials' at that stride (Optuna's :class:`~optuna.pruners.MedianPruner`); ``percentile`` worse
    than their best quarter (:data:`PRUNE_PERCENTILE`, :class:`~optuna.pruners.PercentilePruner`):
    it stops more once the sampler converges, when most new trials sit near the median. Both
    wait for 4 finished trials. Several objectives are never pruned (Optuna prunes on one
    reported value).

    Raises
    ------
    ConfigError
        For an unknown pruner or a warm-up below 2 strides (the first is settling).
    """
    if name not in PRUNERS:
        raise ConfigError(f"--pruner ({name!r}) must be one of {', '.join(PRUNERS)}")
    if warmup_strides < 2:
        raise ConfigError(f"--prune-warmup ({warmup_strides}) must be >= 2 strides")
    if name == "none" or len(setup.objectives) > 1:
        return optuna.pruners.NopPruner()
    if name == "percentile":
        return optuna.pruners.PercentilePruner(
            PRUNE_PERCENTILE, n_startup_trials=4, n_warmup_steps=warmup_strides
        )
    return optuna.pruners.MedianPruner(n_startup_trials=4, n_warmup_steps=warmup_strides)


def create_study(
    storage: BaseStorage,
    name: str,
    setup: TuneSetup,
    trials: int,
    sampler: str,
    pruner: str = "median",
    prune_warmup: int = 4,
    population: int | None = None,
) -> optuna.Study:
    """Create the study with its setup, trial count, sampler and pruner as attributes.

    The space's defaults (when they lie inside the bounds) are queued as the first trial: the
    study's baseline.

    Raises
    ------
    ConfigError
        If a study of that name exists in the storage (``--resume`` continues one).
    """
    try:
        study = optuna.create_study(
            storage=storage,
            study_name=name,
            directions=[optuna.study.StudyDirection.MINIMIZE] * len(setup.objectives),
        )
    except optuna.exceptions.DuplicatedStudyError:
        raise ConfigError(
            f"study {name!r} exists in the storage (--resume continues it, --join adds workers)"
        ) from None
    study.set_user_attr(SETUP_ATTR, setup.to_json())
    study.set_user_attr(TRIALS_ATTR, int(trials))
    study.set_user_attr(SAMPLER_ATTR, sampler)
    study.set_user_attr(POPULATION_ATTR, population)
    study.set_user_attr(PRUNER_ATTR, pruner)
    study.set_user_attr(WARMUP_ATTR, int(prune_warmup))
    defaults = setup.space.defaults()
    if defaults is not None:
        study.enqueue_trial(defaults, user_attrs={"baseline": True})
    return study


def load_study(storage: BaseStorage, name: str) -> tuple[optuna.Study, TuneSetup]:
    """Return the study of that name and its setup.

    Raises
    ------
    ConfigError
        If the storage holds no such study, or one that ``brhl tune`` did not create.
    """
    try:
        study = optuna.load_study(study_name=name, storage=storage)
    except KeyError:
        names = [s.study_name for s in storage.get_all_studies()]
        raise ConfigError(
            f"study {name!r}: not in the storage (it holds: {', '.join(names) or 'none'})"
        ) from None
    text = study.user_attrs.get(SETUP_ATTR)
    if text is None:
        raise ConfigError(f"study {name!r}: not a brhl tune study (no {SETUP_ATTR} attribute)")
    return study, TuneSetup.from_json(text)


@dataclass(frozen=True)
class Counts:
    """A study's trials by what they count as (see the module docstring)."""

    finished: int
    running: int
    waiting: int
    complete: int
    pruned: int
    failed: int
    strides: int

    @property
    def claimed(self) -> int:
        """Return the trials finished or under way."""
        return self.finished + self.running + self.waiting


def _requeued(trials: Sequence[FrozenTrial]) -> set[int]:
    out: set[int] = set()
    for t in trials:
        out.update(int(n) for n in t.system_attrs.get("retry_history", ()))
    return out


def counted(trials: Sequence[FrozenTrial]) -> list[FrozenTrial]:
    """Return the trials that count: all but the failed ones queued again and the surplus."""
    again = _requeued(trials)
    return [
        t
        for t in trials
        if not (t.state == TrialState.FAIL and (t.number in again or t.user_attrs.get("surplus")))
    ]


def count_trials(trials: Sequence[FrozenTrial]) -> Counts:
    """Return the study's counts, and the strides its finished trials simulated."""
    kept = counted(trials)
    by = {s: sum(1 for t in kept if t.state == s) for s in TrialState}
    strides = sum(int(t.user_attrs.get("strides", 0)) for t in trials if t.state.is_finished())
    finished = by[TrialState.COMPLETE] + by[TrialState.PRUNED] + by[TrialState.FAIL]
    return Counts(
        finished, by[TrialState.RUNNING], by[TrialState.WAITING], by[TrialState.COMPLETE],
        by[TrialState.PRUNED], by[TrialState.FAIL], strides,
    )


def feasible(trial: FrozenTrial) -> bool:
    """Return whether a complete trial kept every limit (its constraints all <= 0)."""
    return trial.state == TrialState.COMPLETE and all(
        float(c) <= 0.0 for c in trial.constraints.values()
    )


def best_trials(trials: Sequence[FrozenTrial]) -> list[FrozenTrial]:
    """Return the feasible Pareto front (one objective: the best trial), first objective first."""
    ok = [t for t in trials if feasible(t) and t.values is not None]
    front = [
        t
        for t in ok
        if not any(
            all(a <= b for a, b in zip(o.values, t.values))
            and any(a < b for a, b in zip(o.values, t.values))
            for o in ok
        )
    ]
    front.sort(key=lambda t: (tuple(t.values), t.number))
    if len(front) > 1 and len(front[0].values) == 1:
        front = front[:1]
    return front


def worker_name() -> str:
    """Return this process's name in the trials' ``worker`` attribute: ``host:pid``."""
    return f"{socket.gethostname()}:{os.getpid()}"


def requeue(study: optuna.Study, trial: FrozenTrial) -> None:
    """Fail a trial if it still runs and queue it again with the same parameters (once)."""
    storage = study._storage
    if trial.number in _requeued(study.get_trials(deepcopy=False)):
        return
    if trial.state == TrialState.RUNNING:
        try:
            storage.set_trial_state_values(trial._trial_id, TrialState.FAIL)
        except optuna.exceptions.UpdateFinishedTrialError:
            return
        trial = storage.get_trial(trial._trial_id)
    if trial.state == TrialState.FAIL:
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            RetryHeartbeatStaleTrialCallback(max_retry=MAX_RETRY)(study, trial)


def requeue_worker_trials(study: optuna.Study, worker: str) -> list[int]:
    """Fail and queue again the running trials of a worker known to be dead; return them."""
    out = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        if t.user_attrs.get(WORKER_ATTR) == worker:
            requeue(study, t)
            out.append(t.number)
    return out


class _Objective:
    """The study's objective in one worker: a trial's values, its pruning and its attributes."""

    def __init__(self, study: optuna.Study, setup: TuneSetup, target: int) -> None:
        self.study = study
        self.setup = setup
        self.target = target
        self.current: int | None = None

    def _surplus(self, trial: optuna.Trial) -> bool:
        earlier = [
            t for t in counted(self.study.get_trials(deepcopy=False)) if t.number < trial.number
        ]
        return len(earlier) >= self.target

    def __call__(self, trial: optuna.Trial) -> Any:
        self.current = trial._trial_id
        trial.set_user_attr(WORKER_ATTR, worker_name())
        if self._surplus(trial):
            trial.set_user_attr("surplus", True)
            raise _Surplus(f"trial {trial.number}: the study has its {self.target} trials")
        values = {
            p.key: (
                trial.suggest_int(p.key, int(p.low), int(p.high), log=p.log)
                if p.integer
                else trial.suggest_float(p.key, p.low, p.high, log=p.log)
            )
            for p in self.setup.space.params
        }
        single = len(self.setup.objectives) == 1
        reached = 0
        so_far: Mapping[str, float | None] = {}

        def report(stride: int, value: float, metrics: Mapping[str, float | None]) -> None:
            nonlocal reached, so_far
            reached, so_far = stride, metrics
            trial.report(value, stride)
            if trial.should_prune():
                raise optuna.TrialPruned(f"stride {stride}: {value:.4g}")

        started = time.monotonic()
        try:
            result = run_trial(self.setup, values, report if single else None)
        except optuna.TrialPruned:
            # the limits over the strides it ran: a pruned trial that broke one ranks with the
            # infeasible trials, not above them (Optuna's constrained TPE)
            _record(trial, self.setup, TrialResult(dict(so_far), reached),
                    time.monotonic() - started)
            raise
        except BrhlError as exc:
            trial.set_user_attr("error", str(exc))
            raise
        _record(trial, self.setup, result, time.monotonic() - started)
        values_out = result.objectives(self.setup)
        if values_out is None:
            missing = [m for m in self.setup.objectives if result.metrics.get(m) is None]
            why = result.collapse or "the analysis gave no number"
            trial.set_user_attr("error", f"no {', '.join(missing)}: {why}")
            raise _NoValue(f"trial {trial.number}: no {', '.join(missing)} ({why})")
        return values_out[0] if single else values_out


class _Surplus(BrhlError):
    """A trial asked for past the study's count."""


class _NoValue(BrhlError):
    """A trial whose run gave no value of an objective."""


def _record(trial: optuna.Trial, setup: TuneSetup, result: TrialResult, wall_s: float) -> None:
    trial.set_user_attr("metrics", {k: v for k, v in result.metrics.items()})
    for limit, value in zip(setup.limits, result.constraints(setup)):
        trial.set_constraint(str(limit), value)
    trial.set_user_attr("strides", result.strides)
    trial.set_user_attr("wall_s", wall_s)
    if result.collapse:
        trial.set_user_attr("collapse", result.collapse)


def work(
    storage: BaseStorage,
    name: str,
    seed: int | None = None,
    on_trial: Callable[[FrozenTrial], None] | None = None,
    deadline_s: float | None = None,
) -> int:
    """Run trials of the study until it has its count; return the trials this worker ran.

    ``seed`` seeds this worker's sampler (each worker of a study takes its own); ``on_trial`` is
    told each trial this worker finished; no trial is started past ``deadline_s`` (wall clock,
    ``time.time()``). A Ctrl-C (KeyboardInterrupt) fails the trial under way
    and queues it again (``--resume`` runs it), then propagates.
    """
    import logging
    import warnings

    optuna.logging.set_verbosity(logging.WARNING)
    warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
    # CMA-ES says once per trial that it does not use the constraints (module docstring)
    warnings.filterwarnings("ignore", "Constraints have been set, but CmaEsSampler")
    study, setup = load_study(storage, name)
    sampler = make_sampler(str(study.user_attrs.get(SAMPLER_ATTR, "auto")), setup, seed,
                           study.user_attrs.get(POPULATION_ATTR))
    study.sampler = sampler
    warmup = int(study.user_attrs.get(WARMUP_ATTR, 4))
    study.pruner = make_pruner(str(study.user_attrs.get(PRUNER_ATTR, "median")), setup, warmup)
    objective = _Objective(study, setup, int(study.user_attrs[TRIALS_ATTR]))
    ran = 0
    while True:
        objective.target = int(study.user_attrs.get(TRIALS_ATTR, objective.target))
        trials = study.get_trials(deepcopy=False)
        counts = count_trials(trials)
        if counts.claimed >= objective.target and not counts.waiting:
            return ran
        last = max((t.number for t in trials), default=-1)
        if deadline_s is not None and time.time() >= deadline_s:
            return ran
        objective.current = None
        try:
            study.optimize(objective, n_trials=1, catch=(BrhlError,), gc_after_trial=False)
        except KeyboardInterrupt:
            if objective.current is not None:
                requeue(study, storage.get_trial(objective.current))
            else:
                # stopped between Optuna's ask and the objective: the trial it made has no
                # worker yet (another worker's trial asked at that very moment would be queued
                # again too, and that worker goes on: see below)
                for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
                    if t.number > last and WORKER_ATTR not in t.user_attrs:
                        requeue(study, t)
            raise
        except Exception:
            # another worker failed this one's trial as stale meanwhile (this worker stalled
            # past GRACE_S) and queued a copy: Optuna's tell (ValueError, or its own assertion
            # when the objective had returned) or a write to the trial raises; this worker goes on
            if objective.current is None or not _failed_from_under(study, objective.current):
                raise
            continue
        if objective.current is not None:
            done = storage.get_trial(objective.current)
            if not done.user_attrs.get("surplus"):
                ran += 1
            if on_trial is not None:
                on_trial(done)


def _failed_from_under(study: optuna.Study, trial_id: int) -> bool:
    """Return whether a trial was failed and queued again by another worker (stale heartbeat)."""
    trial = study._storage.get_trial(trial_id)
    return trial.state == TrialState.FAIL and trial.number in _requeued(
        study.get_trials(deepcopy=False)
    )


def worker_seed(seed: int | None, index: int) -> int | None:
    """Return worker ``index``'s sampler seed (distinct per worker; None stays None)."""
    return None if seed is None else int(seed) + 1000 * int(index)


def best_value_text(trials: Sequence[FrozenTrial], setup: TuneSetup) -> str:
    """Return the best feasible first objective so far as text, '-' before there is one."""
    front = best_trials(trials)
    if not front or front[0].values is None:
        return "-"
    value = front[0].values[0]
    return f"{value:.3f}" if math.isfinite(value) else "-"
