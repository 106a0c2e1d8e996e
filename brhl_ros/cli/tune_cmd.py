"""``brhl tune``: tune a prosthesis scheme's or the hanging rig's PID parameters with Optuna.

The study (:mod:`brhl_ros.tune`) is set up and checked before anything runs, its trials are run
by ``--workers`` processes (:mod:`brhl_ros.tune.worker`) sharing its storage, and its directory
gets, at the end, trials.csv, plots/, best.yaml and the best configuration run through the real
node graph (``brhl run``) beside the trial's figures. ``--resume`` continues a study, ``--join``
adds workers to one in a shared storage (docs/tuning.md)::

    studies/<study>/
        study.yaml      the study's name, storage and command
        journal.log     the study (Optuna's journal file; absent with --storage URL)
        logs/           each worker's output
        trials.csv      one row per trial
        plots/          optimisation history, parameter importances, parallel coordinates
                        (and the Pareto front with several objectives)
        best.yaml       the best configuration, a layer for brhl run --config
        confirm-trialN/ the best configuration's brhl run
"""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import signal
import socket
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from .. import exit_codes
from ..errors import BrhlError, ConfigError
from ..rigs import RIGS, Rig

#: The environment variable a worker reads its storage URL from (not on its command line).
STORAGE_ENV = "BRHL_TUNE_STORAGE"
STUDY_FILE = "study.yaml"
#: Default gait cycles per trial (the walking schemes' 20-cycle runs, the default experiment's 10).
DEFAULT_CYCLES = {Rig.BIPED: 20, Rig.HANGING: 10}
DEFAULT_TRIALS = 40


def _setup(args: argparse.Namespace):
    """Return the study's setup from the command line, every input checked."""
    from ..config import check_node_params, file_sections, load_experiment
    from ..tune.metrics import DEFAULT_OBJECTIVE, check_metric, limits_for
    from ..tune.space import default_space, load_space, target_of
    from ..tune.trial import TuneSetup
    from .run_config import parse_set

    rig = Rig.parse(args.rig, "--rig", ConfigError)
    target = target_of(rig, args.ibl)
    space = load_space(args.space, target) if args.space else default_space(target)
    names = args.objective or [DEFAULT_OBJECTIVE[target]]
    objectives = tuple(check_metric(m, target) for m in names)
    if len(set(objectives)) != len(objectives):
        raise ConfigError(f"--objective: named twice ({', '.join(objectives)})")
    limits = limits_for(target, args.limit, defaults=not args.no_default_limits)
    layers: dict[str, dict[str, Any]] = {}
    sections: dict[str, Any] = {}
    if args.config:
        layers = load_experiment(args.config)
        sections = file_sections(args.config)
    for node, values in parse_set(args.set).items():
        layers.setdefault(node, {}).update(values)
        check_node_params(node, layers[node], "--set")
    cycles = args.cycles if args.cycles is not None else DEFAULT_CYCLES[rig]
    if cycles < 3:
        raise ConfigError(f"--cycles ({cycles}) must be >= 3 (the first is settling)")
    if args.trials is None:
        args.trials = DEFAULT_TRIALS
    _check_counts(args)
    return TuneSetup(target, int(cycles), space, objectives, limits, layers, sections)


def _check_runs(setup) -> None:
    """Refuse, before anything runs, a setup whose configuration brhl run would refuse."""
    from ..tune.trial import trial_config, trial_layer

    values = setup.space.defaults() or {p.key: p.low for p in setup.space.params}
    trial_config(setup, trial_layer(setup, values))


def _default_name(target: str) -> str:
    return f"{target}-{_dt.datetime.now().strftime('%Y%m%d-%H%M%S')}"


class _Workers:
    """The study's worker processes on this machine, restarted when one dies mid-study."""

    def __init__(
        self, storage_arg: str, study: str, log_dir: Path, seed: int | None,
        deadline_s: float | None = None,
    ) -> None:
        from .processes import ProcessGroup

        env = dict(os.environ)
        env[STORAGE_ENV] = storage_arg
        self.group = ProcessGroup(env, log_dir)
        self.study = study
        self.seed = seed
        self.deadline_s = deadline_s
        self.started = 0
        self.alive: dict[str, Any] = {}

    def start(self) -> None:
        """Start one more worker (its seed its start index's)."""
        from ..tune.study import worker_seed

        self.started += 1
        name = f"worker-{self.started}"
        # -P: the working directory is not on the worker's path (a checkout there is not imported)
        argv = [sys.executable, "-P", "-m", "brhl_ros.tune.worker", "--study", self.study]
        seed = worker_seed(self.seed, self.started)
        if seed is not None:
            argv += ["--seed", str(seed)]
        if self.deadline_s is not None:
            argv += ["--deadline", repr(self.deadline_s)]
        argv += ["--storage", f"env:{STORAGE_ENV}"]
        self.alive[name] = self.group.start(name, argv)

    def exited(self) -> list[tuple[str, Any, int]]:
        """Return and forget the workers that exited: ``(name, child, code)``."""
        out = []
        for name, child in list(self.alive.items()):
            code = child.poll()
            if code is not None:
                out.append((name, child, code))
                del self.alive[name]
        return out

    def stop(self) -> None:
        """Stop every worker (SIGINT: each queues its trial under way again)."""
        self.group.stop_all(timeout_s=15.0)


class _Progress:
    """The trial count, the best so far and the strides simulated: a bar, or a line per change."""

    def __init__(self, enabled: bool, total: int, initial: int) -> None:
        self.bar = None
        self.last: tuple | None = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=initial, unit="trial", dynamic_ncols=True)

    def show(self, finished: int, total: int, best: str, strides: int) -> None:
        """Show the counts (a line only when they changed, without a terminal)."""
        now = (finished, total, best, strides)
        if now == self.last:
            return
        self.last = now
        if self.bar is not None:
            self.bar.total = total
            self.bar.n = finished
            self.bar.set_postfix_str(f"best {best}, {strides} strides", refresh=True)
        else:
            print(f"  trials {finished}/{total}  best {best}  strides {strides}", flush=True)

    def end(self) -> None:
        """Close the bar."""
        if self.bar is not None:
            self.bar.close()


def _supervise(workers: _Workers, study, setup, target: int, progress: bool) -> bool:
    """Watch the workers until the study has its trials; False if interrupted (Ctrl-C)."""
    from ..tune.study import best_value_text, count_trials, requeue_worker_trials

    host = socket.gethostname()
    trials = study.get_trials(deepcopy=False)
    bar = _Progress(progress, target, count_trials(trials).finished)
    try:
        while True:
            for name, child, code in workers.exited():
                if code == 0:
                    continue
                if code > 0:  # its own error (a bad storage or study), or a Ctrl-C of its own
                    workers.stop()
                    raise BrhlError(f"{name} {_describe(code)}: {child.last_error_line()}")
                lost = requeue_worker_trials(study, f"{host}:{child.popen.pid}")
                print(
                    f"brhl tune: {name} {_describe(code)}; trial(s) {lost or 'none'} queued "
                    "again, a new worker started",
                    file=sys.stderr,
                    flush=True,
                )
                workers.start()
            trials = study.get_trials(deepcopy=False)
            counts = count_trials(trials)
            bar.show(counts.finished, target, best_value_text(trials, setup), counts.strides)
            if not workers.alive and (workers.started or counts.finished >= target):
                return True
            time.sleep(0.5)
    except KeyboardInterrupt:
        stopped = [child.popen.pid for child in workers.alive.values()]
        workers.stop()
        # a worker interrupted again while it queued its trial (or killed at the stop's timeout)
        # leaves it running: its trials are queued again here, as a dead worker's are
        for pid in stopped:
            requeue_worker_trials(study, f"{host}:{pid}")
        return False
    finally:
        bar.end()


def _describe(code: int) -> str:
    from .processes import describe_exit

    return describe_exit(code)


def _study_file(out: Path) -> dict[str, Any]:
    path = out / STUDY_FILE
    if not path.is_file():
        raise ConfigError(f"--out {out}: no {STUDY_FILE} (not a brhl tune study directory)")
    try:
        doc = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: malformed YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(doc, dict) or "study" not in doc:
        raise ConfigError(f"{path}: holds no study name")
    return doc


def _resume_storage(args: argparse.Namespace, out: Path, doc: dict[str, Any]) -> str:
    """Return the storage ``--resume`` opens: ``--storage``, else the one study.yaml names.

    Raises
    ------
    ConfigError
        If study.yaml names a URL whose password it does not keep, and no ``--storage`` is given.
    """
    from ..tune.study import JOURNAL

    named = str(doc.get("storage") or JOURNAL)
    if args.storage or named == JOURNAL:
        return _storage_arg(args, out)
    if ":***@" in named:
        raise ConfigError(
            f"--resume: the study is in {named} (its password is not kept in "
            f"{out / STUDY_FILE}): give it with --storage URL"
        )
    return named


def _check_counts(args: argparse.Namespace) -> None:
    """Refuse a bad ``--trials``, ``--timeout`` or ``--workers`` (a new, resumed or joined study).

    Raises
    ------
    ConfigError
        Naming the option and its value.
    """
    if args.trials is not None and args.trials < 1:
        raise ConfigError(f"--trials ({args.trials}) must be >= 1")
    if args.timeout is not None and not args.timeout > 0:
        raise ConfigError(f"--timeout ({args.timeout}) must be > 0 s")
    if args.workers < 0:
        raise ConfigError(f"--workers ({args.workers}) must be >= 0 (0: the workers join)")


def _storage_arg(args: argparse.Namespace, out: Path | None) -> str:
    from ..tune.study import JOURNAL

    if args.storage:
        return args.storage
    if out is None:
        raise ConfigError("--join: needs --storage URL (the study's shared storage)")
    return str((out / JOURNAL).resolve())


def _cmd_tune(args: argparse.Namespace) -> int:
    import optuna

    from ..tune import study as S
    from ..tune.trial import known_metrics

    if args.list_metrics:
        from ..tune.space import target_of

        target = target_of(Rig.parse(args.rig, "--rig", ConfigError), args.ibl)
        print(f"metrics of {target} (--objective, --limit NAME<=V / NAME>=V):")
        print(known_metrics(target))
        return exit_codes.OK
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    _check_counts(args)
    if args.join:
        if not args.storage:
            raise ConfigError("--join: needs --storage URL (the study's shared storage)")
        storage = S.open_storage(args.storage, None)
        study, setup = S.load_study(storage, args.join)
        here = f"{args.join}-{socket.gethostname()}"
        out = Path(args.out) if args.out else Path("studies") / here
        out.mkdir(parents=True, exist_ok=True)
        return _run(args, study, setup, args.storage, out, finish=False)
    if args.resume:
        if not args.out:
            raise ConfigError("--resume: needs --out DIR (the study's directory)")
        out = Path(args.out)
        doc = _study_file(out)
        storage_arg = _resume_storage(args, out, doc)
        storage = S.open_storage(storage_arg, None)
        study, setup = S.load_study(storage, str(doc["study"]))
        if args.trials is not None:
            study.set_user_attr(S.TRIALS_ATTR, int(args.trials))
        return _run(args, study, setup, storage_arg, out, finish=True)
    setup = _setup(args)
    S.make_sampler(args.sampler, setup, args.seed, args.population)
    S.make_pruner(args.pruner, setup, args.prune_warmup)
    _check_runs(setup)
    name = args.study or _default_name(setup.target)
    out = Path(args.out) if args.out else Path("studies") / name
    if out.exists() and any(out.iterdir()):
        raise ConfigError(f"--out {out}: directory exists and is not empty (--resume continues)")
    out.mkdir(parents=True, exist_ok=True)
    storage_arg = _storage_arg(args, out)
    storage = S.open_storage(storage_arg, None)
    study = S.create_study(
        storage, name, setup, args.trials, args.sampler, args.pruner, args.prune_warmup,
        args.population,
    )
    (out / STUDY_FILE).write_text(
        yaml.safe_dump(
            {
                "study": name,
                "storage": S._redact(args.storage) if args.storage else S.JOURNAL,
                "command": "brhl " + " ".join(sys.argv[1:]) if sys.argv[1:2] == ["tune"] else "",
            },
            sort_keys=False,
        )
    )
    print(f"study {name}: {out}")
    print(f"  storage: {S._redact(storage_arg)}")
    print(
        f"  {len(setup.space.params)} parameters, objective(s) {', '.join(setup.objectives)}, "
        f"limits {', '.join(map(str, setup.limits)) or 'none'}"
    )
    return _run(args, study, setup, storage_arg, out, finish=True)


def _run(args, study, setup, storage_arg: str, out: Path, finish: bool) -> int:
    from ..tune import study as S

    target = int(study.user_attrs[S.TRIALS_ATTR])
    deadline = None if args.timeout is None else time.time() + float(args.timeout)
    workers = _Workers(storage_arg, study.study_name, out / "logs", args.seed, deadline)
    started = time.monotonic()
    for _ in range(args.workers):
        workers.start()
    progress = sys.stdout.isatty() if args.progress is None else args.progress
    # SIGTERM stops the study as Ctrl-C does (the workers queue their trials under way again)
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        completed = _supervise(workers, study, setup, target, progress)
    finally:
        signal.signal(signal.SIGTERM, previous)
    wall_s = time.monotonic() - started
    trials = study.get_trials(deepcopy=False)
    counts = S.count_trials(trials)
    print(
        f"trials: {counts.finished} of {target} ({counts.complete} complete, {counts.pruned} "
        f"pruned, {counts.failed} failed), {counts.strides} strides simulated in all, "
        f"{wall_s:.1f} s with {args.workers} worker(s) here"
    )
    if not completed:
        print(
            f"brhl tune: interrupted; the study is kept: brhl tune --resume --out {out} "
            "continues it",
            file=sys.stderr,
        )
    if finish:
        _finish(args, study, setup, out, trials, interrupted=not completed)
    return exit_codes.OK if completed else exit_codes.INTERRUPTED


def _finish(args, study, setup, out: Path, trials, interrupted: bool = False) -> None:
    """Write trials.csv, the plots, best.yaml and run it (interrupted: the files only)."""
    from ..tune import output
    from ..tune.study import best_trials

    csv_path = output.write_trials_csv(trials, setup, out / output.TRIALS_FILE)
    print(f"  trials: {csv_path}")
    if interrupted:
        print("  plots and the best configuration's brhl run: when the study ends (--resume)")
    else:
        files, skipped = output.make_plots(study, setup, out / "plots")
        print(f"  plots: {', '.join(str(f) for f in files) or 'none'}")
        for line in skipped:
            print(f"    left out {line}")
    front = best_trials(trials)
    if not front:
        print("  no trial kept every limit: no best.yaml")
        return
    best = front[0]
    if len(front) > 1:
        print(f"  Pareto front: trials {', '.join(str(t.number) for t in front)}")
    path = output.write_best(setup, best, study.study_name, out)
    print(f"  best: trial {best.number}, {path}")
    baseline = next((t for t in trials if t.user_attrs.get("baseline") and t.user_attrs.get(
        "metrics")), None)
    columns = []
    if baseline is not None:
        columns.append((f"defaults (trial {baseline.number})", baseline.user_attrs["metrics"]))
    columns.append((f"trial {best.number}", best.user_attrs.get("metrics") or {}))
    confirmed = None if args.no_confirm or interrupted else _confirm(setup, best, path, out)
    if confirmed is not None:
        columns.append(("brhl run", confirmed))
    for line in output.comparison_rows(setup, columns):
        print("  " + line)
    if confirmed is not None:
        print("  " + output.agreement(best.user_attrs.get("metrics") or {}, confirmed))


def _confirm(setup, best, best_path: Path, out: Path) -> dict[str, float | None]:
    """Run best.yaml through the node graph (brhl run) and return its metrics."""
    import json

    from ..tune.output import run_command
    from ..tune.trial import recorded_metrics
    from .run_cmd import run_experiment
    from .run_config import RunOptions

    run_dir = out / f"confirm-trial{best.number}"
    summary_path = run_dir / "summary.json"
    if not summary_path.is_file():
        print(f"  confirming: {run_command(setup, best_path)} --out {run_dir}", flush=True)
        result = run_experiment(
            RunOptions(
                config=best_path,
                cycles=setup.cycles,
                rig=setup.rig.value,
                ibl=setup.scheme or "passive",
                out=run_dir,
                progress=False,
            )
        )
        summary = result.summary or {}
    else:
        summary = json.loads(summary_path.read_text())
    print(f"  confirmed: {run_dir}")
    return recorded_metrics(setup.target, summary)


def register(sub) -> None:
    """Add ``brhl tune``."""
    from ..tune.study import PRUNERS, SAMPLERS

    p = sub.add_parser(
        "tune",
        help="tune a prosthesis scheme's or the hanging rig's PID parameters (Optuna)",
        description="Tune parameters in the one-process loop with Optuna, then run the best "
        "configuration through the node graph.",
    )
    p.add_argument("--rig", choices=RIGS, default=Rig.HANGING.value,
                   help="hanging: the PID gains and feedforward advance; biped: a scheme (--ibl)")
    p.add_argument("--ibl", choices=("echo", "impedance", "damper"),
                   help="biped: the prosthesis scheme whose parameters are tuned")
    p.add_argument("--space", type=Path, help="space file (parameters, bounds, log, fixed)")
    p.add_argument("--objective", action="append", default=[], metavar="METRIC",
                   help="minimised (repeat for a Pareto front); --list-metrics names them")
    p.add_argument("--limit", action="append", default=[], metavar="METRIC<=V",
                   help="a constraint (METRIC<=V or METRIC>=V; repeatable)")
    p.add_argument("--no-default-limits", action="store_true",
                   help="drop the target's default limits (no collapse, no clamped command, ...)")
    p.add_argument("--list-metrics", action="store_true", help="list the target's metrics")
    p.add_argument("--trials", type=int,
                   help=f"trials in the study (default {DEFAULT_TRIALS}; with --resume: the new "
                   "count)")
    p.add_argument("--timeout", type=float, metavar="S",
                   help="start no trial after S seconds of wall time (the trials under way end)")
    p.add_argument("--cycles", type=int,
                   help="gait cycles per trial (default 20 biped, 10 hanging)")
    p.add_argument("--workers", type=int, default=1,
                   help="worker processes here (default 1; 0: only workers that --join run "
                   "trials)")
    p.add_argument("--sampler", choices=SAMPLERS, default="auto",
                   help="auto (TPE; NSGA-II for several objectives), tpe, cmaes, gp, nsga2, "
                   "random")
    p.add_argument("--population", type=int, help="CMA-ES or NSGA-II population")
    p.add_argument("--pruner", choices=PRUNERS, default="median",
                   help="median (default): stop a trial worse than the median at the same "
                   "stride; percentile: worse than the best quarter")
    p.add_argument("--prune-warmup", type=int, default=4, metavar="STRIDES",
                   help="strides before a trial may be pruned (default 4)")
    p.add_argument("--seed", type=int, default=0, help="the samplers' seed (default 0)")
    p.add_argument("--out", type=Path, help="the study's directory (default studies/<study>)")
    p.add_argument("--study", help="the study's name (default <target>-<timestamp>)")
    p.add_argument("--storage", help="postgresql://... (default: the journal file in --out)")
    p.add_argument("--resume", action="store_true", help="continue the study in --out")
    p.add_argument("--join", metavar="STUDY", help="add workers to a study in --storage")
    p.add_argument("--config", type=Path, help="configuration layer under the trials' values")
    p.add_argument("--set", action="append", default=[], metavar="NODE.PARAM:=VALUE",
                   help="one parameter under the trials' values (repeatable)")
    p.add_argument("--no-confirm", action="store_true",
                   help="do not run the best configuration through brhl run at the end")
    p.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="show the progress bar (default: on a terminal)")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    p.set_defaults(func=_cmd_tune)
