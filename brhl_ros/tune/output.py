"""A study's results in its directory: best.yaml, trials.csv, the plots, the printed comparison.

``best.yaml`` is a configuration layer (``brhl run --config best.yaml`` lays it over the
defaults): the user's layer (with its ``subject:`` and ``faults:``), the space's fixed values and
the best trial's parameters, headed by the command that runs it. ``trials.csv`` holds one row
per trial: number, state, the objectives, whether it kept the limits and is on the (feasible)
front, strides, wall time, worker, the parameters, every metric and every limit's value. The
plots are Optuna's matplotlib ones.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

from optuna.trial import FrozenTrial

from ..config import to_yaml
from .metrics import metrics_of
from .study import best_trials, feasible
from .trial import TuneSetup, trial_layer

BEST_FILE = "best.yaml"
TRIALS_FILE = "trials.csv"


def run_command(setup: TuneSetup, config_path: str | Path) -> str:
    """Return the ``brhl run`` command that runs a layer as the study's trials ran."""
    rig = f"--rig {setup.rig.value}" + (f" --ibl {setup.scheme}" if setup.scheme else "")
    return f"brhl run {rig} --cycles {setup.cycles} --config {config_path}"


def best_yaml(setup: TuneSetup, trial: FrozenTrial, study_name: str) -> str:
    """Return best.yaml's text for a trial (module docstring)."""
    head = [
        f"# brhl tune study {study_name}: trial {trial.number}",
        "# " + ", ".join(
            f"{name} {value:.4g}" for name, value in zip(setup.objectives, trial.values or ())
        ),
        f"# run it: {run_command(setup, BEST_FILE)}",
    ]
    return "\n".join(head) + "\n" + to_yaml(trial_layer(setup, trial.params), setup.sections)


def write_best(setup: TuneSetup, trial: FrozenTrial, study_name: str, out_dir: Path) -> Path:
    """Write best.yaml into the study's directory and return its path."""
    path = Path(out_dir) / BEST_FILE
    path.write_text(best_yaml(setup, trial, study_name))
    return path


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else repr(value)
    return value


def write_trials_csv(trials: Sequence[FrozenTrial], setup: TuneSetup, path: Path) -> Path:
    """Write trials.csv (module docstring) and return its path."""
    params = [p.key for p in setup.space.params]
    metrics = list(metrics_of(setup.target))
    limits = [str(lim) for lim in setup.limits]
    front = {t.number for t in best_trials(trials)}
    head = (
        ["number", "state"] + list(setup.objectives)
        + ["feasible", "best", "strides", "wall_s", "worker", "retry_of", "error"]
        + params + metrics + [f"limit {lim}" for lim in limits]
    )
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(head)
        for t in trials:
            values = list(t.values or [None] * len(setup.objectives))
            m: Mapping[str, Any] = t.user_attrs.get("metrics") or {}
            cons = [t.constraints.get(lim) for lim in limits]
            retry = t.system_attrs.get("failed_trial")
            error = t.user_attrs.get("error") or t.user_attrs.get("collapse") or (
                "surplus" if t.user_attrs.get("surplus") else None
            )
            row = (
                [t.number, t.state.name.lower()] + values
                + [int(feasible(t)), int(t.number in front), t.user_attrs.get("strides"),
                   t.user_attrs.get("wall_s"), t.user_attrs.get("worker"), retry, error]
                + [t.params.get(p) for p in params] + [m.get(k) for k in metrics] + cons
            )
            w.writerow([_cell(v) for v in row])
    return path


def make_plots(study: Any, setup: TuneSetup, plot_dir: Path) -> tuple[list[Path], list[str]]:
    """Draw Optuna's history, importance, parallel-coordinate (and Pareto) plots.

    Returns the files written and, for a plot Optuna could not draw (too few complete trials),
    the reason.
    """
    import warnings

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import optuna
    from optuna.visualization import matplotlib as vis

    plot_dir = Path(plot_dir)
    plot_dir.mkdir(parents=True, exist_ok=True)
    first = setup.objectives[0]
    multi = len(setup.objectives) > 1

    def target0(t: FrozenTrial) -> float:
        return float(t.values[0]) if t.values else math.nan

    kw: dict[str, Any] = {"target": target0, "target_name": first} if multi else {
        "target_name": first
    }
    wanted: list[tuple[str, Any]] = [
        ("history.png", lambda: vis.plot_optimization_history(study, **kw)),
        ("importances.png", lambda: vis.plot_param_importances(study, **kw)),
        ("parallel_coordinate.png", lambda: vis.plot_parallel_coordinate(study, **kw)),
    ]
    if multi:
        wanted.append((
            "pareto_front.png",
            lambda: vis.plot_pareto_front(
                study, target_names=list(setup.objectives)
            ),
        ))
    files, skipped = [], []
    for name, draw in wanted:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            try:
                ax = draw()
            except (ValueError, RuntimeError, ZeroDivisionError) as exc:
                skipped.append(f"{name}: {str(exc).splitlines()[0] if str(exc) else exc}")
                plt.close("all")
                continue
        fig = ax.figure if hasattr(ax, "figure") else ax.flat[0].figure
        fig.set_size_inches(9, 5.5)
        fig.tight_layout()
        path = plot_dir / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path)
    return files, skipped


def comparison_rows(
    setup: TuneSetup,
    columns: Sequence[tuple[str, Mapping[str, float | None]]],
) -> list[str]:
    """Return a markdown table of every metric (rows) over named metric sets (columns)."""
    from ..analysis.compare import to_markdown

    known = metrics_of(setup.target)
    rows = [["metric", "unit"] + [name for name, _ in columns]]
    for key, m in known.items():
        cells = [key, m.unit]
        for _, values in columns:
            v = values.get(key)
            cells.append("-" if v is None else f"{v:.4g}")
        rows.append(cells)
    return to_markdown(rows).splitlines()


def agreement(trial: Mapping[str, float | None], run: Mapping[str, float | None]) -> str:
    """Return how closely the trial's metrics and its ``brhl run``'s agree, as a line."""
    diffs = [
        (abs(float(a) - float(b)), name)
        for name, a in trial.items()
        if a is not None and (b := run.get(name)) is not None
    ]
    missing = sorted(n for n, a in trial.items() if (a is None) != (run.get(n) is None))
    if not diffs:
        return "the trial and brhl run share no metric"
    worst, name = max(diffs)
    text = f"the trial and brhl run agree to {worst:.3g} at most ({name})"
    return text + (f"; given by one only: {', '.join(missing)}" if missing else "")
