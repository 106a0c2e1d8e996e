"""One tuning trial: a configuration walked (or swung) in the one-process loop and scored.

:class:`TuneSetup` is everything a study's workers share (stored with the study, so a worker on
another machine needs only the storage and the study's name): the target, the gait cycles per
trial, the space, the objectives, the limits and the user's configuration layer (with its file's
``subject:`` and ``faults:``). A trial's configuration is the one ``brhl run --config LAYER``
would run (:func:`trial_config`, through ``brhl run``'s own
:func:`~brhl_ros.cli.run_config.build_run`); :func:`run_trial` runs it in
:func:`~brhl_ros.loop.biped_replica.run_biped_loop` or :func:`~brhl_ros.loop.replica.run_loop`
(bit-identical to the node graph) and reads the metrics from the analysis ``brhl report`` runs,
after every stride for the pruner and at the end.
"""

from __future__ import annotations

import json
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

from ..config import write_params_file
from ..errors import BrhlError
from ..rigs import Rig
from .metrics import Limit, check_metric, limits_for, metrics_of, read_metrics
from .space import HANGING_TARGET, Space, parse_space

#: ``report(stride, value, metrics)``: a trial's first objective and every metric over the
#: strides so far (it may raise to stop the trial).
Report = Callable[[int, float, Mapping[str, "float | None"]], None]


@dataclass(frozen=True)
class TuneSetup:
    """What a study's trials share (see the module docstring); SI and the metrics' units."""

    target: str
    cycles: int
    space: Space
    objectives: tuple[str, ...]
    limits: tuple[Limit, ...]
    layers: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    #: the user's file's ``subject:`` and ``faults:`` (:func:`brhl_ros.config.file_sections`)
    sections: Mapping[str, Any] = field(default_factory=dict)

    @property
    def rig(self) -> Rig:
        """Return the rig the target runs on."""
        return Rig.HANGING if self.target == HANGING_TARGET else Rig.BIPED

    @property
    def scheme(self) -> str | None:
        """Return the prosthesis scheme (None on the hanging rig)."""
        return None if self.target == HANGING_TARGET else self.target

    def to_json(self) -> str:
        """Return the setup as JSON (:meth:`from_json` reads it back)."""
        return json.dumps(
            {
                "target": self.target,
                "cycles": self.cycles,
                "space": self.space.to_dict(),
                "objectives": list(self.objectives),
                "limits": [str(lim) for lim in self.limits],
                "layers": {n: dict(v) for n, v in self.layers.items()},
                "sections": dict(self.sections),
            }
        )

    @classmethod
    def from_json(cls, text: str) -> "TuneSetup":
        """Return the setup :meth:`to_json` wrote (checked again, as a space file is)."""
        doc = json.loads(text)
        target = doc["target"]
        return cls(
            target,
            int(doc["cycles"]),
            parse_space(doc["space"], target, "the study's space"),
            tuple(check_metric(m, target) for m in doc["objectives"]),
            limits_for(target, list(doc["limits"]), defaults=False),
            doc["layers"],
            doc.get("sections", {}),
        )


def trial_layer(setup: TuneSetup, values: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Return a trial's configuration layer: the user's, the space's fixed values, its values.

    Each over the one before; ``values`` by full parameter name.
    """
    out = {node: dict(v) for node, v in setup.layers.items()}
    for node, v in setup.space.layer(values).items():
        out.setdefault(node, {}).update(v)
    if setup.rig is Rig.BIPED:
        out.setdefault("plant", {})["rig"] = Rig.BIPED.value
    return out


def trial_config(
    setup: TuneSetup,
    layer: Mapping[str, Mapping[str, Any]],
    files_dir: Path | None = None,
) -> dict[str, dict[str, Any]]:
    """Return the configuration ``brhl run --rig R --ibl S --cycles C --config LAYER`` runs.

    ``files_dir``: where the files a subject other than the default needs (its URDF) are
    written and named in the configuration, as ``brhl run`` writes them into its output
    (:func:`brhl_ros.cli.run_cmd.write_personal`); None (a check only) writes nothing.

    Raises
    ------
    ConfigError
        If the layer breaks a parameter's range or a rule between parameters (naming them).
    """
    from ..cli.run_config import RunOptions, build_run

    with tempfile.TemporaryDirectory(prefix="brhl-trial-") as tmp:
        path = write_params_file(layer, Path(tmp) / "layer.yaml", setup.sections)
        options = RunOptions(
            config=path,
            cycles=setup.cycles,
            rig=setup.rig.value,
            ibl=setup.scheme or "passive",
        )
        plan = build_run(options)
    if files_dir is not None:
        from ..cli.run_cmd import write_personal

        write_personal(plan.personal, plan.config, files_dir, options)
    return plan.config


@dataclass
class TrialResult:
    """A trial's metrics (None where the run gave no number), the strides it ran, its collapse."""

    metrics: dict[str, float | None]
    strides: int
    collapse: str | None = None

    def objectives(self, setup: TuneSetup) -> list[float] | None:
        """Return the objectives' values, or None if one is missing."""
        values = [self.metrics.get(name) for name in setup.objectives]
        if any(v is None for v in values):
            return None
        return [float(v) for v in values if v is not None]

    def constraints(self, setup: TuneSetup) -> list[float]:
        """Return the limits' constraint values (<= 0: kept)."""
        return [lim.violation(self.metrics) for lim in setup.limits]


def summary_of(target: str, trace: Any, config: Mapping[str, Any]) -> dict[str, Any]:
    """Return the summary ``brhl report`` computes, of a one-process run's trace.

    Raises
    ------
    BrhlError
        If the run is too short for the analysis (no whole stride of the artificial foot).
    """
    if target == HANGING_TARGET:
        from ..analysis.hanging_summary import compute_hanging_summary

        return compute_hanging_summary(trace.run_data(), config)
    from ..analysis.walking_summary import analyse_walking_run
    from ..analysis.walking_trace import walking_run_from_trace

    summary = analyse_walking_run(walking_run_from_trace(trace), config).summary
    summary["collapsed"] = 0 if trace.collapse is None else 1
    summary["clamped_commands"] = int(trace.clamped_commands)
    return summary


def recorded_metrics(target: str, summary: Mapping[str, Any]) -> dict[str, float | None]:
    """Return the metrics of a recorded run's summary.json (a ``brhl run`` that finished).

    The run finished, so it did not collapse; its clamped commands are the summary's ``ibl``'s.
    """
    s = dict(summary)
    if target != HANGING_TARGET:
        s["collapsed"] = 0
        s["clamped_commands"] = (summary.get("ibl") or {}).get("clamped_commands")
    return read_metrics(target, s)


def trial_metrics(target: str, trace: Any, config: Mapping[str, Any]) -> dict[str, float | None]:
    """Return the metrics of a trace (every one None if the analysis cannot read the run)."""
    try:
        summary = summary_of(target, trace, config)
    except BrhlError:
        summary = {}
        if target != HANGING_TARGET:
            summary["collapsed"] = 0 if trace.collapse is None else 1
            summary["clamped_commands"] = int(trace.clamped_commands)
    return read_metrics(target, summary)


def run_trial(
    setup: TuneSetup, values: Mapping[str, Any], report: Report | None = None
) -> TrialResult:
    """Run one trial of ``values`` (by full parameter name) and return its metrics.

    ``report`` is called after every stride with the first objective and every metric over the
    strides so far, from the stride on which the analysis gives the objective; an exception it
    raises ends the trial and propagates (a pruner's stop).

    Raises
    ------
    ConfigError
        If the trial's configuration is refused (naming the parameter and the rule).
    """
    with tempfile.TemporaryDirectory(prefix="brhl-trial-") as tmp:
        config = trial_config(setup, trial_layer(setup, values), Path(tmp))
        return _run_trial(setup, config, report)


def _run_trial(setup: TuneSetup, config: dict, report: Report | None) -> TrialResult:
    """Run a trial's configuration (its files in place) and return its metrics."""
    target = setup.target
    first = setup.objectives[0]
    strides = 0

    def on_stride(k: int, trace: Any) -> None:
        nonlocal strides
        strides = k
        if report is None or k < 2:
            return
        metrics = trial_metrics(target, trace, config)
        value = metrics.get(first)
        if value is not None and math.isfinite(value):
            report(k, value, metrics)

    if target == HANGING_TARGET:
        from ..loop.replica import run_loop

        trace = run_loop(config, setup.cycles, on_stride)
        collapse = None
    else:
        from ..loop.biped_replica import run_biped_loop

        trace = run_biped_loop(config, setup.cycles, setup.scheme, on_stride)
        collapse = trace.collapse
    return TrialResult(trial_metrics(target, trace, config), strides, collapse)


def known_metrics(target: str) -> str:
    """Return the target's metrics as ``name [unit]: meaning`` lines (``brhl tune --list``)."""
    return "\n".join(
        f"  {m.name} [{m.unit or '-'}]: {m.description}" for m in metrics_of(target).values()
    )
