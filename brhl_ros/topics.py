"""The node graph's contract: topic names, QoS, joint names and the labelled array layouts.

Every node and tool takes names and layouts from here, so that a topic is defined once.

Lockstep rule: every message that matters for a control cycle carries that cycle's time:
JointState in ``header.stamp``; a labelled Float64MultiArray in its first element ``stamp_ns``
(an integer number of nanoseconds, exact in a float64 up to 104 days).
"""

from __future__ import annotations

import math
from typing import Sequence

# ---------------------------------------------------------------- joint names
HIP = "hip"
KNEE = "knee"  # thigh-shank flexion of the four-bar knee, + flexion
ANKLE = "ankle"
#: URDF names of the four-bar's own joints (thigh-side pivots and the coupler-to-shank pivot).
FOURBAR_DRIVE = "fourbar_drive"  # thigh - anterior bar: the drive shaft carrying the sprocket
FOURBAR_POSTERIOR = "fourbar_posterior"  # thigh - posterior bar
FOURBAR_SHANK = "fourbar_shank"  # anterior bar - shank
JOINT_STATE_NAMES = (HIP, KNEE, ANKLE, FOURBAR_DRIVE, FOURBAR_POSTERIOR, FOURBAR_SHANK)
CONTROLLED_JOINTS = (HIP, KNEE)
REFERENCE_JOINTS = (HIP, KNEE, ANKLE)

# ---------------------------------------------------------------- topics
CLOCK = "/clock"  # rosgraph_msgs/Clock, plant (lockstep)
JOINT_STATES = "/joint_states"  # sensor_msgs/JointState, plant
PAM_STATE = "/pam/state"  # std_msgs/Float64MultiArray, plant: PAM_STATE_LABELS
FOURBAR_CLOSURE = (
    "/fourbar/closure_error"  # std_msgs/Float64MultiArray, plant: FOURBAR_CLOSURE_LABELS
)
GAIT_REFERENCE = "/gait/reference"  # sensor_msgs/JointState, gait_reference (published ahead)
JOINT_COMMANDS = (
    "/joint_commands"  # sensor_msgs/JointState, pid_controller: effort = torque demand
)
TRACKING_ERROR = (
    "/tracking_error"  # sensor_msgs/JointState, pid_controller: position = ref - actual
)
PAM_PRESSURES = "/pam/pressures"  # std_msgs/Float64MultiArray, pam_driver: PAM_PRESSURE_LABELS
HIP_TORQUE = "/hip/torque_command"  # std_msgs/Float64MultiArray, pam_driver: HIP_TORQUE_LABELS
START = "/brhl/start"  # std_msgs/Empty, brhl run -> plant: start the first cycle (transient local)
#: std_msgs/Float64MultiArray, plant: PLANT_STATUS_LABELS, every second of wall time and at the end
PLANT_STATUS = "/plant/status"

#: Topics of the closed loop, for recording and for waiting until the graph has matched.
LOOP_TOPICS = (
    CLOCK,
    JOINT_STATES,
    PAM_STATE,
    FOURBAR_CLOSURE,
    GAIT_REFERENCE,
    JOINT_COMMANDS,
    TRACKING_ERROR,
    PAM_PRESSURES,
    HIP_TORQUE,
)

# ---------------------------------------------------------------- labelled layouts
PAM_STATE_LABELS = (
    "stamp_ns",
    "flexor_pressure_pa",
    "extensor_pressure_pa",
    "flexor_contraction",
    "extensor_contraction",
    "flexor_force_n",
    "extensor_force_n",
    "drive_torque_nm",
    "knee_torque_nm",
)
PAM_PRESSURE_LABELS = (
    "stamp_ns",
    "flexor_setpoint_pa",
    "extensor_setpoint_pa",
    "flexor_pressure_pa",
    "extensor_pressure_pa",
    "saturated",
)
HIP_TORQUE_LABELS = ("stamp_ns", "hip_torque_nm")
FOURBAR_CLOSURE_LABELS = ("stamp_ns", "closure_error_m")
#: The plant's own account of its run: cycles stepped, cycles stepped without both commands
#: (realtime), its thread CPU per cycle, and 1.0 once the run is complete.
PLANT_STATUS_LABELS = ("stamp_ns", "cycles", "late_commands", "cpu_s_per_cycle", "finished")

#: Depth of the reliable loop topics' history.
LOOP_QOS_DEPTH = 50
#: How many control periods ahead gait_reference publishes its samples.
REFERENCE_LOOKAHEAD = 40


def loop_qos():
    """Return the QoS of every loop topic: reliable, volatile, keep-last LOOP_QOS_DEPTH."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, DurabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=LOOP_QOS_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


#: History every loop publisher keeps for subscribers that match late (a recorder): 5 s at 200 Hz.
LOOP_PUBLISHER_HISTORY = 1000


def loop_publisher_qos():
    """Return the QoS of every loop publisher: reliable, transient local, keep-last 1000.

    Volatile subscribers (the loop's nodes) are served as by a volatile publisher. A recorder
    mirrors the publishers' durability (as rosbag2 does), so if its subscription matches a little
    after the first cycle, it still receives the cycles it missed and the bag starts at t = 0.
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=LOOP_PUBLISHER_HISTORY,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


def reference_subscription_qos():
    """Return the QoS of a /gait/reference subscription: as :func:`loop_qos`, but transient local.

    gait_reference publishes each sample once, up to REFERENCE_LOOKAHEAD periods ahead, and the
    plant's re-sent start state does not make it publish them again: a subscription that matched
    after the first samples went out gets them from the publisher's history (transient local on
    both sides; a volatile publisher does not match it). Keep-last LOOP_QOS_DEPTH holds the
    REFERENCE_LOOKAHEAD + 1 samples of the first clock.
    """
    from rclpy.qos import DurabilityPolicy

    qos = loop_qos()
    qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return qos


def clock_qos():
    """Return the QoS of /clock as rclpy's time source subscribes (reliable, keep-last 1 fits)."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


def make_layout_msg(labels: Sequence[str], values: Sequence[float]):
    """Return a std_msgs/Float64MultiArray whose one dimension lists its fields.

    The layout has a single ``MultiArrayDimension`` with ``label`` = the field names joined by
    commas, ``size`` = ``stride`` = the number of fields, so any tool shows what each number is.

    Raises
    ------
    brhl_ros.errors.ParameterError
        If there are not as many values as labels, or a value is not a number.
    """
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    from .errors import ParameterError

    if len(labels) != len(values):
        raise ParameterError(
            f"layout has {len(labels)} labels ({','.join(labels)}) but {len(values)} values"
        )
    msg = Float64MultiArray()
    msg.layout.dim = [
        MultiArrayDimension(label=",".join(labels), size=len(labels), stride=len(labels))
    ]
    data = []
    for label, value in zip(labels, values):
        try:
            data.append(float(value))
        except (TypeError, ValueError):
            raise ParameterError(f"layout value {label} ({value!r}) must be a number") from None
    msg.data = data
    return msg


def parse_layout_msg(
    msg, labels: Sequence[str], topic: str, nonfinite: frozenset[str] = frozenset()
) -> dict[str, float]:
    """Read a labelled Float64MultiArray back into ``{label: value}``.

    ``nonfinite``: the labels whose value may be NaN or infinite (the receiver judges them).

    Raises
    ------
    brhl_ros.errors.MessageError
        If the layout's labels or the data length differ from ``labels`` or a value is not finite.
    """
    from .errors import MessageError

    got = msg.layout.dim[0].label if len(msg.layout.dim) == 1 else None
    want = ",".join(labels)
    if got != want:
        raise MessageError(f"{topic}: layout label ({got!r}) must be {want!r}")
    data = msg.data
    if len(data) != len(labels):
        raise MessageError(f"{topic}: data length ({len(data)}) must be {len(labels)}")
    out = {}
    for label, value in zip(labels, data):
        if not math.isfinite(value) and label not in nonfinite:
            raise MessageError(f"{topic}: {label} ({value}) must be finite")
        out[label] = value
    return out


def stamp_to_ns(stamp) -> int:
    """builtin_interfaces/Time -> integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def ns_to_stamp(stamp_ns: int):
    """Integer nanoseconds -> builtin_interfaces/Time."""
    from builtin_interfaces.msg import Time

    return Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)


# ---------------------------------------------------------------- the walking rig (biped)
#: Joint names of the biped's /joint_states: the pelvis guide, then each leg prefixed.
PELVIS_X = "pelvis_x"  # prismatic, fore-aft (m), + forward
PELVIS_Z = "pelvis_z"  # prismatic, vertical (m), + up
PELVIS_PITCH = "pelvis_pitch"  # revolute (rad), + nose up (locked by default)
ARTIFICIAL_HIP = "artificial_hip"
ARTIFICIAL_KNEE = "artificial_knee"  # thigh-shank flexion of the four-bar knee, + flexion
ARTIFICIAL_ANKLE = "artificial_ankle"
ARTIFICIAL_FOURBAR_DRIVE = "artificial_fourbar_drive"
ARTIFICIAL_FOURBAR_POSTERIOR = "artificial_fourbar_posterior"
ARTIFICIAL_FOURBAR_SHANK = "artificial_fourbar_shank"
BIONIC_HIP = "bionic_hip"
BIONIC_KNEE = "bionic_knee"  # the prosthetic knee, + flexion
ARTIFICIAL_HEEL_PAD = "artificial_heel_pad"  # prismatic (m), + compression of the cushion heel
BIONIC_HEEL_PAD = "bionic_heel_pad"
#: The biped's /joint_states names (``pelvis_pitch`` is among them only when the rig has the pitch
#: joint free; by default the pitch is locked mechanically and the joint does not exist).
BIPED_JOINT_STATE_NAMES = (
    PELVIS_X,
    PELVIS_Z,
    ARTIFICIAL_HIP,
    ARTIFICIAL_KNEE,
    ARTIFICIAL_ANKLE,
    ARTIFICIAL_FOURBAR_DRIVE,
    ARTIFICIAL_FOURBAR_POSTERIOR,
    ARTIFICIAL_FOURBAR_SHANK,
    ARTIFICIAL_HEEL_PAD,
    BIONIC_HIP,
    BIONIC_KNEE,
    BIONIC_HEEL_PAD,
)
#: The joints the biped's PID controller tracks.
BIPED_CONTROLLED_JOINTS = (ARTIFICIAL_HIP, ARTIFICIAL_KNEE, BIONIC_HIP)
#: The biped's /gait/reference joints: the artificial leg's three and the bionic hip.
BIPED_REFERENCE_JOINTS = (ARTIFICIAL_HIP, ARTIFICIAL_KNEE, ARTIFICIAL_ANKLE, BIONIC_HIP)

#: geometry_msgs/WrenchStamped per foot, plant: the ground reaction force on the foot (sum of its
#: contact forces, world frame x forward z up, N) and its moment about the foot's sole origin
#: (N m).
ARTIFICIAL_FOOT_WRENCH = "/artificial/foot_wrench"
BIONIC_FOOT_WRENCH = "/bionic/foot_wrench"
#: std_msgs/Float64MultiArray, plant: the prosthetic knee's actuator and the pylon's load cell.
BIONIC_KNEE_STATE = "/bionic/knee_state"
BIONIC_KNEE_STATE_LABELS = (
    "stamp_ns",
    "command",  # as received (N m for motor, N m s/rad for mr_damper; 0 for passive)
    "command_applied",  # after the actuator's clamp
    "torque_nm",  # the actuator's torque on the knee, mean over the control period (+ flexion)
    "power_w",  # the actuator's mean power on the knee over the period (<= 0 for a damper)
    "pylon_load_n",  # axial force in the pylon below the knee, compression positive
    "clamped_commands",  # commands clamped so far
    "invalid_commands",  # commands that were no command (non-finite, implausible) so far
    "lost_commands",  # commands dropped by a command-loss fault so far
    "watchdog_trips",  # the knee watchdog's trips so far
    "watchdog_level",  # the watchdog's safe level in the period: 0 the controller's .. 1 safe
)
#: diagnostic_msgs/DiagnosticArray, plant: the bionic knee's watchdog and the run's fault windows,
#: every control period while one is active and once when it ends (the ROS convention).
DIAGNOSTICS = "/diagnostics"
#: std_msgs/Float64MultiArray, hip torques of the biped, pam_driver -> plant.
BIPED_HIP_TORQUE_LABELS = ("stamp_ns", "artificial_hip_torque_nm", "bionic_hip_torque_nm")
#: std_msgs/Float64MultiArray, plant: where each foot is (world frame, m) and whether it touches
#: the belt (the contact's ground truth: any contact point), every control cycle.
FEET_STATE = "/feet/state"
FEET_STATE_LABELS = (
    "stamp_ns",
    "artificial_heel_x_m",
    "artificial_heel_z_m",
    "artificial_toe_x_m",
    "artificial_toe_z_m",
    "artificial_contact",  # 1: the foot touches the belt, 0: it does not
    "artificial_flat",  # 1: the heel pad and the sole ahead of mid-foot both touch
    "bionic_heel_x_m",
    "bionic_heel_z_m",
    "bionic_toe_x_m",
    "bionic_toe_z_m",
    "bionic_contact",
    "bionic_flat",
    "penetration_m",  # the deepest contact of either foot this cycle (>= 0)
)
#: std_msgs/Float64MultiArray, plant: the pelvis guide's forces and the treadmill, every cycle.
RIG_STATE = "/rig/state"
RIG_STATE_LABELS = (
    "stamp_ns",
    "support_force_n",  # vertical force of the rig on the pelvis carriage, period mean (+ up)
    "fore_aft_force_n",  # fore-aft force of the carriage's guide, period mean (+ forward)
    "belt_speed_m_s",  # the belt's speed (the carriage's forward speed over the floor)
    "weight_n",  # the weight of everything the vertical slider carries
    "pelvis_height_target_m",  # the height the vertical guidance pulls towards (0: none)
)
#: visualization_msgs/MarkerArray, plant: the links as lines and each foot's force as an arrow,
#: every MARKER_PERIOD_S of simulated time (for Foxglove's 3D panel and the animation).
MARKERS = "/visualization/markers"
MARKER_PERIOD_S = 0.05
#: std_msgs/Float64MultiArray, prosthesis controller -> plant: the knee's command for its cycle.
IBL_KNEE_COMMAND = "/ibl/knee_command"
IBL_KNEE_COMMAND_LABELS = ("stamp_ns", "command")
#: std_msgs/Float64MultiArray, prosthesis controller: the gait phase its schemes act on; the
#: phase's name (brhl_ros.models.gait_phase.PHASE_NAMES[phase_index]) is the label of the
#: layout's second dimension (size 0).
IBL_PHASE = "/ibl/phase"
IBL_PHASE_LABELS = ("stamp_ns", "phase_index", "time_in_phase_s")
#: std_msgs/Float64MultiArray, prosthesis controller: what its schemes read in the cycle, the true
#: values (``/joint_states``, ``/bionic/knee_state``) under the run's sensor faults
#: (brhl_ros.models.sensor_faults); NaN for a reading that was missing.
IBL_SENSED = "/ibl/sensed"
IBL_SENSED_LABELS = ("stamp_ns", "knee_rad", "knee_velocity_rad_s", "thigh_rad", "pylon_load_n")

#: Topics of both rigs whose every message carries its control cycle's stamp (``header.stamp`` or
#: ``stamp_ns``): two equal messages in a row on one of them are one cycle's message sent again
#: (the plant re-sends its start state until the loop has matched, and each node answers it
#: again), which the recorder records once.
CYCLE_STAMPED_TOPICS = (
    *LOOP_TOPICS,
    ARTIFICIAL_FOOT_WRENCH,
    BIONIC_FOOT_WRENCH,
    BIONIC_KNEE_STATE,
    FEET_STATE,
    RIG_STATE,
    IBL_KNEE_COMMAND,
    IBL_PHASE,
    IBL_SENSED,
)
