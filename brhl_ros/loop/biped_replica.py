"""The walking rig's whole lockstep loop in one process: the nodes' cores wired without ROS.

Each cycle runs what the loop's nodes run, in the lockstep order, with the cores the nodes delegate
to: the plant's state at t (:class:`~brhl_ros.loop.biped_plant.BipedPlant`) -> the walking
reference's samples due at t (:class:`~brhl_ros.loop.reference.ReferenceSchedule`) -> the PIDs'
answer (:class:`~brhl_ros.loop.controller.ControllerCore`) -> the artificial knee's pressures and
both hips' torques (:class:`~brhl_ros.loop.driver.DriverCore`) -> the prosthesis controller's knee
command (:class:`~brhl_ros.loop.ibl.IblCore`, when a scheme runs) -> the plant steps to t + period.
For tuning sweeps and benchmarks of the walking rig; the trace holds what the topics would carry.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .. import topics as T
from ..models.antagonistic import DEFAULT_KNEE_JOINT
from ..models.gait import cycle_time_s
from ..rigs import RIG_JOINTS, Rig
from .controller import ControllerCore, controller_settings, rig_feedforward, stance_loads
from .driver import DriverCore, PamChain, driver_settings
from .ibl import IblCore, KneeSenses, ibl_settings
from .plants import make_plant
from .reference import ReferenceSchedule


@dataclass
class BipedTrace:
    """What the walking rig's topics would carry, cycle by cycle (SI; one row per state stamp).

    ``position`` / ``velocity`` (n, joints) in ``joint_names`` order; ``reference`` (n, 4) over
    BIPED_REFERENCE_JOINTS at the state stamps; ``grf`` (n, 2, 3): each foot's Fx, Fz, My;
    ``contact``, ``flat`` (n, 2); ``feet`` (n, 2, 4): heel x, z and toe x, z; ``support_n``,
    ``fore_aft_n``, ``pylon_n``, ``knee_power_w``, ``knee_command``, ``closure_m``,
    ``penetration_m`` (n,); ``pressures_pa`` (n, 4); ``phase`` (n,) the prosthesis controller's
    phase index (-1 without one); ``cpu_physics_s`` the thread CPU time of the physics;
    ``knee_step_power_max_w`` the prosthetic knee actuator's largest power of one physics step
    over the run (W; ``knee_power_w`` is each control period's mean); ``watchdog_level`` (n,)
    the knee watchdog's safe level in the period before each state (0 .. 1), its
    ``watchdog_trips``, the knee's ``invalid_commands`` and the plant's ``lost_commands``
    over the run; ``sensed`` (n - 1, 4) what the prosthesis controller read for each period
    (``/ibl/sensed``: knee angle and rate, thigh angle, pylon load; NaN without a controller).
    """

    joint_names: tuple[str, ...]
    stamp_ns: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    reference: np.ndarray
    grf: np.ndarray
    contact: np.ndarray
    flat: np.ndarray
    feet: np.ndarray
    support_n: np.ndarray
    fore_aft_n: np.ndarray
    pylon_n: np.ndarray
    knee_power_w: np.ndarray
    knee_command: np.ndarray
    closure_m: np.ndarray
    penetration_m: np.ndarray
    pressures_pa: np.ndarray
    phase: np.ndarray
    weight_n: float
    belt_speed_m_s: float
    cycle_s: float
    collapse: str | None = None
    cpu_physics_s: float = 0.0
    clamped_commands: int = 0
    knee_step_power_max_w: float = float("-inf")
    extra: dict = field(default_factory=dict)
    watchdog_level: np.ndarray = field(default_factory=lambda: np.zeros(0))
    watchdog_trips: int = 0
    invalid_commands: int = 0
    lost_commands: int = 0
    sensed: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    #: the PAM driver's valve alarms: (valve, start_ns, end_ns or None while it lasted)
    valve_alarms: list = field(default_factory=list)

    def joint(self, name: str) -> np.ndarray:
        """Return a joint's positions over the trace."""
        return self.position[:, self.joint_names.index(name)]


#: Called by :func:`run_biped_loop` after each whole gait cycle: ``(stride, trace so far)``.
StrideHook = Callable[[int, BipedTrace], None]


def run_biped_loop(
    config: Mapping[str, Mapping[str, Any]],
    cycles: float,
    scheme: str | None = None,
    on_stride: StrideHook | None = None,
) -> BipedTrace:
    """Run the walking rig's loop for ``cycles`` gait cycles (whole control periods covering them).

    Parameters
    ----------
    config
        ``{node: {parameter: value}}`` (a parameter not given takes its default; ``rig`` is set
        to biped here).
    cycles
        Gait cycles to run.
    scheme
        The prosthesis controller's scheme (echo, impedance, damper), None for the passive knee.
        Its parameters come from ``config["ibl_controller"]``.
    on_stride
        Called with ``(k, trace)`` once the state at or past ``k`` gait cycles (k = 1, 2, ...)
        is recorded, ``trace`` holding every row up to it as the returned trace would; an
        exception it raises stops the run (the plant is closed) and propagates, so a caller can
        end a run early. None (the default) changes nothing.
    """
    from ..params import gait_reference, ibl_controller, pam_driver, pid_controller
    from ..params import plant as plant_params
    from ..params.pid_controller import GAIN_PREFIX
    from ..params.schema import with_defaults
    from ..sim.walking_reference import load_walking_reference

    def values(module, node):
        return with_defaults(module.PARAMS, {**config.get(node, {}), "rig": Rig.BIPED.value})

    from ..params.ibl_controller import REFERENCE_NODES, scheme_knee_model
    from ..sim.walking_reference import design_for

    model = scheme_knee_model(scheme, config)
    config = {**config, **{n: {**config.get(n, {}), "bionic_knee_model": model}
                           for n in REFERENCE_NODES}}
    plant_values = values(plant_params, "plant")
    # the reference planned for the rig that runs, as brhl run plans it
    plan = plant_params.reference_plan(plant_values)
    config = {**config, **{n: {**config.get(n, {}), **plan} for n in REFERENCE_NODES}}
    plant_values.update(plan)
    pid_values = values(pid_controller, "pid_controller")
    pam_values = values(pam_driver, "pam_driver")
    gait_values = values(gait_reference, "gait_reference")
    cadence = float(gait_values["cadence_steps_per_min"])
    plant_values["cadence_steps_per_min"] = cadence
    period_s = float(plant_values["period_s"])
    cycle_s = cycle_time_s(cadence)
    n_cycles = int(np.ceil(cycles * cycle_s / period_s - 1e-9))
    plant_values["duration_s"] = n_cycles * period_s
    if scheme is not None:
        plant_values["biped.knee_actuator"] = ibl_controller.SCHEME_ACTUATOR[scheme]
    from .faults import check_faults

    faults = [f.canonical for f in check_faults(
        plant_values.get("faults", []), plant_values["duration_s"], cycle_s
    )]
    plant_values["faults"] = faults
    pam_values["faults"] = faults

    names = RIG_JOINTS[Rig.BIPED]
    walking = load_walking_reference(cadence, design=design_for(plant_values))
    schedule = ReferenceSchedule(walking.sample, int(round(period_s * 1e9)), T.REFERENCE_LOOKAHEAD)
    prefixes = [GAIN_PREFIX[Rig.BIPED][j] for j in names.controlled]
    loads = stance_loads(pid_values)
    controller = ControllerCore(
        names.controlled,
        [names.reference.index(j) for j in names.controlled],
        controller_settings(pid_values, prefixes),
        rig_feedforward({**pid_values, "cadence_steps_per_min": cadence}, walking),
        loads,
    )
    max_pa = float(DEFAULT_KNEE_JOINT.muscle.max_pressure_pa)
    driver = DriverCore(PamChain(driver_settings(pam_values, max_pa)))
    plant = make_plant(Rig.BIPED, plant_values)
    ibl = None
    if scheme is not None:
        ibl_values = with_defaults(
            ibl_controller.PARAMS,
            {**config.get("ibl_controller", {}), "scheme": scheme, "faults": faults},
        )
        ibl_values.setdefault("body_weight_n", plant.sim.weight_n)
        if "body_weight_n" not in config.get("ibl_controller", {}):
            bws = plant.sim.settings.bws_fraction
            ibl_values["body_weight_n"] = plant.sim.weight_n * (1.0 - bws)
        ibl = IblCore(ibl_settings(ibl_values))
    sim = plant.sim
    joint_names = sim.joint_names
    col = {n: joint_names.index(n) for n in joint_names}
    ctrl = [col[j] for j in names.controlled]
    extra_idx = [col[j] for j in names.feedforward_extra]
    drive = col[names.drive]
    rows: dict[str, list] = {k: [] for k in (
        "stamp", "pos", "vel", "ref", "grf", "contact", "flat", "feet", "support", "fore_aft",
        "pylon", "power", "command", "closure", "pen", "pressures", "phase", "watchdog",
        "sensed")}
    ref_now: dict[int, Sequence[float]] = {}
    collapse = None
    cpu = 0.0
    cycle_ns = cycle_s * 1e9
    stride = 1
    from ..errors import BrhlError

    try:
        for i in range(n_cycles + 1):
            st = sim.state
            t = st.time_ns
            p, v = list(st.position), list(st.velocity)
            for s_ns, q, qd in schedule.on_clock(t):
                ref_now[s_ns] = q
                controller.add_reference(s_ns, q, qd)
            _record(rows, sim, st, t, ref_now.pop(t, (np.nan,) * 4))
            if on_stride is not None and t >= stride * cycle_ns - 1.0:
                on_stride(stride, _trace(rows, sim, plant, cycle_s, None, cpu))
                stride += 1
            if i == n_cycles:
                break
            extra = [x for k in extra_idx for x in (p[k], v[k])]
            for k in range(loads):  # the feet's force plates, published with the state
                controller.add_load(t, k, st.grf[k])
            _, answers = controller.add_state(
                t, [p[k] for k in ctrl], [v[k] for k in ctrl], extra
            )
            driver.add_state(t, p[drive])
            for a in answers:
                _, driven = driver.add_command(a.stamp_ns, tuple(a.torque_nm[::2]), a.torque_nm[1])
                for d in driven:
                    pr = d.pressures
                    plant.set_hip_torques(d.stamp_ns, *d.hip_torques_nm)
                    plant.set_pressures(d.stamp_ns, pr.flexor_pa, pr.extensor_pa)
                    rows["pressures"].append(
                        (pr.flexor_setpoint_pa, pr.extensor_setpoint_pa, pr.flexor_pa,
                         pr.extensor_pa)
                    )
            phase, sensed = -1, (np.nan,) * 4
            if ibl is not None:
                senses = KneeSenses(
                    p[col[T.BIONIC_KNEE]], v[col[T.BIONIC_KNEE]], p[col[T.BIONIC_HIP]],
                    p[col[T.ARTIFICIAL_KNEE]],
                )
                ibl.add_load(t, st.pylon_load_n)
                ibl.add_foot_force(t, st.grf[0][1])
                _, commands = ibl.add_state(t, senses)
                for c in commands:
                    plant.set_knee_command(c.stamp_ns, c.command)
                    phase, sensed = c.phase.index, c.sensed
            rows["phase"].append(phase)
            rows["sensed"].append(sensed)
            if not plant.commands_complete():
                raise RuntimeError(f"the loop did not answer the state at {t} ns")
            c0 = time.thread_time()
            plant.advance()
            cpu += time.thread_time() - c0
    except BrhlError as exc:
        collapse = str(exc)
    finally:
        trace = _trace(rows, sim, plant, cycle_s, collapse, cpu)
        trace.valve_alarms = list(driver.chain.alarm.alarms)
        plant.close()
    return trace


def _trace(rows, sim, plant, cycle_s: float, collapse: str | None, cpu: float) -> BipedTrace:
    """Return the rows recorded so far as a trace, with the simulation's totals up to now."""
    return BipedTrace(
        sim.joint_names,
        np.array(rows["stamp"], dtype=np.int64),
        np.array(rows["pos"]),
        np.array(rows["vel"]),
        np.array(rows["ref"], dtype=float),
        np.array(rows["grf"]),
        np.array(rows["contact"]),
        np.array(rows["flat"]),
        np.array(rows["feet"]),
        np.array(rows["support"]),
        np.array(rows["fore_aft"]),
        np.array(rows["pylon"]),
        np.array(rows["power"]),
        np.array(rows["command"]),
        np.array(rows["closure"]),
        np.array(rows["pen"]),
        np.array(rows["pressures"]),
        np.array(rows["phase"]),
        sim.weight_n,
        sim.belt_speed_m_s,
        cycle_s,
        collapse,
        cpu,
        sim.knee.clamped_commands,
        sim.knee.power_max_w,
        watchdog_level=np.array(rows["watchdog"]),
        watchdog_trips=sim.knee.watchdog.trips,
        invalid_commands=sim.knee.invalid_commands,
        lost_commands=plant.lost_commands,
        sensed=np.array(rows["sensed"], dtype=float).reshape(-1, 4),
    )


def _record(rows, sim, st, t: int, ref) -> None:
    rows["stamp"].append(t)
    rows["pos"].append(list(st.position))
    rows["vel"].append(list(st.velocity))
    rows["ref"].append(ref)
    rows["grf"].append([list(st.grf[0]), list(st.grf[1])])
    rows["contact"].append(list(st.contact))
    rows["flat"].append(list(st.flat))
    feet = sim.feet_points()
    rows["feet"].append([[h[0], h[2], o[0], o[2]] for h, o in feet])
    rows["support"].append(st.support_force_n)
    rows["fore_aft"].append(st.fore_aft_force_n)
    rows["pylon"].append(st.pylon_load_n)
    rows["power"].append(st.knee_power_w)
    rows["command"].append(st.knee_command)
    rows["closure"].append(st.closure_error_m)
    rows["pen"].append(st.penetration_m)
    rows["watchdog"].append(sim.knee.watchdog.level)
