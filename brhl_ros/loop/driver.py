r"""The ``pam_driver`` node's behaviour without ROS: knee torque demand -> the muscles' pressures.

:class:`PamChain` is one control period of the knee's actuator chain. The knee torque demand is
moved to the drive shaft by virtual work through the four-bar (:mod:`brhl_ros.models.fourbar`),

.. math:: T_{drive} = T_{knee} \, \frac{d\,knee}{d\,\theta},

the antagonistic pair is solved for the flexor and extensor pressures that give it at the measured
drive angle ``theta`` around the co-contraction pressure
(:func:`brhl_ros.models.antagonistic.inverse_pressures`), each set point is lead-compensated for
its valve's lag, ``p_cmd = p_des + K tau r`` with ``r`` the demand's rate low-pass filtered with
``T_f`` (:class:`brhl_ros.models.lead_filter.LeadFilter`: a lead-lag whose high-frequency gain is
bounded by ``1 + K tau/T_f``; ``T_f = 0`` is the raw one-period difference of
:func:`brhl_ros.models.valve.lead_setpoint`), and each valve advances one period
(:class:`brhl_ros.models.valve.Valve`: dead time, first-order lag). Under the run's valve faults
(:mod:`brhl_ros.models.valve_faults`: stuck, leak, supply drop) the muscles get the pressures the
faulty valves give, and a second, fault-free model of each valve runs beside them on the same set
points: the driver's alarm (:class:`~brhl_ros.models.valve_faults.ValveAlarm`) compares the two.

:class:`DriverCore` joins the controller's commands with the plant's drive angle of the same stamp
(:class:`~brhl_ros.loop.lockstep.LockstepJoin`: each command stamp answered once, in order), and
passes the hip demand through.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Mapping, NamedTuple

from ..models import antagonistic, fourbar
from ..models.lead_filter import LeadFilter, LeadFilterParams
from ..models.valve import Valve, ValveParams
from ..models.valve_faults import AlarmParams, ValveAlarm, ValveFault, ValveFaults
from .lockstep import Arrival, LockstepJoin, Waiting


@dataclass(frozen=True)
class DriverSettings:
    """The chain's settings (built from the ``pam_driver`` node's parameters).

    Attributes
    ----------
    valve
        Both valves' dynamics (``valve.ideal``: none).
    period_s
        The control period: one valve update per command (s).
    lead
        Lead-compensation gain ``K`` of the valve set points (0 = off, 1 = cancels the lag).
    lead_filter_s
        Time constant ``T_f`` of the low-pass on the demand's rate that the lead uses (s; 0 = the
        raw difference over one period).
    base_pressure_pa
        Co-contraction pressure of both muscles (Pa); None = the joint model's default.
    valve_faults
        The run's valve faults (none: the chain is exactly the fault-free one).
    """

    valve: ValveParams
    period_s: float = 0.005
    lead: float = 0.0
    lead_filter_s: float = 0.0
    base_pressure_pa: float | None = None
    valve_faults: tuple[ValveFault, ...] = ()


class PressureAnswer(NamedTuple):
    """One period's set points and reached pressures (Pa); whether the demand was out of reach."""

    flexor_setpoint_pa: float
    extensor_setpoint_pa: float
    flexor_pa: float
    extensor_pa: float
    saturated: bool


class PamChain:
    """Knee torque demand at a drive angle -> valve set points and pressures reached, per period.

    Parameters
    ----------
    settings
        Valves, period, lead and its filter, co-contraction.
    joint
        The antagonistic pair on the drive shaft (default ``antagonistic.DEFAULT_KNEE_JOINT``).
    knee
        The four-bar knee (default ``fourbar.DEFAULT_KNEE``).
    """

    def __init__(
        self,
        settings: DriverSettings,
        joint: antagonistic.SprocketJoint = antagonistic.DEFAULT_KNEE_JOINT,
        knee: fourbar.FourBarParams | None = None,
    ) -> None:
        self.joint = joint
        self.knee = knee
        self._apply(settings)

    def _apply(self, settings: DriverSettings) -> None:
        self.settings = settings
        dt = settings.period_s
        self.valves = (Valve(settings.valve, dt), Valve(settings.valve, dt))
        lead = LeadFilterParams(settings.lead, settings.lead_filter_s)
        self.leads = (LeadFilter(lead, settings.valve, dt), LeadFilter(lead, settings.valve, dt))
        self.faults = ValveFaults(settings.valve_faults)
        #: the fault-free model of each valve, on the same set points (only under valve faults)
        self.models = (Valve(settings.valve, dt), Valve(settings.valve, dt)) if self.faults else ()
        #: the alarm for a valve that does not follow its set point (the model's pressure)
        self.alarm = ValveAlarm(AlarmParams(period_s=dt))

    def configure(self, settings: DriverSettings) -> None:
        """Apply new settings between periods.

        The muscles keep their pressures across a change of dynamics, the leads their history.
        """
        old, old_leads, old_models, alarm = self.valves, self.leads, self.models, self.alarm
        self._apply(settings)
        self.alarm = alarm
        if old[0].settled:
            for new, prev in zip(self.valves, old):
                new.reset(prev.pressure_pa)
        for new, prev in zip(self.models, old_models):
            if prev.settled:
                new.reset(prev.pressure_pa)
        for new_lead, prev_lead in zip(self.leads, old_leads):
            new_lead.adopt(prev_lead)

    def reset(self) -> None:
        """Start a new run.

        The valves start settled at their next set point, the leads have no history.
        """
        for v in (*self.valves, *self.models):
            v.clear()
        for lead in self.leads:
            lead.reset()
        self.faults = ValveFaults(self.settings.valve_faults)  # a stuck valve's hold forgotten
        self.alarm = ValveAlarm(self.alarm.params)

    def step(self, knee_torque_nm: float, drive_rad: float, stamp_ns: int = 0) -> PressureAnswer:
        """One period for the knee torque demand ``knee_torque_nm`` (N m) at ``drive_rad``.

        ``stamp_ns``: the period's stamp, which the valve faults' windows are of.

        Raises
        ------
        ParameterError
            If the demand or the angle is not finite.
        """
        s = self.settings
        ratio = (
            fourbar.knee_angle_derivative(drive_rad)
            if self.knee is None
            else fourbar.knee_angle_derivative(drive_rad, self.knee)
        )
        res = antagonistic.inverse_pressures(
            knee_torque_nm * ratio, drive_rad, self.joint, s.base_pressure_pa
        )
        p1_set = self.leads[0].step(float(res.p1_pa))
        p2_set = self.leads[1].step(float(res.p2_pa))
        if self.faults:
            p1, p2 = self._faulty((p1_set, p2_set), stamp_ns)
        else:
            p1 = self.valves[0].step(p1_set)
            p2 = self.valves[1].step(p2_set)
        return PressureAnswer(p1_set, p2_set, p1, p2, bool(res.saturated))

    def _faulty(self, setpoints: tuple[float, float], stamp_ns: int) -> tuple[float, float]:
        """Step the faulty valves and their models; account the alarm; return the pressures."""
        faults, dt = self.faults, self.settings.period_s
        out = []
        for k, (valve, model, sp) in enumerate(zip(self.valves, self.models, setpoints)):
            before = valve.pressure_pa
            reached = valve.step(faults.setpoint(k, stamp_ns, sp))
            p = faults.pressure(k, stamp_ns, before, reached, dt)
            valve.pressure_pa = p  # the muscle's pressure is the valve's state
            model.step(sp)
            out.append(p)
        self.alarm.check(stamp_ns, out, [m.pressure_pa for m in self.models])
        return out[0], out[1]


class DriverAnswer(NamedTuple):
    """The driver's answer to the command at ``stamp_ns``: hips' demands, knee's pressures."""

    stamp_ns: int
    hip_torques_nm: tuple[float, ...]
    pressures: PressureAnswer


class DriverCore:
    """Commands joined with the drive angle of the same stamp, answered once each, in order.

    Parameters
    ----------
    chain
        The knee's actuator chain.
    history
        How many drive angles are kept for commands still to come (the loop's QoS depth).
    """

    def __init__(self, chain: PamChain, history: int = 50) -> None:
        self.chain = chain
        self._history = history
        self._drives: deque[tuple[int, float]] = deque()  # (stamp_ns, drive_rad)
        self._join: LockstepJoin[tuple[tuple[float, ...], float]] = LockstepJoin()
        #: The last answer handed out (published again for a re-sent command).
        self.last: DriverAnswer | None = None
        #: Stamps of commands dropped because no drive angle with their stamp ever came.
        self.dropped_ns: list[int] = []
        self.answered = 0

    def reset(self) -> None:
        """Start a new run.

        The drive angles, pending commands, the chain's state and the last answer are forgotten.
        """
        self._drives.clear()
        self._join.reset()
        self.chain.reset()
        self.last = None

    def add_state(self, stamp_ns: int, drive_rad: float) -> list[DriverAnswer]:
        """Buffer the plant's drive angle at ``stamp_ns``; return the answers it made due.

        A stamp behind the newest one means time went back (a new run): everything is reset first.
        """
        drives = self._drives
        if drives and stamp_ns <= drives[-1][0]:
            if stamp_ns == drives[-1][0]:
                return []
            self.reset()
        drives.append((stamp_ns, drive_rad))
        if len(drives) > self._history:
            drives.popleft()
        return self._drain() if self._join.pending else []

    def add_command(
        self, stamp_ns: int, hip_nm: tuple[float, ...], knee_nm: float
    ) -> tuple[Arrival, list[DriverAnswer]]:
        """Offer the controller's command at ``stamp_ns``; return what it was and the answers due.

        ``hip_nm``: the hips' demands, passed through (one hip on the hanging rig, both legs' on
        the walking rig); ``knee_nm``: the artificial knee's. On :attr:`Arrival.REPEAT` the caller
        publishes :attr:`last` again.
        """
        arrival = self._join.offer(stamp_ns, (hip_nm, knee_nm))
        if arrival is Arrival.REPEAT or arrival is Arrival.DUPLICATE:
            return arrival, []
        return arrival, self._drain()

    @property
    def newest_state_ns(self) -> int | None:
        """Return the stamp of the newest drive angle held (None before the first)."""
        return self._drives[-1][0] if self._drives else None

    def waiting(self, state: str, command: str) -> Waiting | None:
        """Return what the driver holds and lacks for the next stamp it must answer, or None.

        A pending command lacks its drive angle; a drive angle newer than the last answer lacks
        its command. ``state`` and ``command`` name the inputs (the node's topics).
        """
        head = self._join.head_ns()
        if head is not None:
            return Waiting(head, (command,), (state,))
        newest, last = self.newest_state_ns, self._join.last_answered_ns
        if newest is not None and (last is None or newest > last):
            return Waiting(newest, (state,), (command,))
        return None

    def _drain(self) -> list[DriverAnswer]:
        drives, join = self._drives, self._join
        out = []
        while True:
            head = join.head_ns()
            if head is None:
                return out
            while drives and drives[0][0] < head:
                drives.popleft()
            if not drives:
                return out
            if drives[0][0] != head:  # the state for this command never came
                join.drop_head()
                self.dropped_ns.append(head)
                continue
            drive_rad = drives[0][1]
            for stamp_ns, (hip_nm, knee_nm) in join.due(lambda t: t == head):
                answer = DriverAnswer(
                    stamp_ns, hip_nm, self.chain.step(knee_nm, drive_rad, stamp_ns)
                )
                self.last = answer
                self.answered += 1
                out.append(answer)


def driver_settings(values: Mapping[str, Any], max_pressure_pa: float) -> DriverSettings:
    """Build :class:`DriverSettings` from the ``pam_driver`` node's parameter values."""
    from ..params.pam_driver import valve_params

    from .faults import check_faults, valve_faults

    base = float(values["base_pressure_pa"])
    return DriverSettings(
        valve=valve_params(values, max_pressure_pa),
        period_s=float(values["period_s"]),
        lead=float(values["valve_lead"]),
        lead_filter_s=float(values["valve_lead_filter_s"]),
        base_pressure_pa=None if base == 0.0 else base,
        valve_faults=valve_faults(check_faults(values.get("faults", []), math.inf)),
    )
