"""A run's results for either rig: the one place that tells a bag's rig and writes summary.json.

A bag holding both feet's forces (:data:`.walking.FOOT_WRENCH`) is a walking run
(:attr:`~brhl_ros.rigs.Rig.BIPED`), any other a hanging-rig run (:func:`rig_of_topics`).
:func:`open_run` finds a run's bag and configuration and tells its rig, :func:`analyse` reads the
bag and computes the rig's summary (:mod:`.hanging_summary`, :mod:`.walking_summary`),
:func:`make_figures` draws the rig's figures, :func:`report_lines` puts the summary as
``brhl report`` prints it, and :func:`write_results` writes summary.json and plots/.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, cast

from ..rigs import Rig
from .hanging_summary import compute_hanging_summary, format_hanging_report
from .plots import make_hanging_plots
from .run_data import RunData, bag_topics, load_run
from .summary_base import keep_wall_clock, summary_json
from .walking import FOOT_WRENCH, WalkingRun, load_walking_run, require_walking
from .walking_gait import GaitAnalysis
from .walking_plots import make_walking_plots
from .walking_summary import analyse_walking_run, format_walking_report

#: The results file of a run directory.
SUMMARY_FILE = "summary.json"


@dataclass(frozen=True)
class RunSource:
    """A run as found: where it is, its bag, the bag's topics, its rig and its configuration."""

    path: Path
    bag: Path
    topics: frozenset[str]
    rig: Rig
    config: Mapping[str, Any] | None


@dataclass
class Analysis:
    """A run's data as read from its bag, its summary and, for a walking run, its gait analysis.

    ``run`` is a :class:`~.run_data.RunData` (hanging) or a :class:`~.walking.WalkingRun`
    (walking).
    """

    source: RunSource
    run: RunData | WalkingRun
    summary: dict[str, Any]
    gait: GaitAnalysis | None = None

    @property
    def rig(self) -> Rig:
        """Return the run's rig."""
        return self.source.rig


def bag_dir_of(path: Path) -> Path:
    """Return a run directory's bag (``DIR/bag``), or ``path`` itself when it is a bag."""
    path = Path(path)
    return path / "bag" if (path / "bag").is_dir() else path


def read_run_config(run_dir: Path) -> dict[str, Any] | None:
    """Return the configuration as run (``config.yaml`` beside the bag) per node, or None.

    Raises
    ------
    ConfigError
        If the file cannot be read or is not a ROS 2 parameter file (naming it).
    """
    path = Path(run_dir) / "config.yaml"
    if not path.is_file():
        return None
    from ..config import parse_params_text
    from ..resources import read_text

    return parse_params_text(read_text(path), str(path))


def rig_of_topics(topics_in_bag: set[str] | frozenset[str]) -> Rig:
    """Return the walking rig when a bag holds both feet's forces, else the hanging rig."""
    return Rig.BIPED if set(FOOT_WRENCH.values()) <= topics_in_bag else Rig.HANGING


def open_run(
    path: Path, config: Mapping[str, Any] | None = None, bag: Path | None = None
) -> RunSource:
    """Return the run at ``path`` (a results directory or a bag) with its rig and configuration.

    Parameters
    ----------
    path
        A results directory of ``brhl run`` or a bag directory.
    config
        The configuration as run; None reads ``path``'s config.yaml, if any.
    bag
        The bag, when the caller has found it; None takes :func:`bag_dir_of`.

    Raises
    ------
    BagError
        If the bag cannot be read, or the configuration says ``plant.rig: biped`` and the bag
        holds no foot forces (naming the bag and the topics it lacks).
    ConfigError
        If the run's config.yaml is not a ROS 2 parameter file.
    """
    path = Path(path)
    bag = bag_dir_of(path) if bag is None else Path(bag)
    topics = frozenset(bag_topics(bag))
    rig = rig_of_topics(topics)
    if config is None:
        config = read_run_config(path)
    configured = ((config or {}).get("plant") or {}).get("rig")
    if configured == Rig.BIPED and rig is not Rig.BIPED:
        require_walking(set(topics), bag)
    return RunSource(path, bag, topics, rig, config)


@dataclass(frozen=True)
class _RigResults:
    """How one rig's run is read, summarised, drawn and reported."""

    load: Callable[[RunSource], Any]
    analyse: Callable[[RunSource, Any, float | None, str | None], Analysis]
    figures: Callable[[Analysis, Path, float | None], list[Path]]
    report: Callable[[Mapping[str, Any]], list[str]]


def _analyse_hanging(
    source: RunSource, run: RunData, wall_time_s: float | None, config_source: str | None
) -> Analysis:
    summary = compute_hanging_summary(run, source.config, wall_time_s, config_source)
    return Analysis(source, run, summary)


def _analyse_walking(
    source: RunSource, run: WalkingRun, wall_time_s: float | None, config_source: str | None
) -> Analysis:
    from .fault_section import faults_section

    res = analyse_walking_run(run, source.config, wall_time_s, config_source)
    section, notes = faults_section(run, source.config)
    if section is not None:
        res.summary["faults"] = section
    res.summary["notes"].extend(notes)
    return Analysis(source, run, res.summary, res.gait)


def _hanging_figures(a: Analysis, plot_dir: Path, gif_duration_s: float | None) -> list[Path]:
    return make_hanging_plots(cast(RunData, a.run), plot_dir, a.summary)


def _walking_figures(a: Analysis, plot_dir: Path, gif_duration_s: float | None) -> list[Path]:
    run, gait = cast(WalkingRun, a.run), cast(GaitAnalysis, a.gait)
    return make_walking_plots(run, gait, plot_dir, a.summary, gif_duration_s=gif_duration_s)


_RIG_RESULTS = {
    Rig.HANGING: _RigResults(
        load=lambda s: load_run(s.bag),
        analyse=_analyse_hanging,
        figures=_hanging_figures,
        report=format_hanging_report,
    ),
    Rig.BIPED: _RigResults(
        load=lambda s: load_walking_run(s.bag, set(s.topics)),
        analyse=_analyse_walking,
        figures=_walking_figures,
        report=format_walking_report,
    ),
}


def load(source: RunSource) -> RunData | WalkingRun:
    """Return the run's bag read into its rig's arrays (RunData or WalkingRun).

    Raises
    ------
    BagError
        If the bag cannot be read or lacks what the rig's data needs (naming the bag).
    """
    return _RIG_RESULTS[source.rig].load(source)


def analyse(
    source: RunSource, wall_time_s: float | None = None, config_source: str | None = None
) -> Analysis:
    """Read the run's bag and compute its rig's summary (no file is written).

    Raises
    ------
    BrhlError
        If the bag cannot be read or the summary cannot be computed (naming the bag or the key).
    """
    rig = _RIG_RESULTS[source.rig]
    return rig.analyse(source, rig.load(source), wall_time_s, config_source)


def make_figures(
    analysis: Analysis, plot_dir: Path, gif_duration_s: float | None = None
) -> list[Path]:
    """Draw every figure of the run's rig its data allows into ``plot_dir``; return the files.

    ``gif_duration_s``: a walking run's walk.gif length (default
    :data:`~.walk_animation.GIF_DURATION_S`); a hanging run has none.
    """
    return _RIG_RESULTS[analysis.rig].figures(analysis, Path(plot_dir), gif_duration_s)


def report_lines(analysis: Analysis) -> list[str]:
    """Return the summary's numbers as ``brhl report`` prints them under ``summary: FILE``."""
    return _RIG_RESULTS[analysis.rig].report(analysis.summary)


def write_results(
    out_dir: Path,
    config: Mapping[str, Any] | None = None,
    config_source: str | None = None,
    wall_time_s: float | None = None,
    plots: bool = True,
    extra_loop: Mapping[str, Any] | None = None,
    amend: Callable[[dict[str, Any]], None] | None = None,
) -> Analysis:
    """Write summary.json (and plots/) of a run directory or bag; return the run's analysis.

    The summary (``loop`` updated with ``extra_loop``; without a wall time, the wall-clock figures
    of an earlier summary.json kept) is written first, so that it is there should a figure fail;
    then the figures are drawn and listed in it (``plots``), ``amend`` changes it (``brhl run``'s
    notes) and it is written again.

    Raises
    ------
    BrhlError
        As :func:`open_run` and :func:`analyse`.
    """
    out_dir = Path(out_dir)
    analysis = analyse(open_run(out_dir, config), wall_time_s, config_source)
    summary = analysis.summary
    summary["loop"].update(extra_loop or {})
    if wall_time_s is None:
        keep_wall_clock(out_dir, summary)
    path = out_dir / SUMMARY_FILE
    path.write_text(summary_json(summary))
    if plots or amend is not None:
        if plots:
            summary["plots"] = [str(p) for p in make_figures(analysis, out_dir / "plots")]
        if amend is not None:
            amend(summary)
        path.write_text(summary_json(summary))
    return analysis
