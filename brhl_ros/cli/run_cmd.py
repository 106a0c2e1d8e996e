"""``brhl run``: from a configuration to a recorded, plotted, summarised experiment.

Starts the loop's nodes as separate processes (the executables ``ros2 run brhl_ros <exe>`` starts)
on a ROS domain of the run's own with localhost-only discovery, waits until every publisher and
subscriber of the loop has matched, starts the first cycle, supervises
(:class:`brhl_ros.cli.supervisor.Supervisor`), and writes the results directory::

    runs/<timestamp>/
        bag/            rosbag2 MCAP bag of every loop topic
        config.yaml     the parameter file every node was started with (the configuration as run)
        subject/        with a subject or a gait file: the subject's URDF (brhl_leg.urdf) and
                        cycle (gait_cycle.csv, Winter's table's columns) the nodes were given
        logs/<node>.log each node's output
        summary.json    headline numbers (see brhl_ros.analysis.results)
        plots/*.png     tracking, errors, pressures, forces, knee torque, ICR path
"""

from __future__ import annotations

import argparse
import datetime as _dt
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import exit_codes
from ..config import write_params_file
from ..errors import BrhlError, Collapse, ConfigError
from ..gaitfile.trial import KNEE_SIGNS, SIDES
from ..models.gait import cycle_time_s
from ..rigs import RIGS, Rig
from ..units import rad_to_deg
from .run_config import IBL_CHOICES, Personal, RunOptions, build_run, parse_set, run_graph
from .supervisor import Supervisor


@dataclass
class RunResult:
    """Where the results are and how the run went."""

    out_dir: Path
    bag_dir: Path
    sim_time_s: float
    wall_time_s: float
    interrupted: str | None = None
    summary: dict | None = None


def _default_out() -> Path:
    return Path("runs") / _dt.datetime.now().strftime("%Y%m%d-%H%M%S")


class Progress:
    """One status line on a terminal, rewritten at most five times a second."""

    def __init__(self, enabled: bool, total_s: float, cycle_s: float) -> None:
        self.enabled = enabled
        self.total_s = total_s
        self.cycle_s = cycle_s
        self.last = 0.0

    def show(self, sim_s: float, wall_s: float, error_rad: tuple[float, ...]) -> None:
        """Show the cycle, simulated time, real-time factor and newest |error| (deg)."""
        if not self.enabled or time.monotonic() - self.last < 0.2:
            return
        self.last = time.monotonic()
        rtf = sim_s / wall_s if wall_s > 0 else 0.0
        err = ""
        if len(error_rad) >= 2:
            hip, knee = (abs(rad_to_deg(e)) for e in error_rad[:2])
            err = f"  |error| hip {hip:5.2f} deg  knee {knee:5.2f} deg"
        sys.stdout.write(
            f"\r  cycle {sim_s / self.cycle_s:5.2f}/{self.total_s / self.cycle_s:.0f}  "
            f"t {sim_s:6.2f} s  real-time x{rtf:4.2f}{err}   "
        )
        sys.stdout.flush()

    def end(self) -> None:
        """End the status line."""
        if self.enabled:
            sys.stdout.write("\n")
            sys.stdout.flush()


def run_experiment(options: RunOptions) -> RunResult:
    """Run one experiment end to end (see the module docstring).

    Raises
    ------
    BrhlError
        A bad configuration (before anything starts), or a failed run (naming the node; the bag
        so far is kept and named).
    """
    from ..loop.faults import check_faults, node_freezes

    plan = build_run(options)
    config, source = plan.config, plan.source
    graph = run_graph(options)
    out_dir = Path(options.out) if options.out else _default_out()
    if out_dir.exists() and any(out_dir.iterdir()):
        raise ConfigError(f"--out {out_dir}: directory exists and is not empty")
    out_dir.mkdir(parents=True, exist_ok=True)
    if not plan.personal.default:
        write_personal(plan.personal, config, out_dir / "subject", options)
    bag_dir = out_dir / "bag"
    config["recorder"]["bag_dir"] = str(bag_dir.resolve())
    params_file = write_params_file(config, out_dir / "config.yaml")
    plant = config["plant"]
    duration_s = float(plant["duration_s"])
    period_s = float(plant.get("period_s", 0.005))
    realtime = plant.get("mode", "lockstep") == "realtime"
    loop_nodes = [n for n in graph.nodes if n != "recorder"]
    supervisor = Supervisor(
        graph,
        params_file,
        out_dir / "logs",
        end_ns=int(round(duration_s * 1e9)) - int(round(period_s * 0.5e9)),
        lockstep=not realtime,
        domain_id=options.domain_id,
        network=options.network,
        stall_timeout_s=options.stall_timeout_s,
        match_timeout_s=options.match_timeout_s,
        # realtime: the loop's nodes under SCHED_FIFO where permitted (docs/performance.md);
        # lockstep is CPU-bound and would starve the recorder under it
        sched_priority={n: options.rt_priority for n in loop_nodes}
        if realtime and options.rt_priority
        else None,
        external_timeout_s=options.external_timeout_s,
        freezes=node_freezes(check_faults(plant.get("faults", []), duration_s)),
    )
    cycle_s = cycle_time_s(float(config["gait_reference"]["cadence_steps_per_min"]))
    enabled = sys.stdout.isatty() if options.progress is None else options.progress
    progress = Progress(enabled, duration_s, cycle_s)
    try:
        outcome = supervisor.run(progress.show)
    finally:
        progress.end()
    result = RunResult(
        out_dir, bag_dir, outcome.sim_time_s, outcome.wall_time_s, outcome.interrupted
    )
    if outcome.failure is not None:
        error = Collapse if outcome.collapsed else BrhlError
        raise error(f"{outcome.failure} (bag so far in {bag_dir})")
    if outcome.interrupted and outcome.sim_time_s <= 0.0:
        return result  # nothing ran: the (empty) bag is kept, there is nothing to summarise
    from ..analysis.results import write_results

    extra_loop: dict[str, Any] = {"cpu_s_per_node": outcome.cpu_s_per_node}
    if plant.get("mode") == "realtime":
        status = outcome.plant_status
        extra_loop["late_commands"] = int(status["late_commands"]) if status else None
        if outcome.node_freezes:
            extra_loop["node_freezes"] = outcome.node_freezes
    status = outcome.plant_status
    if status and plant.get("mode", "lockstep") == "lockstep":
        extra_loop["plant_cycles"] = int(status["cycles"])
    incomplete: list[str] = []
    result.summary = write_results(
        out_dir,
        config=config,
        config_source=source,
        wall_time_s=outcome.wall_time_s,
        extra_loop=extra_loop,
        plots=True,
        amend=lambda summary: incomplete.extend(_note_incomplete_topics(summary, config)),
    ).summary
    for line in incomplete:
        print(f"brhl run: warning: {line}", file=sys.stderr)
    return result


def write_personal(
    personal: Personal, config: dict, directory: Path, options: RunOptions
) -> None:
    """Write the subject's URDF and cycle into ``directory`` and name them in ``config``.

    The URDF (``brhl_leg.urdf``, :func:`brhl_ros.sim.leg_geometry.subject_geometry`) when the
    subject is not the default, as ``plant.urdf_path``; the cycle (``gait_cycle.csv``,
    :func:`brhl_ros.gaitfile.cycle.write_cycle_table`) when a gait file was given, as the
    ``gait_table_path`` of the plant, the gait reference and the PID controller (the three build
    the walking reference).
    """
    from ..models.subject import is_default_subject

    directory.mkdir(parents=True, exist_ok=True)
    if not is_default_subject(personal.subject):
        from ..sim.leg_geometry import subject_geometry
        from ..sim.urdf_gen import generate_urdf

        urdf = directory / "brhl_leg.urdf"
        urdf.write_text(generate_urdf(subject_geometry(personal.subject)))
        config["plant"]["urdf_path"] = str(urdf.resolve())
    cycle = personal.cycle
    if cycle is not None:
        from ..gaitfile.cycle import write_cycle_table

        table = directory / "gait_cycle.csv"
        events = cycle.events.source if cycle.events is not None else "one cycle"
        write_cycle_table(
            cycle,
            table,
            f"the {options.gait_side} leg's mean cycle of {options.gait} "
            f"({len(cycle.stride_s)} strides, events from {events}), "
            f"{cycle.cadence_steps_per_min:.3f} steps/min",
        )
        for node in ("plant", "gait_reference", "pid_controller"):  # every node that builds
            config[node]["gait_table_path"] = str(table.resolve())  # the walking reference


def _note_incomplete_topics(summary: dict, config: dict) -> list[str]:
    """Add a note to the summary for each topic the bag holds incompletely; return the notes."""
    from ..analysis.completeness import incomplete_topics

    loop = summary.get("loop") or {}
    cycles = loop.get("plant_cycles")
    if cycles is None:
        return []
    recorded = list((config.get("recorder") or {}).get("topics") or [])
    short = incomplete_topics(summary.get("message_counts") or {}, int(cycles), recorded)
    if not short:
        return []
    lines = [
        f"recorder: the bag holds {n} {topic} messages of the plant's {cycles} cycles (the rest "
        "did not reach the recorder; numbers from this topic cover part of the run)"
        for topic, n in short.items()
    ]
    summary.setdefault("notes", []).extend(lines)
    loop["incomplete_topics"] = short
    return lines


def _cmd_run(args: argparse.Namespace) -> int:
    options = RunOptions(
        config=args.config,
        cycles=args.cycles,
        cadence=args.cadence,
        mode=args.mode,
        valves=args.valves,
        feedforward=None if args.feedforward is None else args.feedforward == "on",
        out=args.out,
        gui=args.gui,
        domain_id=args.domain_id,
        network=args.network,
        rt_priority=args.rt_priority,
        rig=args.rig,
        ibl=args.ibl,
        belt_speed_m_s=args.belt_speed,
        knee_actuator=args.knee_actuator,
        external_timeout_s=args.external_timeout,
        extra=parse_set(args.set),
        subject=args.subject,
        gait=args.gait,
        gait_side=args.gait_side,
        gait_grf=args.gait_grf,
        knee_sign=args.knee_sign,
        faults=list(args.fault or []),
    )
    result = run_experiment(options)
    s = result.summary or {}
    if result.interrupted:
        print(
            f"brhl run: interrupted ({result.interrupted}) at t = {result.sim_time_s:.2f} s; "
            "the bag is kept",
            file=sys.stderr,
        )
    print(f"results: {result.out_dir}")
    print(f"  bag: {result.bag_dir}")
    print(f"  plots: {result.out_dir / 'plots'}")
    tracking = s.get("tracking", {})
    for joint in ("hip", "knee", "artificial_hip", "artificial_knee", "bionic_hip"):
        j = tracking.get(joint)
        if j:
            print(
                f"  {joint:4s} tracking error: RMS {j['rms_deg']:.3f} deg, "
                f"max {j['max_deg']:.3f} deg "
                f"(over {tracking.get('cycles_evaluated', '?')} cycles after the first)"
            )
    loop = s.get("loop", {})
    if loop:
        print(
            f"  {loop.get('cycles', 0)} control cycles, {result.sim_time_s:.2f} s simulated in "
            f"{result.wall_time_s:.2f} s (real-time factor {loop.get('real_time_factor', 0):.2f})"
        )
    if loop.get("late_commands") is not None:
        print(
            f"  realtime: {loop['late_commands']} late commands (the previous one stayed in force)"
        )
    for f in loop.get("node_freezes", []):
        if f["stopped_at_s"] is None:
            print(f"  node freeze: {f['node']} never stopped (the run ended first)")
            continue
        print(
            f"  node freeze: {f['node']} stopped at t = {f['stopped_at_s']:.3f} s "
            f"(planned {f['planned_start_s']:.3f} s), continued at t = "
            f"{f['continued_at_s']:.3f} s after {f['frozen_wall_s'] * 1e3:.0f} ms of wall time"
        )
    return exit_codes.INTERRUPTED if result.interrupted else exit_codes.OK


def register(sub) -> None:
    """Add ``brhl run``."""
    p = sub.add_parser(
        "run",
        help="run an experiment: start the loop, record, plot, summarise",
        description="Run an experiment: start the loop's nodes, record every topic, then plot "
        "and summarise.",
    )
    p.add_argument(
        "--config",
        type=Path,
        help="parameter file laid over the default experiment "
        "(share/brhl_ros/config/brhl.yaml); e.g. config/ideal_valves_pid.yaml",
    )
    p.add_argument("--cycles", type=int, default=10, help="gait cycles to run (default 10)")
    p.add_argument(
        "--rig",
        choices=RIGS,
        default=Rig.HANGING.value,
        help="hanging: the artificial leg on a fixed hip (the default experiment); biped: both "
        "legs walking on the treadmill rig",
    )
    p.add_argument(
        "--ibl",
        choices=IBL_CHOICES,
        default="passive",
        help="biped: the bionic knee's controller: passive (mechanical knee), echo, impedance, "
        "damper, or external (a controller you start yourself)",
    )
    p.add_argument(
        "--belt-speed", type=float, metavar="M_S",
        help="biped: the treadmill's speed (m/s; default: the walking reference's design speed "
        "at the cadence, at which the stance feet do not slip)",
    )
    p.add_argument(
        "--knee-actuator",
        choices=("motor", "mr_damper"),
        default="motor",
        help="biped with --ibl external: the actuator your controller commands (default motor)",
    )
    p.add_argument(
        "--external-timeout",
        type=float,
        default=120.0,
        metavar="S",
        help="biped with --ibl external: how long to wait for your controller (default 120 s)",
    )
    p.add_argument(
        "--cadence",
        type=float,
        help="steps per minute, 95-125 (default: the gait file's, else the configuration's)",
    )
    p.add_argument(
        "--subject",
        type=Path,
        metavar="FILE.yaml",
        help="hanging rig: the subject the leg is sized to (YAML with a subject: section; "
        "default the configuration's subject:, else the source's 1.76 m, 75 kg person)",
    )
    p.add_argument(
        "--gait",
        type=Path,
        metavar="FILE",
        help="hanging rig: the subject's gait file (.mot/.sto, .c3d, .csv) the artificial leg "
        "tracks, at the subject's cadence, instead of Winter's (brhl gait FILE shows it)",
    )
    p.add_argument(
        "--gait-side", choices=SIDES, default="right",
        help="with --gait: the leg whose cycle is played (default right)",
    )
    p.add_argument(
        "--gait-grf", type=Path, metavar="FILE",
        help="with --gait: the trial's OpenSim ground-reaction .mot or external-loads .xml",
    )
    p.add_argument(
        "--knee-sign", choices=KNEE_SIGNS, default="auto",
        help="with --gait: the file's knee sign (default: decided from the data)",
    )
    p.add_argument(
        "--mode", choices=("lockstep", "realtime"), help="plant stepping (default lockstep)"
    )
    p.add_argument(
        "--valves",
        choices=("ideal", "default"),
        help="valve dynamics: ideal (none) or default (dead time and lag)",
    )
    p.add_argument(
        "--feedforward",
        choices=("on", "off"),
        help="the controller's inverse-dynamics feedforward (default from the configuration)",
    )
    p.add_argument(
        "--fault", action="append", metavar="SPEC",
        help="walking rig: a fault, KIND:TARGET@START_S+DURATION_S (repeatable; also a faults: "
        "list in --config); e.g. command_loss:knee@2.0+0.1",
    )
    p.add_argument("--out", type=Path, help="results directory (default runs/<timestamp>)")
    p.add_argument("--gui", action="store_true", help="show the PyBullet window")
    p.add_argument("--domain-id", type=int, help="ROS domain id (default: a free one)")
    p.add_argument("--network", action="store_true", help="allow DDS discovery beyond localhost")
    p.add_argument(
        "--rt-priority",
        type=int,
        default=20,
        metavar="N",
        help="realtime mode: SCHED_FIFO priority 1-99 of the loop's nodes where permitted "
        "(0: normal scheduling; default 20)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NODE.PARAM:=VALUE",
        help="override one parameter, e.g. pid_controller.knee.kp:=80 (repeatable)",
    )
    p.set_defaults(func=_cmd_run)
