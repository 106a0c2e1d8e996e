"""The run's faults and the bionic knee's watchdog as diagnostics, without ROS.

A fault is an experiment input (``brhl run --fault SPEC``, a ``faults:`` list in the
configuration): :func:`parse_fault` reads one spec, ``KIND:TARGET@START+DURATION[,KEY=VALUE...]``,
durations in seconds of simulated time::

    command_loss:knee@2.0+0.1                 the knee commands of the stamps in [2.0, 2.1) s
    command_loss:knee@bionic_hs3+0.1          ... from the bionic leg's third heel strike
    command_delay:knee@2.0+0.5,periods=4      the knee gets the command of 4 periods earlier
    sensor_noise:knee_angle@0+10,sigma=1      1 deg (sigma) of noise on the knee angle read
    sensor_bias:pylon_load@artificial_hs2+50%+0.3,offset=-100
    sensor_stuck:knee_rate@3.0+0.2            the knee rate read holds its value at 3.0 s
    sensor_dropout:thigh_angle@3.0+0.05       no thigh reading (NaN) for 50 ms
    trip:bionic_foot@bionic_hs3+80%+0.02      a 0.15 N s backward impulse on the swing foot
    push:pelvis@4.0+0.1,impulse=-10           a 10 N s backward push on the pelvis
    belt_step:belt@6.0+4.0,percent=10         the belt 10 % faster over [6, 10) s
    belt_ramp:belt@6.0+2.0,percent=10         the belt 10 % faster by 8 s, linearly, then on
    valve_stuck:flexor@3.0+0.2                the flexor's pressure held at its 3.0 s value
    valve_leak:both@3.0+1.0,tau=0.5           both muscles leak (time constant 0.5 s)
    valve_supply:both@3.0+1.0,pressure=400    the supply drops to 400 kPa
    node_freeze:ibl_controller@2.0+0.2        the controller's process stopped (SIGSTOP) for
                                              200 ms of wall time (realtime runs only)

``START`` is seconds, or a gait event of the walking reference: ``LEG_hsN`` the N-th heel strike
(N >= 1, counted from t = 0) of the ``artificial`` or ``bionic`` leg, optionally ``+P%`` of the
gait cycle after it. The events are the reference's (the artificial heel strike at phase 0, the
bionic one half a cycle later; the rig starts at phase
:data:`~brhl_ros.sim.walking_reference.START_PHASE`), known before the run starts, so a lockstep
run with faults stays deterministic; :func:`resolve_fault` turns them into seconds given the gait
cycle. The sensor faults' senses, units and default severities are
:mod:`brhl_ros.models.sensor_faults`' (``sigma=`` for noise, ``offset=`` for bias, in deg, deg/s
or N; ``seed=`` for noise).

Each is checked before anything starts (:func:`check_faults`: a known kind, target and option, a
window inside the run), and turned into what a core applies by rule (command-loss windows as
stamp ranges, :func:`command_loss_windows`; sensor faults for the prosthesis controller's core,
:func:`sensor_faults`).

:func:`diagnostic_entries` gives what ``/diagnostics`` carries for a period: the watchdog's
state and every fault window that contains the period, as ``(level, name, message, values)``
with the levels of ``diagnostic_msgs/DiagnosticStatus`` (0 OK, 1 WARN, 2 ERROR).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from typing import Any, Iterable, Sequence

from ..errors import ConfigError
from ..models.valve_faults import VALVE_FAULT_KINDS as VALVE_KINDS, VALVES
from ..models.sensor_faults import (
    DEFAULT_SEVERITY, SENSE_UNITS, SENSES, SENSOR_KINDS, SensorFault,
)

#: The sensor fault kinds (``sensor_`` + :data:`~brhl_ros.models.sensor_faults.SENSOR_KINDS`).
SENSOR_FAULT_KINDS = tuple(f"sensor_{k}" for k in SENSOR_KINDS)
#: The fault kinds and the targets each one takes.
#: The perturbations (the plant's): an impulse on a foot or the pelvis, a change of belt speed.
PERTURBATION_KINDS = ("trip", "push", "belt_step", "belt_ramp")
#: The artificial knee's valve faults (the PAM driver's: :mod:`brhl_ros.models.valve_faults`).
VALVE_FAULT_KINDS = tuple(f"valve_{k}" for k in VALVE_KINDS)
#: The processes a node freeze may stop (``brhl run``'s supervisor sends SIGSTOP, then SIGCONT):
#: the loop's nodes of the package. Not the recorder (the bag: what it missed would be lost, not
#: measured), nor a controller of the user's own (not a process the run started).
FREEZE_TARGETS = ("plant", "pid_controller", "pam_driver", "gait_reference", "ibl_controller")
#: The command slots a command fault may name: the prosthesis's knee command, the hips' torques
#: (both legs', one message), the artificial knee's muscle pressures.
COMMAND_TARGETS = ("knee", "hips", "pam")
FAULT_TARGETS = {"command_loss": COMMAND_TARGETS, "command_delay": COMMAND_TARGETS,
                 **{k: SENSES for k in SENSOR_FAULT_KINDS},
                 "trip": ("bionic_foot", "artificial_foot"), "push": ("pelvis", "trunk"),
                 "belt_step": ("belt",), "belt_ramp": ("belt",),
                 **{k: VALVES for k in VALVE_FAULT_KINDS},
                 "node_freeze": FREEZE_TARGETS}
#: The options each kind takes (``,KEY=VALUE``); ``at`` (every kind) names the gait event a
#: resolved start came from.
FAULT_OPTIONS = {"sensor_noise": ("sigma", "seed"), "sensor_bias": ("offset",),
                 "command_delay": ("periods",), "trip": ("impulse",), "push": ("impulse",),
                 "belt_step": ("percent",), "belt_ramp": ("percent",), "valve_leak": ("tau",),
                 "valve_supply": ("pressure",)}
#: Default severities of the perturbations: a trip's backward impulse on the foot (N s, the
#: faults issue's 0.15), a push's impulse on the pelvis (N s, + forward: 10 N s backward, 0.13
#: m/s on the 75 kg rig), a belt step's change of speed (%, the issue's +10 %).
DEFAULT_IMPULSE_N_S = {"trip": 0.15, "push": -10.0}
DEFAULT_BELT_STEP_PERCENT = 10.0
#: A command delay's default, in control periods: the knee watchdog's default timeout (20 ms).
DEFAULT_DELAY_PERIODS = 4
#: The legs whose heel strikes a start may name, and the reference phase of each one's.
EVENT_PHASE = {"artificial": 0.0, "bionic": 0.5}
#: ``diagnostic_msgs/DiagnosticStatus`` levels.
OK, WARN, ERROR = 0, 1, 2
#: The diagnostics' names (``DiagnosticStatus.name``).
WATCHDOG_NAME = "bionic_knee: watchdog"

_EVENT = re.compile(r"^(artificial|bionic)_hs([0-9]+)(?:\+([0-9.eE+-]+)%)?$")


@dataclass(frozen=True)
class Fault:
    """One fault: its kind, target, window (s of simulated time) and options.

    Attributes
    ----------
    kind, target : str
        One of :data:`FAULT_TARGETS` and one of its targets.
    start_s, duration_s : float
        The window ``[start_s, start_s + duration_s)``; ``start_s`` is NaN until a gait-event
        start is resolved (:func:`resolve_fault`).
    spec : str
        The spec as given.
    options : tuple of (str, float)
        The ``KEY=VALUE`` options (:data:`FAULT_OPTIONS`).
    event : tuple (leg, n, percent) or None
        A gait-event start: the n-th heel strike of ``leg`` plus ``percent`` of the cycle.
    """

    kind: str
    target: str
    start_s: float
    duration_s: float
    spec: str
    options: tuple[tuple[str, float], ...] = ()
    event: tuple[str, int, float] | None = None

    @property
    def end_s(self) -> float:
        """Return the window's end (s)."""
        return self.start_s + self.duration_s

    @property
    def window_ns(self) -> tuple[int, int]:
        """Return the window as stamps ``(start_ns, end_ns)``."""
        return int(round(self.start_s * 1e9)), int(round(self.end_s * 1e9))

    @property
    def name(self) -> str:
        """Return the fault's name on ``/diagnostics``."""
        return f"fault: {self.kind} {self.target}"

    @property
    def event_name(self) -> str:
        """Return the gait-event start as written (``bionic_hs3+50%``), or ``''``."""
        if self.event is None:
            return ""
        leg, n, pct = self.event
        return f"{leg}_hs{n}" + (f"+{pct:g}%" if pct else "")

    def option(self, key: str, default: float) -> float:
        """Return option ``key``'s value, or ``default``."""
        return dict(self.options).get(key, default)

    @property
    def canonical(self) -> str:
        """Return the spec with its start in seconds (and the event it came from as ``at=``).

        Starts are whole nanoseconds (:func:`resolve_fault`), written to 12 digits: the spec
        read back gives the same stamp windows.
        """
        opts = "".join(f",{k}={v:g}" for k, v in self.options)
        at = f",at={self.event_name}" if self.event is not None else ""
        return f"{self.kind}:{self.target}@{self.start_s:.12g}+{self.duration_s:.12g}{opts}{at}"


def _bad(spec: str, what: str) -> ConfigError:
    return ConfigError(f"fault {spec!r}: {what}")


_FORM = "must be KIND:TARGET@START+DURATION_S[,KEY=VALUE] (e.g. command_loss:knee@2.0+0.1)"


def _start(spec: str, text: str) -> tuple[float, tuple[str, int, float] | None]:
    m = _EVENT.match(text)
    if m:
        n = int(m.group(2))
        try:
            pct = float(m.group(3) or 0.0)
        except ValueError:
            raise _bad(spec, f"start ({text!r}): the percent must be a number") from None
        if n < 1:
            raise _bad(spec, f"start ({text!r}): heel strikes count from 1")
        if not 0.0 <= pct < 100.0:
            raise _bad(spec, f"start ({text!r}): the percent ({pct:g}) must be in [0, 100)")
        return math.nan, (m.group(1), n, pct)
    try:
        start_s = float(text)
    except ValueError:
        raise _bad(spec, f"start ({text!r}) must be seconds or a heel strike, LEG_hsN[+P%] "
                         "(LEG artificial or bionic)") from None
    if not (math.isfinite(start_s) and start_s >= 0.0):
        raise _bad(spec, f"start ({start_s:g} s) must be >= 0 s")
    return start_s, None


def _options(spec: str, kind: str, parts: list[str]) -> tuple[tuple[str, float], ...]:
    allowed = FAULT_OPTIONS.get(kind, ())
    out = []
    for part in parts:
        key, eq, value = part.partition("=")
        key = key.strip()
        if key == "at":  # the event a canonical spec's start came from: a label
            continue
        if not eq or key not in allowed:
            raise _bad(spec, f"option ({part!r}) must be KEY=VALUE with KEY one of "
                             f"{', '.join(allowed) or 'none for ' + kind}")
        try:
            v = float(value)
        except ValueError:
            raise _bad(spec, f"option {key} ({value!r}) must be a number") from None
        if not math.isfinite(v) or (key == "sigma" and v < 0.0):
            raise _bad(spec, f"option {key} ({value!r}) must be a finite number"
                             + (" >= 0" if key == "sigma" else ""))
        if key in ("tau", "pressure") and not v > 0.0:
            raise _bad(spec, f"option {key} ({value!r}) must be > 0 "
                             + ("s" if key == "tau" else "kPa"))
        if key == "percent" and not v > -100.0:
            raise _bad(spec, f"option percent ({value!r}) must be > -100 (the belt cannot run "
                             "backwards)")
        if key == "impulse" and kind == "trip" and v < 0.0:
            raise _bad(spec, f"option impulse ({value!r}) must be >= 0 N s (a trip is backward)")
        if key == "periods" and not (v >= 1 and v == int(v)):
            raise _bad(spec, f"option periods ({value!r}) must be a whole number of control "
                             "periods >= 1")
        out.append((key, v))
    return tuple(out)


def parse_fault(spec: str) -> Fault:
    """Return the fault of ``KIND:TARGET@START+DURATION[,KEY=VALUE...]``.

    Raises
    ------
    ConfigError
        One line naming the spec, the bad part and what is allowed.
    """
    text = str(spec).strip()
    main, *opts = text.split(",")
    head, at, window = main.partition("@")
    kind, _, target = head.partition(":")
    if kind not in FAULT_TARGETS:
        raise _bad(spec, f"kind ({kind!r}) must be one of {', '.join(FAULT_TARGETS)}")
    if target not in FAULT_TARGETS[kind]:
        raise _bad(spec, f"target ({target!r}) of {kind} must be one of "
                         f"{', '.join(FAULT_TARGETS[kind])}")
    start, plus, duration = window.rpartition("+")
    if not at or not plus or not start:
        raise _bad(spec, _FORM)
    start_s, event = _start(spec, start)
    try:
        duration_s = float(duration)
    except ValueError:
        raise _bad(spec, f"duration ({duration!r}) must be a number of seconds") from None
    if not (math.isfinite(duration_s) and duration_s > 0.0):
        raise _bad(spec, f"duration ({duration_s:g} s) must be > 0 s")
    return Fault(kind, target, start_s, duration_s, text, _options(spec, kind, opts), event)


def event_time_s(leg: str, n: int, percent: float, cycle_s: float, start_phase: float) -> float:
    """Return the time (s) of the ``n``-th heel strike of ``leg`` plus ``percent`` of the cycle.

    The reference's heel strikes: phase :data:`EVENT_PHASE` of the leg, the rig's t = 0 at phase
    ``start_phase``; ``t = ((phi_leg - start_phase) mod 1 + n - 1 + percent / 100) T``.
    """
    first = (EVENT_PHASE[leg] - start_phase) % 1.0
    return (first + n - 1 + percent / 100.0) * cycle_s


def resolve_fault(fault: Fault, cycle_s: float | None, start_phase: float) -> Fault:
    """Return ``fault`` with a gait-event start turned into seconds (others unchanged).

    Raises
    ------
    ConfigError
        A gait-event start without a gait cycle to place it.
    """
    if fault.event is None:
        return fault
    if cycle_s is None:
        raise _bad(fault.spec, f"a heel-strike start ({fault.event_name}) needs the run's "
                               "cadence: give it to brhl run, or a start in seconds")
    return replace(fault, start_s=round(event_time_s(*fault.event, cycle_s, start_phase), 9))


def check_faults(specs: Iterable[str], run_s: float, cycle_s: float | None = None,
                 start_phase: float | None = None) -> list[Fault]:
    """Return the faults of ``specs``, starts resolved, each window inside the run ``[0, run_s]``.

    ``cycle_s`` and ``start_phase`` place gait-event starts (the walking reference's start phase
    by default).

    Raises
    ------
    ConfigError
        A bad spec, or a window that ends after the run (one line naming it).
    """
    if start_phase is None:
        from ..sim.walking_reference import START_PHASE as start_phase
    faults = [resolve_fault(parse_fault(s), cycle_s, start_phase) for s in specs]
    for f in faults:
        if f.end_s > run_s + 1e-9:
            raise _bad(f.spec, f"window [{f.start_s:g}, {f.end_s:g}] s must end within the "
                               f"run (0 .. {run_s:g} s)")
    return faults


def sensor_faults(faults: Sequence[Fault]) -> tuple[SensorFault, ...]:
    """Return the sensor faults of ``faults`` for the prosthesis's core, severities in SI.

    The severity is the spec's ``sigma`` (noise) or ``offset`` (bias) in the sense's unit
    (:data:`~brhl_ros.models.sensor_faults.SENSE_UNITS`), by default
    :data:`~brhl_ros.models.sensor_faults.DEFAULT_SEVERITY`.
    """
    out = []
    for f in faults:
        if f.kind not in SENSOR_FAULT_KINDS:
            continue
        kind = f.kind.removeprefix("sensor_")
        key = {"noise": "sigma", "bias": "offset"}.get(kind)
        value = f.option(key, DEFAULT_SEVERITY[kind][f.target]) if key else 0.0
        out.append(SensorFault(
            kind, f.target, *f.window_ns,
            value * SENSE_UNITS[f.target][1], int(f.option("seed", 0.0)),
        ))
    return tuple(out)


def command_loss_windows(
    faults: Sequence[Fault], target: str = "knee"
) -> tuple[tuple[int, int], ...]:
    """Return the command-loss windows on ``target`` as stamp ranges ``[start_ns, end_ns)``."""
    return tuple(
        f.window_ns
        for f in faults if f.kind == "command_loss" and f.target == target
    )


#: What ``/diagnostics`` says while a fault of each kind lasts.
FAULT_MESSAGES = {
    "command_loss": "{target} commands lost",
    "command_delay": "{target} commands delayed",
    "trip": "a trip: an impulse on the foot",
    "push": "a push on the rig",
    "belt_step": "the belt's speed changed",
    "belt_ramp": "the belt's speed ramping",
    "valve_stuck": "a valve stuck",
    "valve_leak": "a muscle leaking",
    "valve_supply": "the supply pressure dropped",
    "sensor_noise": "noise on the prosthesis's reading",
    "sensor_bias": "bias on the prosthesis's reading",
    "sensor_stuck": "the prosthesis's reading stuck",
    "sensor_dropout": "no reading for the prosthesis",
    "node_freeze": "node {target} frozen (SIGSTOP, the window planned)",
}


def fault_windows(faults: Sequence[Fault]) -> tuple[tuple[str, str, int, int], ...]:
    """Return each fault's ``(name, message, start_ns, end_ns)`` for ``/diagnostics``."""
    return tuple(
        (f.name, FAULT_MESSAGES[f.kind].format(target=f.target), *f.window_ns)
        for f in faults
    )


def command_delay_windows(
    faults: Sequence[Fault], target: str = "knee"
) -> tuple[tuple[int, int, int], ...]:
    """Return the command-delay windows on ``target``, ``(start_ns, end_ns, periods)``."""
    return tuple(
        (*f.window_ns,
         int(f.option("periods", DEFAULT_DELAY_PERIODS)))
        for f in faults if f.kind == "command_delay" and f.target == target
    )


class CommandSlot:
    """One command topic's loss and delay windows, applied by rule (the plant's).

    A command of a stamp in a loss window is lost (not waited for, dropped when it comes); in a
    delay window of ``N`` periods the command of stamp t answers t, but what the actuator gets is
    the command of stamp ``t - N h_c`` (None when there was none: the held command stays).

    Parameters
    ----------
    loss, delay
        :func:`command_loss_windows` and :func:`command_delay_windows` of the slot's target.
    period_ns
        The control period.
    """

    def __init__(self, loss: Sequence[tuple[int, int]] = (),
                 delay: Sequence[tuple[int, int, int]] = (), period_ns: int = 5_000_000) -> None:
        self.loss = tuple((int(a), int(b)) for a, b in loss)
        self.delay = tuple((int(a), int(b), int(n)) for a, b, n in delay)
        self._period = int(period_ns)
        self._keep = max((n for *_, n in self.delay), default=0)
        self._history: dict[int, Any] = {}
        #: commands dropped by a loss window, and applied late by a delay window, so far
        self.lost = 0
        self.delayed = 0

    def is_lost(self, stamp_ns: int) -> bool:
        """Return whether the command of ``stamp_ns`` is lost by a loss window."""
        return any(a <= stamp_ns < b for a, b in self.loss)

    def value(self, stamp_ns: int, command: Any) -> Any:
        """Return what the actuator gets for the command of ``stamp_ns`` (None: nothing new)."""
        if not self._keep:
            return command
        history = self._history
        history[stamp_ns] = command
        for old in [s for s in history if s < stamp_ns - self._keep * self._period]:
            del history[old]
        for a, b, n in self.delay:
            if a <= stamp_ns < b:
                self.delayed += 1
                return history.get(stamp_ns - n * self._period)
        return command


def node_freezes(faults: Sequence[Fault]) -> tuple[tuple[str, int, float], ...]:
    """Return the node freezes as ``(node, start_ns, duration_s)``, in order of start.

    The start is simulated time (the supervisor stops the process once ``/clock`` reaches it),
    the duration wall time: a frozen plant stops the clock itself.
    """
    return tuple(sorted(
        ((f.target, f.window_ns[0], f.duration_s) for f in faults if f.kind == "node_freeze"),
        key=lambda x: x[1],
    ))


def perturbations(faults: Sequence[Fault]) -> tuple[tuple[str, str, int, int, float], ...]:
    """Return the plant's perturbations as ``(kind, target, start_ns, end_ns, value)``.

    ``value``: a trip's or push's impulse (N s; a trip's is backward), a belt step's or ramp's
    change (%).
    """
    out = []
    for f in faults:
        if f.kind not in PERTURBATION_KINDS:
            continue
        if f.kind in ("belt_step", "belt_ramp"):
            value = f.option("percent", DEFAULT_BELT_STEP_PERCENT)
        else:
            value = f.option("impulse", DEFAULT_IMPULSE_N_S[f.kind])
        out.append((f.kind, f.target, *f.window_ns,
                    value))
    return tuple(out)


def valve_faults(faults: Sequence[Fault]):
    """Return the valve faults of ``faults`` for the PAM driver's chain (SI: s, Pa)."""
    from ..models.valve_faults import DEFAULT_LEAK_TAU_S, DEFAULT_SUPPLY_PA, ValveFault

    out = []
    for f in faults:
        if f.kind not in VALVE_FAULT_KINDS:
            continue
        kind = f.kind.removeprefix("valve_")
        value = {"stuck": 0.0, "leak": f.option("tau", DEFAULT_LEAK_TAU_S),
                 "supply": f.option("pressure", DEFAULT_SUPPLY_PA * 1e-3) * 1e3}[kind]
        out.append(ValveFault(kind, f.target, *f.window_ns, value))
    return tuple(out)


def valve_alarm_entries(chain) -> list[tuple[int, str, str, list[tuple[str, str]]]]:
    """Return the PAM driver's ``/diagnostics`` entries: each valve's alarm (ERROR while on).

    ``chain``: the driver's :class:`~brhl_ros.loop.driver.PamChain` (its ``alarm``).
    """
    alarm = chain.alarm
    out = []
    for k, name in enumerate(("flexor", "extensor")):
        on = alarm.active[k]
        since = [a for v, a, b in alarm.alarms if v == name and b is None]
        out.append((ERROR if on else OK, f"pam_driver: valve alarm {name}",
                    f"the {name}'s pressure does not follow its set point" if on
                    else "follows its set point",
                    [("band_pa", f"{alarm.params.band_pa:g}"),
                     ("since_s", f"{since[0] * 1e-9:.3f}" if since else "")]))
    return out


def diagnostic_entries(t_ns: int, plant) -> list[tuple[int, str, str, list[tuple[str, str]]]]:
    """Return ``/diagnostics``' entries for the period at ``t_ns`` of a walking plant's core.

    The watchdog (WARN while its safe state has a share, ERROR once fully safe, OK otherwise)
    and each fault window containing ``t_ns`` (WARN; ``plant.fault_windows``).
    """
    knee = plant.sim.knee
    wd = knee.watchdog
    level = OK if not wd.active else (ERROR if wd.level >= 1.0 else WARN)
    message = ("no valid command: safe state" if wd.tripped
               else "handing back" if wd.level > 0.0 else "commands valid")
    entries = [(level, WATCHDOG_NAME, message, [
        ("level", f"{wd.level:.3f}"), ("trips", str(wd.trips)),
        ("missed_periods", str(wd.missed)), ("invalid_commands", str(knee.invalid_commands)),
        ("lost_commands", str(plant.lost_commands)),
    ])]
    for name, text, a, b in plant.fault_windows:
        if a <= t_ns < b:
            entries.append((WARN, name, text, [
                ("start_s", f"{a * 1e-9:.3f}"), ("end_s", f"{b * 1e-9:.3f}"),
            ]))
    return entries


#: ``brhl faults``' suite: every kind on every target at its default severity, each for its
#: duration (s): a command lost or a reading missing for 100 ms (the faults issue's command
#: loss), commands 4 periods late, a bias or a stuck reading for 200 ms, noise for 500 ms (half a
#: gait cycle); a trip's impulse over 20 ms, a push's over 100 ms, the belt 10 % faster for 2 s;
#: a stuck flexor valve for 200 ms, a leak (0.5 s) or the supply at 4 bar for 500 ms.
SUITE = (
    ("command_loss", "knee", 0.1),
    ("command_delay", "knee", 0.2),
    ("command_loss", "pam", 0.1),
    ("trip", "bionic_foot", 0.02),
    ("push", "pelvis", 0.1),
    ("belt_step", "belt", 2.0),
    ("valve_stuck", "flexor", 0.2),
    ("valve_leak", "both", 0.5),
    ("valve_supply", "both", 0.5),
    *((kind, sense, duration) for sense in SENSES for kind, duration in (
        ("sensor_noise", 0.5), ("sensor_bias", 0.2), ("sensor_stuck", 0.2),
        ("sensor_dropout", 0.1),
    )),
)
#: The suite's moments: % of the gait cycle after a bionic heel strike (10 %: its loading
#: response, in stance; 75 %: its mid-swing).
SUITE_MOMENTS = {"stance": 10.0, "swing": 75.0}


def suite_specs(heel_strike: int, kinds: Sequence[str] = ()) -> list[tuple[str, str]]:
    """Return the suite's ``(moment, spec)`` pairs, each starting at ``heel_strike``'s moment.

    ``kinds`` keeps only those kinds (all when empty).

    Raises
    ------
    ConfigError
        An unknown kind in ``kinds``, a kind the suite does not run, or a heel strike below 1.
    """
    unknown = sorted(set(kinds) - set(FAULT_TARGETS))
    if unknown:
        raise ConfigError(f"fault kind ({unknown[0]!r}) must be one of {', '.join(FAULT_TARGETS)}")
    outside = [k for k in kinds if k not in {kind for kind, _, _ in SUITE}]
    if outside:
        raise ConfigError(f"fault kind ({outside[0]!r}) is not in the suite, which runs in the "
                          "one-process loop (a node freeze needs a realtime brhl run: "
                          "brhl run --mode realtime --fault node_freeze:NODE@START+DURATION)")
    if heel_strike < 1:
        raise ConfigError(f"heel strike ({heel_strike}) must be >= 1")
    return [
        (moment, f"{kind}:{target}@bionic_hs{heel_strike}+{pct:g}%+{duration:g}")
        for kind, target, duration in SUITE if not kinds or kind in kinds
        for moment, pct in SUITE_MOMENTS.items()
    ]
