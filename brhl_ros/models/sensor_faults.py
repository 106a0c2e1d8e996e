"""Faults of the prosthesis's own sensors: noise, bias, a stuck reading, a lost reading.

A microprocessor knee reads its knee encoder (angle and rate), its thigh's inclination and the
pylon's load cell. A sensor fault changes what the controller reads, never the rig's state: the
true values stay in ``/joint_states`` and ``/bionic/knee_state``, the sensed ones are what the
controller publishes on ``/ibl/sensed``. For a window ``[start_ns, end_ns)`` of stamps, with
``x`` the true value and ``y`` the sensed one:

=========  ======================================================================================
noise      ``y = x + sigma n``, ``n ~ N(0, 1)`` drawn from a generator seeded by ``(seed, stamp)``
bias       ``y = x + offset``
stuck      ``y = x(t_0)``, the true value at the first stamp of the window the sensor saw
dropout    ``y = NaN``: no reading (a controller must not act on it: the package's answers NaN,
           which the knee's watchdog takes for no command, :mod:`brhl_ros.models.knee_watchdog`)
=========  ======================================================================================

Outside every window ``y = x``. The noise of a stamp depends on the seed, the sense and the stamp
only (not on the run's other faults), so a lockstep run with noise is deterministic and the
one-process loop draws what the node draws, however often a state is offered. The fault classes
are ros2_fault_injection's (noise, bias, stuck, drop); the severity's units are a person's (deg,
deg/s, N) in a spec and SI here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import ParameterError
from ..units import RAD_PER_DEG
from . import law_checks as chk

#: What the prosthesis senses, in the order of :class:`SensorFaults`' vectors.
SENSES = ("knee_angle", "knee_rate", "thigh_angle", "pylon_load")
#: Each sense's unit in a fault spec and its factor to SI (rad, rad/s, N).
SENSE_UNITS = {
    "knee_angle": ("deg", RAD_PER_DEG),
    "knee_rate": ("deg/s", RAD_PER_DEG),
    "thigh_angle": ("deg", RAD_PER_DEG),
    "pylon_load": ("N", 1.0),
}
#: The sensor fault kinds (the part of ``sensor_KIND`` after ``sensor_``).
SENSOR_KINDS = ("noise", "bias", "stuck", "dropout")
#: Default severities in a spec's units: noise's sigma and bias's offset per sense. Noise: an
#: encoder's 1 deg (the faults issue's floor), 10 deg/s of rate (1 deg over a 0.1 s window), 20 N
#: of load (about 3 % of the body weight); bias: five times that.
DEFAULT_SEVERITY = {
    "noise": {"knee_angle": 1.0, "knee_rate": 10.0, "thigh_angle": 1.0, "pylon_load": 20.0},
    "bias": {"knee_angle": 5.0, "knee_rate": 50.0, "thigh_angle": 5.0, "pylon_load": 100.0},
}


@dataclass(frozen=True)
class SensorFault:
    """One sensor fault: its kind, the sense it hits, its window and severity (SI).

    Attributes
    ----------
    kind : str
        One of :data:`SENSOR_KINDS`.
    sense : str
        One of :data:`SENSES`.
    start_ns, end_ns : int
        The window of stamps ``[start_ns, end_ns)``.
    severity : float
        Noise's sigma or bias's offset (rad, rad/s or N); unused by stuck and dropout.
    seed : int
        The noise generator's seed.
    """

    kind: str
    sense: str
    start_ns: int
    end_ns: int
    severity: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        """Validate the fields (ParameterError quoting the bad value)."""
        if self.kind not in SENSOR_KINDS:
            raise ParameterError(f"sensor fault kind ({self.kind!r}) must be one of "
                                 f"{', '.join(SENSOR_KINDS)}")
        if self.sense not in SENSES:
            raise ParameterError(f"sensor fault sense ({self.sense!r}) must be one of "
                                 f"{', '.join(SENSES)}")
        if not self.end_ns > self.start_ns >= 0:
            raise ParameterError(f"sensor fault window [{self.start_ns}, {self.end_ns}) ns must "
                                 "be non-empty and start at or after 0")
        chk.finite("severity", self.severity)

    def active(self, stamp_ns: int) -> bool:
        """Return whether the stamp is inside the fault's window."""
        return self.start_ns <= stamp_ns < self.end_ns


class SensorFaults:
    """The prosthesis's senses as its controller reads them under a set of faults.

    Parameters
    ----------
    faults
        The faults; several on one sense act in order (a bias then noise adds both).
    """

    def __init__(self, faults: Sequence[SensorFault] = ()) -> None:
        self.faults = tuple(faults)
        self._index = tuple(SENSES.index(f.sense) for f in self.faults)
        self._held: dict[int, float] = {}
        self._last_ns = -1

    def __bool__(self) -> bool:
        """Return whether any fault is set."""
        return bool(self.faults)

    def apply(self, stamp_ns: int, values: Sequence[float]) -> tuple[float, ...]:
        """Return the sensed values of ``values`` (in :data:`SENSES`' order) at ``stamp_ns``.

        A stamp earlier than the last one starts a new run (a stuck fault forgets its value).
        """
        if stamp_ns < self._last_ns:
            self._held.clear()
        self._last_ns = stamp_ns
        out = [float(v) for v in values]
        for k, (fault, i) in enumerate(zip(self.faults, self._index)):
            if not fault.active(stamp_ns):
                continue
            if fault.kind == "noise":
                rng = np.random.default_rng(
                    [fault.seed, SENSES.index(fault.sense), stamp_ns]
                )
                out[i] += fault.severity * float(rng.standard_normal())
            elif fault.kind == "bias":
                out[i] += fault.severity
            elif fault.kind == "stuck":
                out[i] = self._held.setdefault(k, out[i])
            else:
                out[i] = math.nan
        return tuple(out)
