r"""Faults of the artificial knee's valves, and the driver's alarm for a valve not following.

A fault acts on the pressure a muscle actually reaches, for a window ``[start_ns, end_ns)`` of
control stamps, on the ``flexor`` or ``extensor`` valve (or ``both``):

========  ======================================================================================
stuck     the muscle's pressure holds the value it had at the window's first stamp
leak      the muscle also vents through a leak: after each period ``p <- p exp(-h / tau_leak)``
          (a fixed orifice to atmosphere, first order), while its valve keeps filling it
supply    the supply pressure drops: no set point above ``p_supply`` reaches the valve
========  ======================================================================================

:class:`ValveAlarm` is the driver's check that a valve follows its set point, as a rig's alarm
would be. Its residual is the measured pressure against the pressure the valve's own model
predicts from the same set points (:class:`~brhl_ros.models.valve.Valve`: dead time and lag), a
model-based residual: in a fault-free run both are the same computation, so the residual is 0
and the alarm cannot go off, however fast the set points move; with a fault it is the fault's
effect. The alarm goes off after ``N`` periods in a row with ``|p - p_model| > band`` and clears
after ``N`` periods in a row within it; each alarm is kept as (valve, start, end).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from ..errors import ParameterError
from . import law_checks as chk

#: The valves a fault may name (``both`` is both).
VALVES = ("flexor", "extensor", "both")
VALVE_FAULT_KINDS = ("stuck", "leak", "supply")
#: Defaults: a leak's time constant (s; half the pressure lost in 0.35 s without filling), the
#: dropped supply (Pa; 4 of the DMSP-20's 6 bar).
DEFAULT_LEAK_TAU_S = 0.5
DEFAULT_SUPPLY_PA = 4.0e5
#: The alarm's band (Pa) and time (s): 20 kPa (3 % of the 6 bar range) for 50 ms (10 periods).
ALARM_BAND_PA = 2.0e4
ALARM_TIME_S = 0.05


@dataclass(frozen=True)
class ValveFault:
    """One valve fault (module docstring); ``value``: the leak's tau (s) or the supply (Pa)."""

    kind: str
    valve: str
    start_ns: int
    end_ns: int
    value: float = 0.0

    def __post_init__(self) -> None:
        """Validate the fields (ParameterError quoting the bad value)."""
        if self.kind not in VALVE_FAULT_KINDS:
            raise ParameterError(f"valve fault kind ({self.kind!r}) must be one of "
                                 f"{', '.join(VALVE_FAULT_KINDS)}")
        if self.valve not in VALVES:
            raise ParameterError(f"valve ({self.valve!r}) must be one of {', '.join(VALVES)}")
        if not self.end_ns > self.start_ns >= 0:
            raise ParameterError(f"valve fault window [{self.start_ns}, {self.end_ns}) ns must "
                                 "be non-empty and start at or after 0")
        if self.kind == "leak":
            chk.positive("tau_s", self.value, "s")
        if self.kind == "supply":
            chk.non_negative("supply_pa", self.value, "Pa")

    def hits(self, k: int, stamp_ns: int) -> bool:
        """Return whether the fault acts on valve ``k`` (0 flexor, 1 extensor) at ``stamp_ns``."""
        return (self.start_ns <= stamp_ns < self.end_ns
                and self.valve in ("both", VALVES[k]))


class ValveFaults:
    """The pressures the muscles reach under a set of valve faults, one period at a time."""

    def __init__(self, faults: Sequence[ValveFault] = ()) -> None:
        self.faults = tuple(faults)
        self._held: dict[tuple[int, int], float] = {}

    def __bool__(self) -> bool:
        """Return whether any fault is set."""
        return bool(self.faults)

    def setpoint(self, k: int, stamp_ns: int, setpoint_pa: float) -> float:
        """Return the set point valve ``k`` gets at ``stamp_ns`` (a supply drop caps it)."""
        for f in self.faults:
            if f.kind == "supply" and f.hits(k, stamp_ns):
                setpoint_pa = min(setpoint_pa, f.value)
        return setpoint_pa

    def pressure(self, k: int, stamp_ns: int, before_pa: float, reached_pa: float,
                 period_s: float) -> float:
        """Return muscle ``k``'s pressure after the period at ``stamp_ns``.

        ``before_pa``: its pressure at the period's start; ``reached_pa``: what its valve gave.
        """
        p = reached_pa
        for i, f in enumerate(self.faults):
            if not f.hits(k, stamp_ns):
                continue
            if f.kind == "stuck":
                p = self._held.setdefault((i, k), before_pa)
            elif f.kind == "leak":
                p *= math.exp(-period_s / f.value)
        return p


@dataclass(frozen=True)
class AlarmParams:
    """The alarm's band (Pa, > 0) and time (s, >= one period) and the control period (s)."""

    band_pa: float = ALARM_BAND_PA
    time_s: float = ALARM_TIME_S
    period_s: float = 0.005

    def __post_init__(self) -> None:
        """Validate the fields (ParameterError quoting the bad value)."""
        chk.positive("band_pa", self.band_pa, "Pa")
        chk.positive("period_s", self.period_s, "s")
        chk.in_range("time_s", self.time_s, self.period_s, 60.0, "s (at least period_s)")

    @property
    def periods(self) -> int:
        """Return ``N = ceil(time_s / period_s)``."""
        return max(1, math.ceil(self.time_s / self.period_s - 1e-9))


class ValveAlarm:
    """Each valve's residual against its model, its alarm and the alarms so far."""

    def __init__(self, params: AlarmParams | None = None) -> None:
        self.params = params if params is not None else AlarmParams()
        self.active = [False, False]
        self._count = [0, 0]
        self._since = [0, 0]
        #: every alarm so far: (valve name, start_ns, end_ns or None while it lasts)
        self.alarms: list[tuple[str, int, int | None]] = []

    def check(self, stamp_ns: int, measured_pa: Sequence[float],
              model_pa: Sequence[float]) -> None:
        """Account one period's pressures (flexor, extensor) against the model's."""
        p, n = self.params, self.params.periods
        for k in (0, 1):
            out = abs(measured_pa[k] - model_pa[k]) > p.band_pa
            if out != self.active[k]:
                self._count[k] += 1
                if self._count[k] == 1:
                    self._since[k] = stamp_ns
            else:
                self._count[k] = 0
            if self._count[k] >= n:
                self.active[k] = out
                self._count[k] = 0
                if out:
                    self.alarms.append((VALVES[k], self._since[k], None))
                else:
                    for j in range(len(self.alarms) - 1, -1, -1):
                        name, a, b = self.alarms[j]
                        if name == VALVES[k] and b is None:
                            self.alarms[j] = (name, a, self._since[k])
                            break
