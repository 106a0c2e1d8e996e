"""``brhl run``'s supervisor: start the node processes, await the graph, run, watch, stop in order.

:class:`Supervisor` owns one experiment's processes
(:class:`~brhl_ros.cli.processes.ProcessGroup`), its ROS context and
:class:`~brhl_ros.cli.watcher.GraphWatcher`. :meth:`Supervisor.run` goes through the phases of a
run:

1. start every node of the graph as its own process, on the run's own ROS domain;
2. wait until every required publisher and subscriber has matched (``match_timeout_s``);
3. start the plant (``/brhl/start``) and follow the clock: a node that exits, or (lockstep) a clock
   that stops advancing for ``stall_timeout_s``, ends the run with the node named; SIGINT/SIGTERM
   end it as interrupted;
4. once the last cycle's messages have had :data:`END_SETTLE_S` to reach the recorder, stop the
   recorder first (a subscriber cannot take a message once its publisher's process has gone), then
   the others; take the plant's final ``/plant/status``.
"""

from __future__ import annotations

import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Sequence

from .. import exit_codes
from .. import topics as T
from ..errors import BrhlError
from ..isolation import apply_isolation, claim_domain, isolated_env
from ..nodes.runtime import SCHED_PRIORITY_ENV
from .graph import EXTERNAL_CONTROLLER, LoopGraph
from .processes import ProcessGroup, describe_exit, find_executable

#: Wall time between the last cycle and stopping the nodes: the last answers reach the recorder.
END_SETTLE_S = 0.5
#: Wall time after the graph has matched before the first cycle: the endpoints that see each
#: other finish matching.
MATCH_SETTLE_S = 0.3

#: A progress callback: (simulated s, wall s since the first cycle, newest tracking error rad).
ProgressFn = Callable[[float, float, tuple[float, ...]], None]


@dataclass
class RunOutcome:
    """How a supervised run went."""

    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    failure: str | None = None
    interrupted: str | None = None
    collapsed: bool = False
    cpu_s_per_node: dict[str, float] = field(default_factory=dict)
    plant_status: dict[str, float] | None = None
    #: the node freezes as they happened (:meth:`brhl_ros.cli.node_freeze.Freeze.as_dict`)
    node_freezes: list[dict] = field(default_factory=list)


class Supervisor:
    """One experiment's processes, watched from start to stop (see the module docstring).

    Parameters
    ----------
    graph
        The rig's nodes and endpoints.
    params_file
        The parameter file every node is started with.
    log_dir
        Where each node's output goes (``<node>.log``).
    end_ns
        Clock time of the run's last cycle (ns).
    lockstep
        Whether the plant is the clock (a stalled clock is then a silent node).
    domain_id, network
        The ROS domain to claim (None: a free one); whether discovery may leave localhost.
    stall_timeout_s, match_timeout_s
        How long the clock may stand still; how long the graph may take to match (and the first
        cycle to be answered).
    sched_priority
        ``{node: SCHED_FIFO priority}`` for the nodes that should run under the real-time policy
        (:func:`brhl_ros.nodes.runtime.apply_realtime_scheduling`); the others keep normal
        scheduling.
    freezes
        The node freezes, ``(node, start_ns, duration_s)``
        (:class:`~brhl_ros.cli.node_freeze.FreezeSchedule`; realtime runs).
    """

    def __init__(
        self,
        graph: LoopGraph,
        params_file: Path,
        log_dir: Path,
        end_ns: int,
        lockstep: bool = True,
        domain_id: int | None = None,
        network: bool = False,
        stall_timeout_s: float = 0.8,
        match_timeout_s: float = 30.0,
        sched_priority: dict[str, int] | None = None,
        external_timeout_s: float = 120.0,
        freezes: Sequence[tuple[str, int, float]] = (),
    ) -> None:
        from .node_freeze import FreezeSchedule

        self.graph = graph
        self.params_file = Path(params_file)
        self.log_dir = Path(log_dir)
        self.end_ns = end_ns
        self.lockstep = lockstep
        self.domain_id = domain_id
        self.network = network
        self.stall_timeout_s = stall_timeout_s
        self.match_timeout_s = match_timeout_s
        self.sched_priority = dict(sched_priority or {})
        self.external_timeout_s = external_timeout_s
        self.freezes = FreezeSchedule(freezes)
        self.outcome = RunOutcome()
        self._stop_requested: list[str] = []
        self._t_first: float | None = None

    # ------------------------------------------------------------------ the run
    def _stall_limit_s(self, clock_ns: int) -> float:
        """Return how long the clock at ``clock_ns`` may stand still (s).

        Until the first cycle is answered every publisher reaches its subscribers for the first
        time, which over a network can take seconds of DDS discovery: the graph's match allowance
        applies to it, the stall timeout to every cycle after it.
        """
        if clock_ns > 0:
            return self.stall_timeout_s
        return max(self.stall_timeout_s, self.match_timeout_s)

    def run(self, progress: ProgressFn | None = None) -> RunOutcome:
        """Run the experiment to its end (or failure, or interruption); return how it went.

        Failures are reported in :attr:`RunOutcome.failure`, not raised, so that the caller still
        has the bag; everything started is stopped on every way out.
        """
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        from .watcher import GraphWatcher

        claim = claim_domain(self.domain_id)
        apply_isolation(claim.domain_id, localhost_only=not self.network)
        group = ProcessGroup(
            isolated_env(claim.domain_id, localhost_only=not self.network), self.log_dir
        )
        context = Context()
        rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
        previous = {
            s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)
        }
        watcher = None
        out = self.outcome
        cpu_start: dict[str, float | None] = {}
        cpu_now: dict[str, float | None] = {}
        t_start = time.monotonic()
        last_cycle_wall: float | None = None
        try:
            for name in self.graph.nodes:
                argv = [
                    find_executable(name), "--ros-args", "--params-file", str(self.params_file)
                ]
                priority = self.sched_priority.get(name)
                group.start(name, argv, {SCHED_PRIORITY_ENV: str(priority)} if priority else None)
            watcher = GraphWatcher(context, self.graph)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(watcher.node)
            if self._wait_for_graph(executor, watcher, group):
                cpu_start = {n: c.cpu_time_s() for n, c in group.children.items()}
                cpu_now = dict(cpu_start)
                last_cycle_wall = self._supervise(executor, watcher, group, cpu_now, progress)
        except BrhlError as exc:
            out.failure = str(exc)
        finally:
            done = out.failure is None and out.interrupted is None and last_cycle_wall is not None
            t_end = last_cycle_wall if done and last_cycle_wall else time.monotonic()
            out.wall_time_s = t_end - (self._t_first or t_start)
            if watcher is not None:
                out.sim_time_s = max(watcher.clock_ns, 0) / 1e9
            for name, child in group.children.items():
                cpu_now[name] = child.cpu_time_s() or cpu_now.get(name)
            out.cpu_s_per_node = {
                n: c - s
                for n in cpu_now
                if (c := cpu_now.get(n)) is not None and (s := cpu_start.get(n)) is not None
            }
            clock = watcher.clock_ns if watcher is not None else 0
            self._signal(group, self.freezes.release(clock, time.monotonic()))
            out.node_freezes = [f.as_dict() for f in self.freezes.freezes]
            group.stop(["recorder"])  # first, while every publisher still exists
            group.stop_all()
            if watcher is not None:
                out.plant_status = watcher.status
                watcher.close()
            rclpy.shutdown(context=context)
            for s, handler in previous.items():
                signal.signal(s, handler)
            claim.release()
        recorder = group.children.get("recorder")
        code = recorder.poll() if recorder is not None else None
        if recorder is not None and code is not None and code not in (0, -signal.SIGINT):
            out.failure = out.failure or (
                f"node recorder {describe_exit(code)}: {recorder.last_error_line()}"
            )
        return out

    @staticmethod
    def _signal(group: ProcessGroup, actions) -> None:
        """Send each freeze action's SIGSTOP or SIGCONT to its node (one that has gone: none)."""
        for action, node in actions:
            child = group.children.get(node)
            if child is not None and child.poll() is None:
                child.popen.send_signal(signal.SIGSTOP if action == "stop" else signal.SIGCONT)

    def _on_signal(self, signum, _frame) -> None:
        self._stop_requested.append(signal.Signals(signum).name)

    def _check_children(self, group: ProcessGroup, watcher) -> str | None:
        """Why the run must stop because a node process ended, or None."""
        child = group.first_exited()
        if child is None:
            return None
        code = child.poll()
        assert code is not None
        if child.name == "plant" and code == exit_codes.OK and self._t_first is not None:
            return None
        detail = child.last_error_line()
        if child.name == "plant" and code == exit_codes.LOCKSTEP_TIMEOUT and watcher is not None:
            return f"node {watcher.silent_node()} stopped answering ({detail})"
        if child.name == "plant" and code == exit_codes.COLLAPSE:
            self.outcome.collapsed = True
            return "the rig collapsed at " + detail.removeprefix("plant: error: ")
        return f"node {child.name} {describe_exit(code)}" + (f": {detail}" if detail else "")

    def _wait_for_graph(self, executor, watcher, group: ProcessGroup) -> bool:
        """Spin until the graph has matched; False when interrupted first.

        Raises
        ------
        BrhlError
            A node exited, or the graph did not match within ``match_timeout_s``.
        """
        deadline = time.monotonic() + self.match_timeout_s
        waiting_external = False
        while True:
            executor.spin_once(timeout_sec=0.05)
            failure = self._check_children(group, watcher)
            if failure:
                raise BrhlError(failure)
            if self._stop_requested:
                self.outcome.interrupted = f"{self._stop_requested[0]}, before the first cycle"
                return False
            missing = watcher.missing_endpoints()
            if not missing:
                break
            if watcher.waits_only_for_external(missing):
                if not waiting_external:  # only the user's own controller is missing
                    waiting_external = True
                    deadline = time.monotonic() + self.external_timeout_s
                    contract = external_contract(self.external_timeout_s, group.env)
                    print(contract, file=sys.stderr, flush=True)
            if time.monotonic() > deadline:
                if waiting_external:
                    raise BrhlError(
                        f"{EXTERNAL_CONTROLLER} did not publish {T.IBL_KNEE_COMMAND} within "
                        f"{self.external_timeout_s:.0f} s"
                    )
                raise BrhlError(
                    f"the loop did not connect within {self.match_timeout_s:.0f} s; "
                    f"missing {', '.join(missing[:4])}"
                )
        settle = time.monotonic() + MATCH_SETTLE_S
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        return True

    def _supervise(
        self,
        executor,
        watcher,
        group: ProcessGroup,
        cpu_now: dict[str, float | None],
        progress: ProgressFn | None,
    ) -> float | None:
        """Start the plant and follow the run; return the wall time of its last cycle (or None)."""
        out = self.outcome
        watcher.start()
        self._t_first = time.monotonic()
        last_clock, last_advance = -1, time.monotonic()
        last_cycle_wall: float | None = None
        next_cpu_read = 0.0
        while True:
            executor.spin_once(timeout_sec=0.02)
            now = time.monotonic()
            if self._stop_requested:
                out.interrupted = self._stop_requested[0]
                return last_cycle_wall
            if last_cycle_wall is not None and now - last_cycle_wall > END_SETTLE_S:
                return last_cycle_wall  # the last cycle's messages are with the recorder
            out.failure = self._check_children(group, watcher)
            if out.failure:
                return last_cycle_wall
            if now >= next_cpu_read:  # the last reading before a child exits is its total
                next_cpu_read = now + 0.25
                for name, child in group.children.items():
                    cpu_now[name] = child.cpu_time_s() or cpu_now[name]
            clock = watcher.clock_ns
            self._signal(group, self.freezes.actions(clock, now))
            if clock != last_clock:
                last_clock, last_advance = clock, now
                if clock >= self.end_ns and last_cycle_wall is None:
                    last_cycle_wall = now
            elif clock < self.end_ns and self.lockstep and now - last_advance > (
                limit := self._stall_limit_s(last_clock)
            ):
                out.failure = (
                    f"node {watcher.silent_node()} stopped answering: no progress for "
                    f"{limit:.1f} s at t = {max(last_clock, 0) / 1e9:.3f} s"
                )
                return last_cycle_wall
            if progress is not None:
                progress(max(clock, 0) / 1e9, now - self._t_first, watcher.error_rad)


def external_contract(timeout_s: float, env: Mapping[str, str]) -> str:
    """Return the message a run prints while it waits for the user's own prosthesis controller.

    ``env`` is the nodes' environment: the controller needs the same domain and discovery range.
    """
    labels = ",".join(T.IBL_KNEE_COMMAND_LABELS)
    where = " ".join(f"{k}={env[k]}" for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE"))
    return (
        f"brhl run: waiting up to {timeout_s:.0f} s for {EXTERNAL_CONTROLLER} ({where}): "
        f"it subscribes {T.JOINT_STATES} (sensor_msgs/msg/JointState), {T.BIONIC_KNEE_STATE} "
        f"(std_msgs/msg/Float64MultiArray) and, for echo control, {T.ARTIFICIAL_FOOT_WRENCH} "
        f"(geometry_msgs/msg/WrenchStamped), and answers every state with one "
        f"{T.IBL_KNEE_COMMAND} (std_msgs/msg/Float64MultiArray, labels {labels}, stamp_ns = the "
        "state's stamp); docs/ibl_controller.md has the contract and an example"
    )
