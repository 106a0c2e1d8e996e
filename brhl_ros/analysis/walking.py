"""A walking (biped) run read back from its bag into arrays, aligned on the messages' own stamps.

A walking run's bag holds both feet's forces (:data:`FOOT_WRENCH`; :mod:`.results` tells the rig
by them). :func:`load_walking_run` reads every topic of the walking rig's contract
(``brhl_ros/topics.py``) in one pass:

- ``/joint_states``, ``/gait/reference``, ``/joint_commands``, ``/tracking_error`` as
  :class:`~.run_data.JointSeries`;
- each foot's ``WrenchStamped`` as a :class:`FootForce` (x forward, z up, world frame, N; the
  moment about the sole's origin, N m);
- every labelled ``Float64MultiArray`` (``/feet/state``, ``/rig/state``, ``/bionic/knee_state``,
  ``/ibl/knee_command``, ``/ibl/phase``, ``/pam/state``, ``/pam/pressures``,
  ``/fourbar/closure_error``) as an :class:`~.run_data.ArraySeries`, after checking that its
  layout's labels are the contract's (a topic laid out otherwise is left out, with a line in
  :attr:`WalkingRun.problems`);
- ``/visualization/markers`` as :class:`MarkerFrame` snapshots: the markers standing after each
  ``MarkerArray`` (``ADD`` replaces, ``DELETE`` removes, ``DELETEALL`` clears).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import topics as T
from ..errors import BagError
from .run_data import ArraySeries, JointSeries, RunData, bag_topics, joint_series

#: The legs, and the prefix of their joints and topics.
LEGS = ("artificial", "bionic")
#: Each foot's wrench topic.
FOOT_WRENCH = {"artificial": T.ARTIFICIAL_FOOT_WRENCH, "bionic": T.BIONIC_FOOT_WRENCH}
#: The labelled arrays of the walking rig, with their labels.
ARRAY_TOPICS = {
    T.FEET_STATE: T.FEET_STATE_LABELS,
    T.RIG_STATE: T.RIG_STATE_LABELS,
    T.BIONIC_KNEE_STATE: T.BIONIC_KNEE_STATE_LABELS,
    T.IBL_KNEE_COMMAND: T.IBL_KNEE_COMMAND_LABELS,
    T.IBL_PHASE: T.IBL_PHASE_LABELS,
    T.PAM_STATE: T.PAM_STATE_LABELS,
    T.PAM_PRESSURES: T.PAM_PRESSURE_LABELS,
    T.FOURBAR_CLOSURE: T.FOURBAR_CLOSURE_LABELS,
}
JOINT_TOPICS = (T.JOINT_STATES, T.GAIT_REFERENCE, T.JOINT_COMMANDS, T.TRACKING_ERROR)
#: visualization_msgs/Marker types and actions used by the plant.
MARKER_ARROW, MARKER_CUBE, MARKER_LINE_STRIP, MARKER_LINE_LIST = 0, 1, 4, 5
MARKER_ADD, MARKER_DELETE, MARKER_DELETEALL = 0, 2, 3


@dataclass
class FootForce:
    """One foot's ground reaction force at the plant's stamps (N, N m; world x forward, z up)."""

    stamp_s: np.ndarray
    fore_aft_n: np.ndarray
    vertical_n: np.ndarray
    moment_nm: np.ndarray


@dataclass(frozen=True, eq=False)
class MarkerShape:
    """One marker as drawn: its type, points (n, 3), pose, scale (m) and colour (RGBA 0..1)."""

    type: int
    points_m: np.ndarray
    position_m: tuple[float, float, float]
    orientation_xyzw: tuple[float, float, float, float]
    scale_m: tuple[float, float, float]
    color_rgba: tuple[float, float, float, float]


@dataclass(frozen=True, eq=False)
class MarkerFrame:
    """The markers standing at ``stamp_s``, by ``(namespace, id)``."""

    stamp_s: float
    markers: dict[tuple[str, int], MarkerShape]


@dataclass
class WalkingRun:
    """The walking rig's topics as arrays (module docstring); missing topics are None."""

    bag_dir: Path
    joint_states: JointSeries
    feet: dict[str, FootForce]
    reference: JointSeries | None = None
    commands: JointSeries | None = None
    tracking_error: JointSeries | None = None
    feet_state: ArraySeries | None = None
    rig_state: ArraySeries | None = None
    knee_state: ArraySeries | None = None
    knee_command: ArraySeries | None = None
    phase: ArraySeries | None = None
    phase_names: dict[int, str] = field(default_factory=dict)
    pam_state: ArraySeries | None = None
    pam_pressures: ArraySeries | None = None
    closure: ArraySeries | None = None
    markers: list[MarkerFrame] = field(default_factory=list)
    #: ``/diagnostics``: each status name's (stamp s, level) in order
    diagnostics: dict[str, list[tuple[float, int]]] = field(default_factory=dict)
    message_counts: dict[str, int] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)

    def as_run_data(self) -> RunData:
        """Return the topics the hanging rig shares (PAM, four-bar, joints) as :class:`RunData`."""
        return RunData(
            bag_dir=self.bag_dir,
            joint_states=self.joint_states,
            reference=self.reference,
            commands=self.commands,
            tracking_error=self.tracking_error,
            pam_state=self.pam_state,
            pam_pressures=self.pam_pressures,
            closure=self.closure,
            message_counts=self.message_counts,
        )


def require_walking(topics_in_bag: set[str], bag: Path) -> None:
    """Refuse a bag without both feet's forces (a hanging-rig bag) with a one-line error.

    Raises
    ------
    BagError
        Naming the bag and the missing foot-force topics.
    """
    missing = [t for t in FOOT_WRENCH.values() if t not in topics_in_bag]
    if missing:
        raise BagError(
            f"{bag}: no {' and no '.join(missing)} in the bag: a walking run's gait analysis "
            "needs both feet's forces (a hanging-rig run has none; its numbers are the tracking "
            "errors, `brhl report`)"
        )


def foot_force(msgs) -> FootForce | None:
    """Return a foot's WrenchStamped messages as arrays, ordered by stamp (None without any)."""
    if not msgs:
        return None
    msgs = sorted(msgs, key=lambda m: T.stamp_to_ns(m.header.stamp))
    stamp = np.array([T.stamp_to_ns(m.header.stamp) for m in msgs], dtype=np.int64) / 1e9
    return FootForce(
        stamp,
        np.array([m.wrench.force.x for m in msgs]),
        np.array([m.wrench.force.z for m in msgs]),
        np.array([m.wrench.torque.y for m in msgs]),
    )


def labelled_series(msgs, labels, topic: str, problems: list[str]) -> ArraySeries | None:
    """Return labelled Float64MultiArrays as an :class:`ArraySeries` ordered by ``stamp_ns``.

    A message whose first layout dimension's label is not ``labels`` joined by commas, or whose
    data is not as long, is skipped and counted in one line appended to ``problems``.
    """
    want = ",".join(labels)
    rows, bad = [], 0
    for m in msgs:
        dims = m.layout.dim
        if not dims or dims[0].label != want or len(m.data) != len(labels):
            bad += 1
            continue
        rows.append(list(m.data))
    if bad:
        got = msgs[0].layout.dim[0].label if msgs and msgs[0].layout.dim else None
        problems.append(
            f"{topic}: {bad} of {len(msgs)} message(s) not laid out as {want!r} (first: "
            f"{got!r}); left out"
        )
    if not rows:
        return None
    data = np.asarray(rows, dtype=float)
    data = data[np.argsort(data[:, 0], kind="stable")]
    return ArraySeries(data[:, 0] / 1e9, {label: data[:, i] for i, label in enumerate(labels)})


def phase_names_of(msgs) -> dict[int, str]:
    """Return ``{phase_index: name}`` from /ibl/phase messages (the second dimension's label)."""
    out: dict[int, str] = {}
    for m in msgs:
        if len(m.layout.dim) >= 2 and len(m.data) >= 2 and np.isfinite(m.data[1]):
            out.setdefault(int(round(m.data[1])), m.layout.dim[1].label)
    return out


def _marker_shape(m) -> MarkerShape:
    p, o, s, c = m.pose.position, m.pose.orientation, m.scale, m.color
    pts = np.array([[q.x, q.y, q.z] for q in m.points], dtype=float).reshape(-1, 3)
    return MarkerShape(
        int(m.type), pts, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w), (s.x, s.y, s.z),
        (c.r, c.g, c.b, c.a),
    )


def marker_frames(arrays: list[tuple[int, Any]]) -> list[MarkerFrame]:
    """Return the standing markers after each MarkerArray, in stamp order.

    ``arrays`` holds ``(log_time_ns, MarkerArray)``; a frame's stamp is its markers' latest
    ``header.stamp`` (the log time for an empty array).
    """
    def stamp(item) -> int:
        log_ns, arr = item
        stamps = [T.stamp_to_ns(m.header.stamp) for m in arr.markers]
        return max(stamps) if stamps else log_ns

    standing: dict[tuple[str, int], MarkerShape] = {}
    out: list[MarkerFrame] = []
    for item in sorted(arrays, key=stamp):
        for m in item[1].markers:
            key = (m.ns, int(m.id))
            if m.action == MARKER_DELETEALL:
                standing.clear()
            elif m.action == MARKER_DELETE:
                standing.pop(key, None)
            else:
                standing[key] = _marker_shape(m)
        out.append(MarkerFrame(stamp(item) / 1e9, dict(standing)))
    return out


def diagnostic_series(msgs) -> dict[str, list[tuple[float, int]]]:
    """Return each ``/diagnostics`` status name's (stamp s, level) over the messages."""
    out: dict[str, list[tuple[float, int]]] = {}
    for m in msgs:
        stamp = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        for s in m.status:
            level = s.level[0] if isinstance(s.level, (bytes, bytearray)) else int(s.level)
            out.setdefault(s.name, []).append((stamp, level))
    return out


def diagnostic_windows(series: list[tuple[float, int]], period_s: float) -> list[list[float]]:
    """Return the windows ``[first, last + period]`` (s) in which a status was above OK."""
    out: list[list[float]] = []
    last = None
    for stamp, level in sorted(series):
        if level > 0:
            if out and last is not None and stamp - last <= 1.5 * period_s:
                out[-1][1] = round(stamp + period_s, 6)
            else:
                out.append([round(stamp, 6), round(stamp + period_s, 6)])
            last = stamp
    return out


def load_walking_run(bag: str | Path, topics_in_bag: set[str] | None = None) -> WalkingRun:
    """Read a walking run's bag (a bag directory or one .mcap file) into a :class:`WalkingRun`.

    Parameters
    ----------
    bag
        The bag.
    topics_in_bag
        Its topics, when already known (:func:`bag_topics`).

    Raises
    ------
    BagError
        If the bag cannot be read, holds no foot forces (a hanging-rig bag) or no
        ``/joint_states`` (one line naming the bag).
    """
    from rclpy.serialization import deserialize_message
    from geometry_msgs.msg import WrenchStamped
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from diagnostic_msgs.msg import DiagnosticArray
    from visualization_msgs.msg import MarkerArray

    from ..bag.reader import read_messages

    bag = Path(bag)
    require_walking(bag_topics(bag) if topics_in_bag is None else topics_in_bag, bag)
    types: dict[str, Any] = {t: JointState for t in JOINT_TOPICS}
    types.update({t: WrenchStamped for t in FOOT_WRENCH.values()})
    types.update({t: Float64MultiArray for t in ARRAY_TOPICS})
    types[T.MARKERS] = MarkerArray
    types[T.DIAGNOSTICS] = DiagnosticArray
    got: dict[str, list] = {t: [] for t in types}
    counts: dict[str, int] = {}
    for record in read_messages(bag):
        counts[record.topic] = counts.get(record.topic, 0) + 1
        kind = types.get(record.topic)
        if kind is None:
            continue
        msg = deserialize_message(record.data, kind)
        got[record.topic].append((record.log_time_ns, msg) if kind is MarkerArray else msg)
    feet = {leg: foot_force(got[topic]) for leg, topic in FOOT_WRENCH.items()}
    joint_states = joint_series(got[T.JOINT_STATES])
    if joint_states is None:
        raise BagError(f"{bag}: no {T.JOINT_STATES} in the bag (the walking rig's joint angles)")
    problems: list[str] = []
    arrays = {
        t: labelled_series(got[t], labels, t, problems) for t, labels in ARRAY_TOPICS.items()
    }
    return WalkingRun(
        bag_dir=bag,
        joint_states=joint_states,
        feet={leg: f for leg, f in feet.items() if f is not None},
        reference=joint_series(got[T.GAIT_REFERENCE]),
        commands=joint_series(got[T.JOINT_COMMANDS]),
        tracking_error=joint_series(got[T.TRACKING_ERROR]),
        feet_state=arrays[T.FEET_STATE],
        rig_state=arrays[T.RIG_STATE],
        knee_state=arrays[T.BIONIC_KNEE_STATE],
        knee_command=arrays[T.IBL_KNEE_COMMAND],
        phase=arrays[T.IBL_PHASE],
        phase_names=phase_names_of(got[T.IBL_PHASE]),
        pam_state=arrays[T.PAM_STATE],
        pam_pressures=arrays[T.PAM_PRESSURES],
        closure=arrays[T.FOURBAR_CLOSURE],
        markers=marker_frames(got[T.MARKERS]),
        diagnostics=diagnostic_series(got[T.DIAGNOSTICS]),
        message_counts=dict(sorted(counts.items())),
        problems=problems,
    )
