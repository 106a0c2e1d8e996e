"""``brhl run``'s configuration: the default experiment, a ``--config`` layer, the options.

:func:`build_config` reads share/brhl_ros/config/brhl.yaml, lays ``--config`` over it (that file
need only hold what it changes), applies the options (cycles, cadence, mode, valves, feedforward,
GUI, ``--set``), the subject (``subject:`` in a file, ``--subject``) and the subject's gait
(``--gait``, :func:`personalisation`), sets what a supervised run needs (the plant waits for
``/brhl/start``, stays until the recorder has stopped, a lockstep deadline no longer than the
stall timeout), and checks every node's parameters with the same rules as a file, before
anything starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..config import NODE_MODULES, check_node_params, load_layers
from ..errors import ConfigError
from ..models.gait import CADENCE_MAX, CADENCE_MIN, cycle_time_s
from ..params import plant as plant_params
from ..params.schema import with_defaults
from ..resources import share_file
from ..rigs import Rig
from .graph import HANGING, LoopGraph, biped_graph

#: The prosthesis schemes ``--ibl`` takes (the walking rig only): the mechanical knee, the
#: package's three controllers, or a controller the user starts.
IBL_CHOICES = ("passive", "echo", "impedance", "damper", "external")


@dataclass
class RunOptions:
    """What ``brhl run`` was asked to do."""

    config: Path | None = None
    cycles: int = 10
    cadence: float | None = None
    mode: str | None = None
    valves: str | None = None
    feedforward: bool | None = None
    out: Path | None = None
    gui: bool = False
    domain_id: int | None = None
    network: bool = False
    stall_timeout_s: float = 0.8
    match_timeout_s: float = 30.0
    progress: bool | None = None
    rig: str = Rig.HANGING.value
    ibl: str = "passive"
    belt_speed_m_s: float | None = None
    #: the bionic knee's actuator for ``--ibl external`` (the package's schemes imply theirs)
    knee_actuator: str = "motor"
    #: how long the run waits for an external prosthesis controller to appear (s)
    external_timeout_s: float = 120.0
    #: SCHED_FIFO priority of the loop's nodes in realtime mode (0: normal scheduling).
    rt_priority: int = 20
    extra: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: a subject file (YAML, ``subject:`` section), laid over the configuration's ``subject:``
    subject: Path | None = None
    #: the subject's gait file (.mot/.sto, .c3d, .csv) the artificial leg tracks, not Winter's
    gait: Path | None = None
    gait_side: str = "right"
    #: an OpenSim ground-reaction .mot (or its external-loads .xml) of the gait file's trial
    gait_grf: Path | None = None
    knee_sign: str = "auto"
    #: fault specs (``--fault``, repeatable), after the configuration's ``faults:``
    faults: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Personal:
    """Who a run's rig is sized to and whose cycle it plays (:func:`personalisation`).

    Attributes
    ----------
    subject
        The subject (the default one when neither a file nor ``--subject`` names one).
    cycle
        The subject's cycle from ``--gait``, or None (Winter's).
    """

    subject: Any
    cycle: Any = None

    @property
    def default(self) -> bool:
        """Whether the run is today's rig on Winter's gait."""
        from ..models.subject import is_default_subject

        return is_default_subject(self.subject) and self.cycle is None


@dataclass(frozen=True)
class RunPlan:
    """What :func:`build_run` gives: the checked configuration, its source, the subject's part."""

    config: dict[str, dict[str, Any]]
    source: str
    personal: Personal


def parse_set(values: list[str]) -> dict[str, dict[str, Any]]:
    """``["node.param:=value", ...]`` -> ``{node: {param: value}}`` (values parsed as YAML).

    Raises
    ------
    ConfigError
        For an item that is not ``node.parameter:=value``, names an unknown node or has a value
        that is not YAML.
    """
    extra: dict[str, dict[str, Any]] = {}
    for item in values:
        key, sep, raw = item.partition(":=")
        node, dot, name = key.partition(".")
        if not sep or not dot or not name:
            raise ConfigError(f"--set {item!r} must look like node.parameter:=value")
        if node not in NODE_MODULES:
            raise ConfigError(f"--set: unknown node {node!r} (known: {', '.join(NODE_MODULES)})")
        try:
            value = yaml.safe_load(raw)
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            raise ConfigError(f"--set {item!r}: the value is not YAML ({problem})") from None
        extra.setdefault(node, {})[name] = value
    return extra


def run_graph(options: RunOptions) -> LoopGraph:
    """Return the graph of nodes a run starts: the hanging rig's, or the walking rig's.

    Raises
    ------
    ConfigError
        For an unknown rig or scheme, or a scheme on the hanging rig.
    """
    rig = Rig.parse(options.rig, "--rig", ConfigError)
    if options.ibl not in IBL_CHOICES:
        raise ConfigError(f"--ibl ({options.ibl!r}) must be one of {', '.join(IBL_CHOICES)}")
    if rig is Rig.HANGING:
        if options.ibl != "passive" or options.belt_speed_m_s is not None:
            raise ConfigError(
                "--ibl and --belt-speed need the walking rig (--rig biped): the hanging rig has "
                "no bionic leg and no treadmill"
            )
        return HANGING
    return biped_graph(options.ibl)


def personalisation(options: RunOptions, layers: tuple[Path, ...], rig: Rig) -> Personal:
    """Return the run's subject and the subject's cycle, every file read and checked.

    The subject: ``--subject FILE``, else the last configuration layer's ``subject:`` section,
    else the default subject. The cycle: ``--gait FILE`` read as ``brhl gait`` reads it (events,
    strides, cadence; :func:`brhl_ros.gaitfile.load.load_cycle`) with the subject's leg.

    Raises
    ------
    ConfigError
        A bad subject (one line naming the file and key), or a subject on the walking rig, which
        takes none yet (:data:`brhl_ros.params.subject.WALKING_RIG_NOT_YET`; it takes a gait).
    GaitFileError
        A bad gait file (one line naming the file and what is wrong).
    """
    from ..config import load_subject_section
    from ..models.subject import DEFAULT_SUBJECT, is_default_subject, load_subject
    from ..params.subject import WALKING_RIG_NOT_YET

    if options.subject is not None:
        subject = load_subject(options.subject)
        where = f"--subject {options.subject}"
    else:
        subject = load_subject_section(*layers) or DEFAULT_SUBJECT
        where = "subject:"
    if rig is Rig.BIPED:
        if not is_default_subject(subject):
            raise ConfigError(f"{where} (a subject other than the default) {WALKING_RIG_NOT_YET}")
    if options.gait is None:
        return Personal(subject)
    from ..gaitfile.load import GaitSource, load_cycle
    from ..models.subject import leg_for_subject

    source = GaitSource(
        Path(options.gait), options.gait_side, options.gait_grf, options.knee_sign,
        options.cadence,
    )
    return Personal(subject, load_cycle(source, leg_for_subject(subject)))


def build_config(
    options: RunOptions, graph: LoopGraph | None = None
) -> tuple[dict[str, dict[str, Any]], str]:
    """Return the validated configuration with the command line's choices applied, and its source.

    Raises
    ------
    ConfigError
        Naming the file or option, the key, the value and what is allowed.
    """
    plan = build_run(options, graph)
    return plan.config, plan.source


def build_run(options: RunOptions, graph: LoopGraph | None = None) -> RunPlan:
    """Return the validated configuration, its source and the run's subject and gait.

    A subject other than the default is set in the plant's ``subject.*`` parameters, a gait
    file's cadence in every cadence (unless ``--cadence`` gives one); the files the run writes
    for them (the subject's URDF, the cycle's table) are named by ``run_experiment``.

    Raises
    ------
    ConfigError
        Naming the file or option, the key, the value and what is allowed.
    GaitFileError
        A bad ``--gait`` file.
    """
    base = share_file("config", "brhl.yaml")
    layers = (base, options.config) if options.config else (base,)
    loaded = load_layers(*layers)
    if graph is None:
        rig = loaded.get("plant", {}).get("rig", Rig.HANGING)
        if options.rig == Rig.HANGING and rig == Rig.BIPED:  # a configuration file chose the rig
            options.rig = Rig.BIPED.value
        graph = run_graph(options)
    config = {node: dict(loaded.get(node, {})) for node in graph.nodes}
    source = " + ".join(map(str, layers))
    if options.cycles < 1:
        raise ConfigError(f"--cycles ({options.cycles}) must be >= 1")
    personal = personalisation(options, layers, graph.rig)
    plant = with_defaults(plant_params.PARAMS, config["plant"])
    if options.cadence is not None:
        cadence = options.cadence
    elif personal.cycle is not None:
        cadence = round(personal.cycle.cadence_steps_per_min, 6)
    else:
        cadence = config["gait_reference"].get(
            "cadence_steps_per_min", plant["cadence_steps_per_min"]
        )
    if not CADENCE_MIN <= cadence <= CADENCE_MAX:
        raise ConfigError(
            f"--cadence ({cadence}) must be in [{CADENCE_MIN:g}, {CADENCE_MAX:g}] steps/min"
        )
    config["gait_reference"]["cadence_steps_per_min"] = float(cadence)
    period_s = float(plant["period_s"])
    # whole control periods covering the whole gait cycles asked for
    periods = math.ceil(options.cycles * cycle_time_s(cadence) / period_s - 1e-9)
    config["plant"]["duration_s"] = round(periods * period_s, 9)
    config["plant"]["autostart"] = False
    config["plant"]["exit_when_done"] = False  # stopped after the recorder (the supervisor)
    config["plant"]["cadence_steps_per_min"] = float(cadence)
    if options.mode is not None:
        config["plant"]["mode"] = options.mode
    if options.valves is not None:
        config["pam_driver"]["valves"] = options.valves
    if options.feedforward is not None:
        config["pid_controller"]["feedforward"] = options.feedforward
    if options.gui:
        config["plant"]["gui"] = True
    # a silent node ends the run within the stall timeout, whichever side notices first
    config["plant"]["command_timeout_s"] = min(
        float(plant["command_timeout_s"]), options.stall_timeout_s
    )
    # ... after the first cycle, which waits for discovery as long as the graph may take to match
    config["plant"]["start_timeout_s"] = options.match_timeout_s
    config["recorder"]["use_sim_time"] = True
    if graph.rig is Rig.BIPED:
        _walking(config, options, graph)
    from ..models.subject import is_default_subject

    if not is_default_subject(personal.subject):
        from ..params.subject import subject_params

        if config["plant"].get("urdf_path"):
            raise ConfigError(
                f"plant.urdf_path ({config['plant']['urdf_path']!r}) must be empty with a "
                "subject: the run writes the subject's URDF"
            )
        config["plant"].update(subject_params(personal.subject))
        _scale_gains(config["pid_controller"], personal.subject)
    _faults(config, options, layers, graph)
    for node, values in options.extra.items():
        config.setdefault(node, {}).update(values)
    if graph.rig is Rig.BIPED:  # after --set: the reference planned for the rig that runs
        from ..params.ibl_controller import REFERENCE_NODES
        from ..params.plant import reference_plan

        plan = reference_plan(with_defaults(plant_params.PARAMS, config["plant"]))
        for node in REFERENCE_NODES:
            config[node].update(plan)
    for node in config:  # what the command line changed, checked with the same rules as a file
        check_node_params(node, config[node], "command line")
    return RunPlan(config, source, personal)


def _faults(config, options: RunOptions, layers, graph: LoopGraph) -> None:
    """Check the run's faults (the files' ``faults:``, then ``--fault``) and give them the nodes.

    Gait-event starts are placed on the run's cadence; the plant and the package's prosthesis
    controller get every fault with its start in seconds (``Fault.canonical``), the controller
    acting on the sensor faults.

    Raises
    ------
    ConfigError
        A bad spec, a window outside the run, faults on the hanging rig, a command fault with the
        passive knee, a sensor fault without the package's controller, or a node freeze in
        lockstep or of a node the run does not start (one line). Trips,
        pushes and belt steps act on any knee.
    """
    from ..config import load_faults_section
    from ..loop.faults import SENSOR_FAULT_KINDS, check_faults

    specs = load_faults_section(*layers) + list(options.faults)
    if not specs:
        return
    if graph.rig is not Rig.BIPED:
        raise ConfigError(f"fault {specs[0]!r}: faults are for the walking rig (--rig biped)")
    cycle_s = cycle_time_s(float(config["plant"]["cadence_steps_per_min"]))
    faults = check_faults(specs, float(config["plant"]["duration_s"]), cycle_s)
    commands = [f for f in faults if f.kind.startswith("command_") and f.target == "knee"]
    if commands and config.get("ibl_controller") is None and options.ibl == "passive":
        raise ConfigError(f"fault {commands[0].spec!r}: the passive knee takes no command "
                          "(--ibl echo, impedance, damper or external)")
    sensed = [f for f in faults if f.kind in SENSOR_FAULT_KINDS]
    if sensed and "ibl_controller" not in config:
        raise ConfigError(f"fault {sensed[0].spec!r}: sensor faults act on what the package's "
                          "prosthesis controller reads (--ibl echo, impedance or damper); a "
                          "controller of your own can apply brhl_ros.models.sensor_faults itself")
    mode = options.extra.get("plant", {}).get("mode", config["plant"].get("mode", "lockstep"))
    for f in (f for f in faults if f.kind == "node_freeze"):
        if mode != "realtime":
            raise ConfigError(f"fault {f.spec!r}: a node freeze needs --mode realtime (in "
                              "lockstep the plant waits for a frozen node: command_delay is "
                              "its lockstep form)")
        if f.target not in graph.nodes:
            nodes = ", ".join(n for n in graph.nodes if n != "recorder")
            raise ConfigError(f"fault {f.spec!r}: this run has no {f.target} node "
                              f"(its nodes: {nodes})")
    canonical = [f.canonical for f in faults]
    config["plant"]["faults"] = canonical
    config["pam_driver"]["faults"] = list(canonical)
    if "ibl_controller" in config:
        config["ibl_controller"]["faults"] = list(canonical)


def _scale_gains(pid: dict[str, Any], subject) -> None:
    """Scale the configuration's proportional gains by the subject's inertia (before ``--set``).

    ``Kp`` of the hip and the knee times :func:`brhl_ros.models.subject.gain_scales`: the
    reference leg's closed-loop poles on the subject's leg.
    """
    from ..models.subject import gain_scales
    from ..params import pid_controller as pid_params
    from ..params.schema import with_defaults

    values = with_defaults(pid_params.PARAMS, pid)
    for joint, scale in zip(("hip", "knee"), gain_scales(subject)):
        pid[f"{joint}.kp"] = round(float(values[f"{joint}.kp"]) * scale, 6)


def _walking(config: dict[str, dict[str, Any]], options: RunOptions, graph: LoopGraph) -> None:
    """Set what the walking rig's run needs in every node's section."""
    from .. import topics as T
    from ..params.ibl_controller import REFERENCE_NODES, SCHEME_ACTUATOR, scheme_knee_model
    from ..sim.biped_geometry import slider_mass_kg
    from ..units import G0_M_S2

    for node in ("plant", "gait_reference", "pid_controller", "pam_driver"):
        config[node]["rig"] = Rig.BIPED.value
    plant = config["plant"]
    if options.belt_speed_m_s is not None:
        plant["biped.belt_speed_m_s"] = float(options.belt_speed_m_s)
    scheme = graph.scheme
    model = scheme_knee_model(None if scheme == "passive" else scheme, config)
    for node in REFERENCE_NODES:  # one walking reference, at one cadence, in every node
        config[node]["bionic_knee_model"] = model
        config[node]["cadence_steps_per_min"] = config["gait_reference"]["cadence_steps_per_min"]
    if scheme == "external":
        plant["biped.knee_actuator"] = options.knee_actuator
    else:
        plant["biped.knee_actuator"] = SCHEME_ACTUATOR.get(scheme, "passive")
    if "ibl_controller" in config:
        urdf = plant.get("biped.urdf_path") or str(share_file("urdf", "brhl_biped.urdf"))
        bws = float(plant.get("biped.bws_fraction", 0.0))
        ibl = config["ibl_controller"]
        ibl["scheme"] = scheme
        # the load thresholds' unit: the weight the legs carry (a prosthesis is set up for its
        # user's weight); from the rig's URDF, as the plant's own weight is
        ibl.setdefault("body_weight_n", round(slider_mass_kg(urdf) * G0_M_S2 * (1.0 - bws), 6))
    config["recorder"]["topics"] = sorted(
        set(graph.recorded_topics()) | {T.START, T.PLANT_STATUS, T.CLOCK}
    )
