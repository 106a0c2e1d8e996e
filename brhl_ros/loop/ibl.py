"""The ``ibl_controller`` node's behaviour, without ROS: the prosthesis's senses, one scheme.

Each control cycle at t the prosthesis controller sees what a real microprocessor knee senses:
the bionic knee's angle and rate and the bionic thigh's angle (``/joint_states``), the pylon's
axial load (the plant's load cell, ``/bionic/knee_state``), and, for echo control, the healthy
(artificial) leg's knee angle and foot force. :class:`IblCore` waits until every input stamped t
has arrived (:class:`~brhl_ros.loop.lockstep.LockstepJoin` on the joint states, buffers for the
others), runs the selected scheme (brhl_ros.models: echo_control, impedance_control,
damper_control) and the shared gait-phase detector, and answers once for t with the knee's
command (N m for the motor, N m s/rad for the MR damper) and the phase.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Mapping, NamedTuple

from ..models.contact import ContactParams
from ..models.damper_control import DamperController, DamperParams
from ..models.echo_control import EchoController, EchoParams
from ..models.gait_phase import (
    PHASE_NAMES, STANCE_PHASES, GaitPhaseDetector, PhaseEstimate, PhaseParams,
)
from ..models.impedance_control import ImpedanceController, ImpedanceParams
from ..models.sensor_faults import SensorFault, SensorFaults
from .lockstep import Arrival, LockstepJoin, Waiting


@dataclass(frozen=True)
class IblSettings:
    """The scheme and every law's parameters (built from the node's parameters)."""

    scheme: str
    phase: PhaseParams
    echo: EchoParams
    contact: ContactParams
    impedance: ImpedanceParams
    damper: DamperParams
    sensor_faults: tuple[SensorFault, ...] = ()

    @property
    def needs_foot_force(self) -> bool:
        """Return whether the scheme needs the artificial foot's force (echo's stride estimate)."""
        return self.scheme == "echo"


def ibl_settings(values: Mapping[str, Any]) -> IblSettings:
    """Build :class:`IblSettings` from the ``ibl_controller`` node's parameter values.

    Raises
    ------
    ParameterError
        A value the laws refuse (quoting it).
    """
    from ..params import ibl_controller as p

    return IblSettings(
        scheme=str(values["scheme"]),
        phase=p.phase_params(values),
        echo=p.echo_params(values),
        contact=p.contact_params(values),
        impedance=p.impedance_params(values),
        damper=p.damper_params(values),
        sensor_faults=p.sensor_fault_params(values),
    )


class KneeSenses(NamedTuple):
    """The joint states the prosthesis uses at one stamp (rad, rad/s)."""

    knee_rad: float
    knee_velocity_rad_s: float
    thigh_rad: float
    artificial_knee_rad: float


class IblAnswer(NamedTuple):
    """The command for the cycle at ``stamp_ns``, the phase it was computed in, what was read.

    ``sensed``: the knee angle and rate, the thigh angle and the pylon load the scheme read
    (rad, rad/s, rad, N; :data:`~brhl_ros.models.sensor_faults.SENSES`), the true values under
    the run's sensor faults.
    """

    stamp_ns: int
    command: float
    phase: PhaseEstimate
    sensed: tuple[float, ...] = (math.nan,) * 4


class IblCore:
    """One prosthesis scheme between the plant's senses and the knee's actuator.

    Parameters
    ----------
    settings
        The scheme and the laws' parameters.
    history
        How many stamps of the load and the foot force are kept for states still to come.
    """

    def __init__(self, settings: IblSettings, history: int = 50) -> None:
        self._history = history
        self._join: LockstepJoin[KneeSenses] = LockstepJoin()
        self._load: deque[tuple[int, float]] = deque()
        self._force: deque[tuple[int, float]] = deque()
        self.last: IblAnswer | None = None
        self.answered = 0
        self._build(settings)

    def _build(self, settings: IblSettings) -> None:
        self.settings = settings
        self.echo = EchoController(settings.echo, settings.contact)
        self.impedance = ImpedanceController(settings.impedance, settings.phase)
        self.damper = DamperController(settings.damper, settings.phase)
        self.detector = GaitPhaseDetector(settings.phase)
        self.sensors = SensorFaults(settings.sensor_faults)
        #: cycles answered with no command because a reading was missing (sensor dropout)
        self.unsensed = 0

    def configure(self, settings: IblSettings) -> None:
        """Apply new parameters between cycles.

        A scheme keeps its state (bumpless where the law blends); a change of scheme starts the
        new one afresh.
        """
        if settings.scheme != self.settings.scheme:
            self._build(settings)
            return
        self.settings = settings
        self.echo.set_params(settings.echo)
        self.echo.contact.set_params(settings.contact)
        self.impedance.set_params(settings.impedance)
        self.impedance.set_phase_params(settings.phase)
        self.damper.set_params(settings.damper)
        self.damper.set_phase_params(settings.phase)
        self.detector.set_params(settings.phase)

    def reset(self) -> None:
        """Start a new run: every input, the laws' memory and the last answer forgotten."""
        self._join.reset()
        self._load.clear()
        self._force.clear()
        self.last = None
        self._build(self.settings)

    # ------------------------------------------------------------------ inputs
    def add_state(self, stamp_ns: int, senses: KneeSenses) -> tuple[Arrival, list[IblAnswer]]:
        """Offer the joint states at ``stamp_ns``; return what they were and the answers due."""
        arrival = self._join.offer(stamp_ns, senses)
        if arrival is Arrival.RESTART:  # a new run: the laws start afresh (the buffers of the
            self.last = None  # other inputs clear themselves when their own time goes back)
            self._build(self.settings)
        if arrival is Arrival.REPEAT or arrival is Arrival.DUPLICATE:
            return arrival, []
        return arrival, self._drain()

    def add_load(self, stamp_ns: int, load_n: float) -> list[IblAnswer]:
        """Buffer the pylon's axial load at ``stamp_ns`` (N, compression positive)."""
        self._add(self._load, stamp_ns, load_n)
        return self._drain() if self._join.pending else []

    def add_foot_force(self, stamp_ns: int, force_n: float) -> list[IblAnswer]:
        """Buffer the artificial foot's vertical force at ``stamp_ns`` (N)."""
        self._add(self._force, stamp_ns, force_n)
        return self._drain() if self._join.pending else []

    def _add(self, buffer: deque[tuple[int, float]], stamp_ns: int, value: float) -> None:
        if buffer and stamp_ns <= buffer[-1][0]:
            if stamp_ns == buffer[-1][0]:
                return
            buffer.clear()  # time went back: a new run
        buffer.append((stamp_ns, value))
        if len(buffer) > self._history:
            buffer.popleft()

    @staticmethod
    def _at(buffer: deque[tuple[int, float]], stamp_ns: int) -> float | None:
        while buffer and buffer[0][0] < stamp_ns:
            buffer.popleft()
        return buffer[0][1] if buffer and buffer[0][0] == stamp_ns else None

    def waiting(self, state: str, load: str, foot_force: str) -> Waiting | None:
        """Return what the oldest pending state holds and lacks (None when no state waits).

        ``state``, ``load`` and ``foot_force`` name the inputs (the node's topics); the foot
        force counts only for a scheme that needs it.
        """
        head = self._join.head_ns()
        if head is None:
            return None
        have, lacking = [state], []
        inputs = [(load, self._load)]
        if self.settings.needs_foot_force:
            inputs.append((foot_force, self._force))
        for name, buffer in inputs:
            (have if any(s == head for s, _ in buffer) else lacking).append(name)
        return Waiting(head, tuple(have), tuple(lacking))

    # ------------------------------------------------------------------ the answer
    def _ready(self, stamp_ns: int) -> bool:
        if self._at(self._load, stamp_ns) is None:
            return False
        return not self.settings.needs_foot_force or self._at(self._force, stamp_ns) is not None

    def _drain(self) -> list[IblAnswer]:
        out = []
        for stamp_ns, senses in self._join.due(self._ready):
            load = self._at(self._load, stamp_ns)
            force = self._at(self._force, stamp_ns) if self.settings.needs_foot_force else None
            assert load is not None
            out.append(self._answer(stamp_ns, senses, load, force))
        return out

    def _answer(
        self, stamp_ns: int, true: KneeSenses, true_load_n: float, force_n: float | None
    ) -> IblAnswer:
        """Return the scheme's command for the senses as read (under the run's sensor faults).

        A reading that is missing (not finite: a sensor dropout) is not acted on: the laws are
        not stepped, the answer is NaN, which the knee's watchdog takes for no command.
        """
        t = stamp_ns * 1e-9
        sensed = (true.knee_rad, true.knee_velocity_rad_s, true.thigh_rad, true_load_n)
        if self.sensors:  # the per-stamp work of the faults only in a run that has them
            sensed = self.sensors.apply(stamp_ns, sensed)
        knee, rate, thigh, load_n = sensed
        if self.sensors and not all(math.isfinite(x) for x in sensed):
            self.unsensed += 1
            phase = (self.last.phase if self.last is not None
                     else PhaseEstimate(0, PHASE_NAMES[0], 0.0, False))
            return self._done(IblAnswer(stamp_ns, math.nan, phase, sensed))
        s = KneeSenses(knee, rate, thigh, true.artificial_knee_rad)
        scheme = self.settings.scheme
        if scheme == "impedance":
            c = self.impedance.step(t, s.knee_rad, s.knee_velocity_rad_s, s.thigh_rad, load_n)
            command, phase = c.torque_nm, c.phase
        elif scheme == "damper":
            d = self.damper.step(t, s.knee_rad, s.knee_velocity_rad_s, s.thigh_rad, load_n)
            command, phase = d.damping_nm_s_per_rad, d.phase
        else:
            phase = self.detector.step(t, s.knee_rad, s.knee_velocity_rad_s, s.thigh_rad, load_n)
            e = self.echo.step(
                t, s.knee_rad, s.knee_velocity_rad_s, s.artificial_knee_rad, force_n,
                loaded=phase.index in STANCE_PHASES,
            )
            command = e.torque_nm
        return self._done(IblAnswer(stamp_ns, command, phase, sensed))

    def _done(self, answer: IblAnswer) -> IblAnswer:
        self.last = answer
        self.answered += 1
        return answer
